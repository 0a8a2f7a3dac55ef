# The quiz robot of Cuayáhuitl, Kruijff-Korbayová & Dethlefs (ACM TiiS 2014), sections 5–6:
# the 18 state variables of Table IV, the hierarchy root -> RobotAsks, UserAsks, system actions
# as speech-act types with parameters (footnotes 2–3; Table V), the reward of equation (8), and
# initial state spaces from Appendix A (grammars/quiz.cfg).
#
# This version declares the simulated user (events: role switches, stop and resume at any
# point; the user insists until the robot follows or they give up).  Fitting the user and the
# transition functions T and G to example dialogues is the next step (see the README's status).
# User manual: docs/domains/quiz.md.  Format reference: docs/domain-spec.md.
format: 1
name: quiz
description: >
  A humanoid robot plays quiz games with a person: it greets them, asks whether they want to
  play, explains the game, and then the two take turns asking each other multiple-choice
  questions, in rounds of three with a role switch after each round, until the person wants
  to stop. The person may switch roles, stop or resume at any moment.
discount: 0.99
grammar: ../grammars/quiz.cfg
focus_variable: Quiz          # f1 names the subtask in focus
layout: conversation          # simulate prints dialogues like Table V

# While the person insists on something the robot has not followed, they do not play along.
unresponsive:
  when: >-
    (wants == userAsks and Quiz != UserAsks) or (wants == robotAsks and Quiz != RobotAsks)
    or (wants == stop and Quiz != root)
  user: "{insist}"
  act: Insist

variables:
  # --- Table IV (f1..f18), every value as printed; null is the value of an unset variable ---
  Quiz: {values: [root, UserAsks, RobotAsks], default: root}
  Salutation: {values: ["null", none, greeting, withName, regreeting, closing], default: "null"}
  UserName: {values: ["null", unknown, filled, known], default: "null"}
  ConfScore: {values: ["null", "0.1", "0.2", "0.3", "0.4", "0.5", "0.6", "0.7", "0.8", "0.9", "1.0"], default: "null"}
  Confirmed: {values: ["null", "no", "yes"], default: "null"}
  PlayGame: {values: ["null", unknown, "no", "yes", ready], default: "null"}
  Instructions: {values: ["null", unprovided, provided], default: "null"}
  Asker: {values: ["null", unknown, robot, user], default: "null"}
  QuizGame: {values: ["null", unplayed, playing, semiplayed, played, interrupted, keepPlaying, stopPlaying], default: "null"}
  GameFun: {values: ["null", unknown, "no", "yes"], default: "null"}
  GameOver: {values: ["null", "no", "yes"], default: "null"}
  GameInstructions: {values: ["null", unprovided, provided], default: "null"}
  QuestionState: {values: ["null", unknown, unasked, confirmed, askedWithoutAnswers, askedWithAnswers, reaskedWithoutAnswers, reaskedWithAnswers, reaskedWithoutAcknowledgement, askedButHeardBefore, askedButUnheardBefore, askedWithUnknownQuestion], default: "null"}
  AnswerState: {values: ["null", unanswered, unclassified, correct, incorrect, unknown, revealed], default: "null"}
  MaxQuestions: {values: ["null", "no", "yes"], default: "null"}
  GameScore: {values: ["null", unknown, good, bad], default: "null"}
  GlobalGameScore: {values: ["null", unprovided, semi-provided, provided], default: "null"}
  ExpressedScore: {values: ["null", "no", "yes"], default: "null"}
  # --- what only the simulated person knows ---
  name: {values: [Harry, Maria, Ali, Chen, Sofia, Tom], hidden: true}
  asked: {values: ["0", "1", "2", "3"], hidden: true}        # questions asked this round
  right: {values: ["0", "1", "2", "3"], hidden: true}        # answered right this round
  rounds: {values: ["0", "1", "2", "3", "4"], hidden: true}  # rounds played
  knows: {values: ["no", "yes"], hidden: true}               # whether they know this answer
  wants: {values: [none, robotAsks, userAsks, stop], hidden: true}  # an unmet request
  insist: {values: ["Let me ask you a question now!", "No, you ask me now!", "I want to stop playing.", "-"], hidden: true}
  resumed: {values: ["no", "yes"], hidden: true}             # changed their mind after stopping

maps:
  next: {"0": "1", "1": "2", "2": "3", "3": "3", "4": "4"}
  nextRound: {"0": "1", "1": "2", "2": "3", "3": "4", "4": "4"}

start:
  - uniform: {name: all}
  # UserName stays null until the robot greets: the state Appendix A's <$root> starts from
  - set: {Quiz: root, Salutation: none, asked: "0", right: "0", rounds: "0", knows: "no",
          wants: none, insist: "-", resumed: "no"}

success: "Salutation == closing and GlobalGameScore == provided"

episode: {max_steps: 250}

learning:
  episodes: 3000
  alpha: 0.1
  epsilon: {start: 1.0, end: 0.01, decay: 0.8}

# Recurring pieces, referenced with YAML aliases below.
x-pieces:
  good-confidence: &good {beta: {ConfScore: [6, 2]}}     # good recognition: Beta(6,2)
  new-round: &new-round
    set: {QuestionState: unasked, AnswerState: "null", MaxQuestions: "no", GameScore: "null",
          ExpressedScore: "null", asked: "0", right: "0", QuizGame: playing}

actions:
  # ------------------------------------------------------------------ root: greeting, set-up
  Salutation(Greet):
    say: "Hi, my name is NAO. What's your name?"
    precondition: "Salutation == none and UserName in [null, unknown]"
    effects:
      - {set: {Salutation: greeting}}
      - {choose: {UserName: {filled: 0.85, unknown: 0.15}}}
      - {beta: {ConfScore: [6, 2]}, when: "UserName == filled", user: "I am {name}.", act: "Provide(Name)"}
      - {set: {ConfScore: "null"}, when: "UserName == unknown", user: "Hello.", act: "Salutation(Greet)"}
  Salutation(Regreet):
    say: "Welcome back, {name}! Nice to see you again."
    precondition: "Salutation == none and UserName == known"
    effects: [{set: {Salutation: regreeting}, user: "Hi NAO!", act: "Salutation(Greet)"}]
  Request(Name):
    say: "Sorry, what is your name?"
    precondition: "Salutation == greeting and UserName == unknown"
    effects:
      - {set: {UserName: filled}, user: "My name is {name}.", act: "Provide(Name)"}
      - *good
  Confirm(Name):
    say: "Did you say {name}?"
    precondition: "UserName == filled and Confirmed == null"
    effects:
      - {choose: {Confirmed: {"yes": 0.85, "no": 0.15}}}
      - {set: {ConfScore: "1.0"}, when: "Confirmed == yes", user: "Yes.", act: "Confirm(yes)"}
      - {beta: {ConfScore: [2, 6]}, when: "Confirmed == no", user: "No, it's {name}.", act: "Confirm(no)+Provide(Name)"}
  Apology(Name):
    say: "Sorry, I did not get your name. Can you say it again?"
    precondition: "Confirmed == no"
    effects: [{set: {Confirmed: "null", UserName: filled}, user: "{name}.", act: "Provide(Name)"}, *good]
  Salutation(WithName):
    say: "Nice to meet you, {name}."
    precondition: "UserName == filled and Confirmed in [null, yes]"
    effects: [{set: {Salutation: withName, UserName: known, Confirmed: "null"}}]
  Request(PlayGame):
    say: "Do you want to play a quiz game?"
    precondition: "UserName == known and Salutation in [withName, regreeting] and PlayGame in [null, unknown]"
    effects:
      - {set: {Salutation: regreeting}}
      - {choose: {PlayGame: {"yes": 0.85, "no": 0.07, unknown: 0.08}}}
      - {beta: {ConfScore: [6, 2]}, when: "PlayGame == yes", user: "Sure.", act: "Confirm(PlayGame=yes)"}
      - {beta: {ConfScore: [6, 2]}, when: "PlayGame == no", user: "No, thanks.", act: "Confirm(PlayGame=no)"}
      - {set: {ConfScore: "null"}, when: "PlayGame == unknown", user: "Hmm, I am not sure.", act: "Provide(IDontKnow)"}
  Request(PlayGameAgain):
    say: "Are you sure? It is a fun game, and it does not take long."
    precondition: "PlayGame == no and Salutation == regreeting and Confirmed == null"
    effects:
      - {set: {Confirmed: "yes"}}   # asked once
      - {choose: {PlayGame: {"yes": 0.4, "no": 0.6}}}
      - {beta: {ConfScore: [6, 2]}, when: "PlayGame == yes", user: "Oh well, okay.", act: "Confirm(PlayGame=yes)"}
      - {beta: {ConfScore: [6, 2]}, when: "PlayGame == no", user: "No, really not.", act: "Confirm(PlayGame=no)"}
  Provide(Instructions):
    say: "One of us asks questions and offers possible answers. The other answers by selecting one of those answers."
    precondition: "PlayGame == yes and Instructions in [null, unprovided]"
    effects: [{set: {Instructions: provided, PlayGame: ready}, user: "Okay.", act: "Acknowledgement"}]
  Request(Asker):
    say: "Do you want to ask me questions or shall I ask you?"
    precondition: "PlayGame == ready and Instructions == provided and Asker in [null, unknown] and QuizGame == null"
    effects:
      - {choose: {Asker: {robot: 0.5, user: 0.4, unknown: 0.1}}}
      - {beta: {ConfScore: [6, 2]}, when: "Asker == robot", user: "You ask me.", act: "Provide(Asker=robot)"}
      - {beta: {ConfScore: [6, 2]}, when: "Asker == user", user: "I will ask you.", act: "Provide(Asker=user)"}
      - {set: {ConfScore: "null"}, when: "Asker == unknown", user: "I don't mind.", act: "Provide(IDontKnow)"}
  SwitchRole(Asker=robot):
    say: "Okay, I'll ask you."
    precondition: "PlayGame == ready and Instructions == provided and (Asker == unknown or (Asker == user and QuizGame == keepPlaying))"
    effects: [{set: {Asker: robot}}, *new-round]
  SwitchRole(Asker=user):
    say: "Okay, let's switch roles. Now you ask me."
    precondition: "PlayGame == ready and Instructions == provided and (Asker == unknown or (Asker == robot and QuizGame == keepPlaying))"
    effects: [{set: {Asker: user}}, *new-round]
  Request(KeepPlaying):
    say: "Shall we keep playing?"
    precondition: "QuizGame in [semiplayed, played, interrupted]"
    effects:
      - {choose: {QuizGame: {keepPlaying: 0.65, stopPlaying: 0.35}}, when: "rounds in [\"1\", \"2\"]"}
      - {choose: {QuizGame: {keepPlaying: 0.2, stopPlaying: 0.8}}, when: "rounds in [\"3\", \"4\"]"}
      - {beta: {ConfScore: [6, 2]}, when: "QuizGame == keepPlaying", user: "Yes, let's go on.", act: "Provide(QuizGame=keepPlaying)"}
      - {set: {GlobalGameScore: unprovided}, when: "QuizGame == stopPlaying", user: "I want to stop.", act: "Provide(QuizGame=stopPlaying)"}
      - {beta: {ConfScore: [6, 2]}, when: "QuizGame == stopPlaying"}
  Stop(Game):
    say: "I think that is enough for today."
    precondition: "QuizGame == played"
    effects: [{set: {QuizGame: stopPlaying, GlobalGameScore: unprovided}, user: "Okay.", act: "Acknowledgement"}]
  Provide(GlobalGameScore):
    say: "In this session you played {rounds} rounds with me."
    precondition: "QuizGame == stopPlaying and GlobalGameScore in [null, unprovided, semi-provided]"
    effects: [{set: {GlobalGameScore: provided}}]
  Request(GameFun):
    say: "Did you like playing the quiz game?"
    precondition: "GlobalGameScore == provided and GameFun in [null, unknown]"
    effects:
      - {choose: {GameFun: {"yes": 0.75, "no": 0.2, unknown: 0.05}}}
      - {beta: {ConfScore: [6, 2]}, when: "GameFun == yes", user: "I did.", act: "Provide(GameFun=yes)"}
      - {beta: {ConfScore: [6, 2]}, when: "GameFun == no", user: "Not really.", act: "Provide(GameFun=no)"}
      - {set: {ConfScore: "null"}, when: "GameFun == unknown", user: "So-so.", act: "Provide(IDontKnow)"}
  Confirm:
    parameters: {P: [PlayGame, Asker, GameFun, QuizGame]}
    say: "Did I get that right?"
    precondition: "ConfScore in [\"0.1\", \"0.2\", \"0.3\", \"0.4\", \"0.5\"] and {P} != null"
    effects: [{set: {ConfScore: "1.0"}, user: "Yes.", act: "Confirm(yes)"}]
  Salutation(Closing,Fun):
    say: "I am glad to hear that. It was nice playing with you, see you soon. Bye!"
    precondition: "GameFun == yes"
    effects: [{set: {Salutation: closing, GameOver: "yes"}, user: "Bye!", act: "Salutation(Closing)"}]
  Salutation(Closing,NoFun):
    say: "Sorry to hear that. Maybe next time it will be more fun. Bye!"
    precondition: "GameFun in [no, unknown]"
    effects: [{set: {Salutation: closing, GameOver: "yes"}, user: "Bye.", act: "Salutation(Closing)"}]
  Salutation(Closing,NoPlay):
    say: "Okay, maybe another time. Bye!"
    precondition: "PlayGame == no"
    effects: [{set: {Salutation: closing, GameOver: "yes", GlobalGameScore: provided}, user: "Bye.", act: "Salutation(Closing)"}]

  Acknowledgement:
    parameters: {P: [UserName, PlayGame, Asker, QuizGame, GameFun]}
    say: "Okay, got it."
    precondition: "ConfScore in [\"0.6\", \"0.7\", \"0.8\", \"0.9\"] and {P} != null"
    effects: [{set: {ConfScore: "1.0"}}]
  Apology:
    parameters: {P: [PlayGame, Asker, GameFun]}
    say: "Sorry, I did not understand. Could you say that again?"
    precondition: "ConfScore in [\"0.1\", \"0.2\", \"0.3\", \"0.4\", \"0.5\"] and {P} != null and {P} != unknown"
    effects: [{set: {ConfScore: "1.0"}, user: "I said it already!", act: "Repeat"}]
  Request(AskerAgain):
    say: "So, who asks first, you or me?"
    precondition: "Asker == unknown and PlayGame == ready"
    effects:
      - {choose: {Asker: {robot: 0.5, user: 0.5}}}
      - {beta: {ConfScore: [6, 2]}, when: "Asker == robot", user: "You ask.", act: "Provide(Asker=robot)"}
      - {beta: {ConfScore: [6, 2]}, when: "Asker == user", user: "Me.", act: "Provide(Asker=user)"}
  Offer(SwitchRole):
    say: "Shall we switch roles?"
    precondition: "QuizGame == keepPlaying and Asker in [robot, user]"
    effects:
      - {choose: {Confirmed: {"yes": 0.8, "no": 0.2}}}
      # swap the roles through "unknown", since effects apply one after the other
      - {set: {Asker: unknown}, when: "Confirmed == yes and Asker == robot", user: "Yes, I'll ask.", act: "Confirm(yes)"}
      - {set: {Asker: robot}, when: "Confirmed == yes and Asker == user", user: "Yes, you ask.", act: "Confirm(yes)"}
      - {set: {Asker: user}, when: "Asker == unknown"}
      - {set: {Confirmed: "null"}, user: "", act: "Confirm(no)", when: "Confirmed == no"}
      - *new-round
  Provide(NewRound):
    say: "Let's play another round with the same roles."
    precondition: "QuizGame == keepPlaying and Asker in [robot, user]"
    effects: [*new-round]
  Provide(GlobalGameScore,SoFar):
    say: "So far we have played {rounds} rounds."
    precondition: "QuizGame in [semiplayed, played] and GlobalGameScore in [null, unprovided]"
    effects: [{set: {GlobalGameScore: semi-provided}}]
  Salutation(Closing,Thanks):
    say: "Thank you for playing with me. Bye!"
    precondition: "GlobalGameScore == provided and GameFun == null and QuizGame == stopPlaying"
    effects: [{set: {Salutation: closing, GameOver: "yes"}, user: "Bye!", act: "Salutation(Closing)"}]

  # ---------------------------------------------------------------- both games: shared acts
  Provide(GameInstructions):
    say: "The one who asks reads a question and its choices; the other picks one of them."
    precondition: "GameInstructions in [null, unprovided]"
    effects: [{set: {GameInstructions: provided}, user: "Got it.", act: "Acknowledgement"}]
  Confirm(Answer):
    say: "Did you say that one?"
    precondition: "AnswerState == unclassified and ConfScore in [\"0.1\", \"0.2\", \"0.3\", \"0.4\", \"0.5\"]"
    effects: [{set: {ConfScore: "1.0"}, user: "Yes.", act: "Confirm(yes)"}]
  Retrieve(GameScore):
    say: "[counts the right answers of this round]"
    precondition: "MaxQuestions == yes and GameScore in [null, unknown]"
    effects:
      - {set: {GameScore: good}, when: "right in [\"2\", \"3\"]"}
      - {set: {GameScore: bad}, when: "right in [\"0\", \"1\"]"}
  Provide(GamePerformance):
    parameters: {W: [you, I]}
    say: "That was the round: {W} got {right} out of 3 right."
    precondition: "GameScore in [good, bad] and ExpressedScore in [null, no]"
    effects:
      - {set: {ExpressedScore: "yes"}}
      - {copy: {rounds: "nextRound[rounds]"}}
      - {set: {QuizGame: semiplayed}, when: "rounds in [\"1\"]"}
      - {set: {QuizGame: played}, when: "rounds in [\"2\", \"3\", \"4\"]"}

  Express:
    parameters: {E: [Pride, Sadness]}
    say: "[shows {E}]"
    precondition: "MaxQuestions == yes and ExpressedScore == null and GameScore in [good, bad]"
    effects: [{set: {ExpressedScore: "no"}}]
  Provide(RunningScore):
    say: "So far: {right} right out of {asked}."
    precondition: "QuestionState == confirmed and MaxQuestions == no and ExpressedScore == null"
    effects: [{set: {ExpressedScore: "no"}}]

  # ------------------------------------------------------------------ RobotAsks (M(1,0))
  Retrieve(Question)+Provide(Question)+Provide(Answers)+Request(Answer):
    say: "The next question is: [a question from the bank]. Your choices are: [its choices]. What is your choice?"
    precondition: "GameInstructions == provided and QuestionState in [null, unasked, confirmed] and MaxQuestions != yes"
    effects:
      - {copy: {asked: "next[asked]"}}
      - {set: {QuestionState: askedWithAnswers, AnswerState: unanswered}}
      - {choose: {knows: {"yes": 0.6, "no": 0.4}}}
      - {choose: {AnswerState: {unclassified: 0.8, unknown: 0.12, unanswered: 0.08}}}
      - {beta: {ConfScore: [6, 2]}, when: "AnswerState == unclassified", user: "Number two.", act: "Provide(Answer)"}
      - {set: {ConfScore: "null"}, when: "AnswerState == unknown", user: "I don't know.", act: "Provide(IDontKnow)"}
      - {set: {QuestionState: reaskedWithoutAcknowledgement}, when: "AnswerState == unanswered", user: "Can you repeat the question?", act: "Request(Repeat)"}
  Provide(Question,Again):
    say: "Sure. The question is: [the question again]. Your choices are: [its choices]."
    precondition: "QuestionState == reaskedWithoutAcknowledgement"
    effects:
      - {set: {QuestionState: askedWithAnswers}}
      - {choose: {AnswerState: {unclassified: 0.85, unknown: 0.15}}}
      - {beta: {ConfScore: [6, 2]}, when: "AnswerState == unclassified", user: "The first one.", act: "Provide(Answer)"}
      - {set: {ConfScore: "null"}, when: "AnswerState == unknown", user: "I don't know.", act: "Provide(IDontKnow)"}
  Classify(Answer):
    say: "[checks the answer]"
    precondition: "AnswerState == unclassified"
    effects:
      - {set: {AnswerState: correct}, when: "knows == yes"}
      - {set: {AnswerState: incorrect}, when: "knows == no"}
  Feedback(CorrectAnswer):
    say: "Yes, correct."
    precondition: "AnswerState == correct and Quiz == RobotAsks"
    effects: &question-closed
      - {copy: {right: "next[right]"}, when: "AnswerState == correct"}
      - {set: {QuestionState: confirmed, AnswerState: "null", MaxQuestions: "no"}}
      - {set: {MaxQuestions: "yes"}, when: "asked == \"3\""}
  Feedback(IncorrectAnswer)+Request(AnswerAgain):
    say: "That is not quite right. Do you have another choice?"
    precondition: "AnswerState == incorrect and QuestionState == askedWithAnswers"
    effects:
      - {set: {QuestionState: reaskedWithAnswers}}
      - {choose: {knows: {"yes": 0.4, "no": 0.6}}}
      - {choose: {AnswerState: {unclassified: 0.8, unknown: 0.2}}}
      - {beta: {ConfScore: [6, 2]}, when: "AnswerState == unclassified", user: "Maybe number three?", act: "Provide(Answer)"}
      - {set: {ConfScore: "null"}, when: "AnswerState == unknown", user: "I don't know.", act: "Provide(IDontKnow)"}
  Provide(CorrectAnswer):
    say: "The correct answer is [the right choice]."
    precondition: "AnswerState in [incorrect, unknown] and Quiz == RobotAsks"
    effects: *question-closed

  Request(AnswerAgain):
    say: "Take a guess! Which one do you think it is?"
    precondition: "AnswerState == unknown and QuestionState == askedWithAnswers"
    effects:
      - {set: {QuestionState: reaskedWithAnswers}}
      - {choose: {knows: {"yes": 0.35, "no": 0.65}}}
      - {choose: {AnswerState: {unclassified: 0.7, unknown: 0.3}}}
      - {beta: {ConfScore: [6, 2]}, when: "AnswerState == unclassified", user: "Number one?", act: "Provide(Answer)"}
      - {set: {ConfScore: "null"}, when: "AnswerState == unknown", user: "I really don't know.", act: "Provide(IDontKnow)"}
  Provide(Hint):
    say: "Here is a hint: [a hint]."
    precondition: "AnswerState in [incorrect, unknown] and QuestionState == reaskedWithAnswers"
    effects:
      - {set: {QuestionState: askedWithAnswers}}
      - {choose: {knows: {"yes": 0.6, "no": 0.4}}}
      - {beta: {ConfScore: [6, 2]}, user: "Ah, then number four.", act: "Provide(Answer)"}
      - {set: {AnswerState: unclassified}}

  # ------------------------------------------------------------------- UserAsks (M(1,1))
  Request(Question):
    say: "What is the next question?"
    precondition: "GameInstructions == provided and QuestionState in [null, unasked, confirmed] and MaxQuestions != yes"
    effects:
      - {copy: {asked: "next[asked]"}}
      - {set: {AnswerState: unanswered}}
      - {choose: {QuestionState: {askedWithoutAnswers: 0.75, askedWithAnswers: 0.2, askedWithUnknownQuestion: 0.05}}}
      - {when: "QuestionState == askedWithoutAnswers", set: {ConfScore: "null"}, user: "[reads a question]", act: "Provide(Question)"}
      - {when: "QuestionState == askedWithAnswers", beta: {ConfScore: [6, 2]}, user: "[reads a question and its choices]", act: "Provide(Question+Answers)"}
      - {when: "QuestionState == askedWithUnknownQuestion", beta: {ConfScore: [2, 6]}, user: "[mumbles a question]", act: "Provide(Question)"}
  Apology(Question):
    say: "Sorry, I did not get that. Could you read the question again?"
    precondition: "QuestionState == askedWithUnknownQuestion"
    effects: [{set: {QuestionState: askedWithoutAnswers}, user: "[reads the question again]", act: "Provide(Question)"}]
  Request(Answers):
    say: "What are my choices?"
    precondition: "QuestionState in [askedWithoutAnswers, reaskedWithoutAnswers]"
    effects: [{set: {QuestionState: askedWithAnswers}, user: "[reads the choices]", act: "Provide(Answers)"}, *good]
  Provide(Answer):
    say: "I think it is number two."
    precondition: "QuestionState == askedWithAnswers and AnswerState == unanswered"
    effects:
      - {choose: {AnswerState: {correct: 0.55, incorrect: 0.45}}}
      - {when: "AnswerState == correct", set: {ConfScore: "1.0"}, user: "Yes, that's right.", act: "Feedback(CorrectAnswer)"}
      - {when: "AnswerState == incorrect", set: {ConfScore: "1.0"}, user: "That is incorrect.", act: "Feedback(IncorrectAnswer)"}
  Express(Success):
    say: "Yay, I got it!"
    precondition: "AnswerState == correct and Quiz == UserAsks"
    effects: *question-closed
  Express(Failure)+Request(CorrectAnswer):
    say: "Oh no. So what is the right answer?"
    precondition: "AnswerState == incorrect and Quiz == UserAsks"
    effects:
      - {set: {AnswerState: revealed}, user: "The correct answer is number three.", act: "Provide(CorrectAnswer)"}
  Acknowledgement(CorrectAnswer):
    say: "I see, thank you."
    precondition: "AnswerState == revealed"
    effects: *question-closed

  Request(AnswersAgain):
    say: "Could you read the choices again?"
    precondition: "QuestionState == askedWithAnswers and AnswerState == unanswered and ConfScore in [\"0.1\", \"0.2\", \"0.3\", \"0.4\", \"0.5\"]"
    effects: [{set: {ConfScore: "1.0"}, user: "[reads the choices again]", act: "Provide(Answers)"}]
  Provide(Answer,Guess):
    say: "I have no idea. I will guess number one."
    precondition: "QuestionState == askedWithAnswers and AnswerState == unanswered"
    effects:
      - {choose: {AnswerState: {correct: 0.3, incorrect: 0.7}}}
      - {when: "AnswerState == correct", set: {ConfScore: "1.0"}, user: "Lucky guess, that's right.", act: "Feedback(CorrectAnswer)"}
      - {when: "AnswerState == incorrect", set: {ConfScore: "1.0"}, user: "No, that's wrong.", act: "Feedback(IncorrectAnswer)"}

subtasks:
  root:                                   # M(0,0): f1..f11 and f17
    variables: [Quiz, Salutation, UserName, ConfScore, Confirmed, PlayGame, Instructions, Asker,
                QuizGame, GameFun, GameOver, GlobalGameScore]
    actions: [Salutation(Greet), Salutation(Regreet), Request(Name), Confirm(Name), Apology(Name),
              Salutation(WithName), Request(PlayGame), "Request(PlayGameAgain)", "Confirm(*)", Provide(Instructions),
              Request(Asker), "Request(AskerAgain)", SwitchRole(Asker=robot), SwitchRole(Asker=user),
              "Offer(SwitchRole)", "Provide(NewRound)", RobotAsks,
              UserAsks, Request(KeepPlaying), Stop(Game), Provide(GlobalGameScore),
              "Provide(GlobalGameScore,SoFar)", "Acknowledgement(*)", "Apology(*)",
              Request(GameFun), "Salutation(Closing,Fun)", "Salutation(Closing,NoFun)",
              "Salutation(Closing,Thanks)",
              "Salutation(Closing,NoPlay)"]
    goal: "Salutation == closing"
    initial_states: {symbol: L, select: {Quiz: root}}
    q: linear
    rewards: {same_state: -10, goal: 10}
  RobotAsks:                              # M(1,0): f4, f6, f11..f16, f18
    variables: [ConfScore, PlayGame, GameOver, GameInstructions, QuestionState, AnswerState,
                MaxQuestions, GameScore, ExpressedScore]
    actions: [Provide(GameInstructions), Retrieve(Question)+Provide(Question)+Provide(Answers)+Request(Answer),
              "Provide(Question,Again)", Confirm(Answer), Classify(Answer), Feedback(CorrectAnswer),
              Feedback(IncorrectAnswer)+Request(AnswerAgain), Provide(CorrectAnswer),
              "Request(AnswerAgain)", "Provide(Hint)", "Provide(RunningScore)", "Express(*)",
              Retrieve(GameScore), "Provide(GamePerformance,you)"]
    precondition: "Asker == robot and PlayGame == ready and QuizGame in [null, playing] and GameOver != yes"
    terminal: "ExpressedScore == yes or GameOver == yes"
    initial_states: {symbol: L, select: {Quiz: RobotAsks}}
    q: linear
    rewards:
      same_state: -10
      terminal: 10
      rules:
        - {when: "AnswerState == correct", actions: [Classify(Answer)], value: 10}
  UserAsks:                               # M(1,1): f4, f6, f11..f16, f18
    variables: [ConfScore, PlayGame, GameOver, GameInstructions, QuestionState, AnswerState,
                MaxQuestions, GameScore, ExpressedScore]
    actions: [Provide(GameInstructions), Request(Question), Apology(Question), Request(Answers),
              Provide(Answer), Express(Success), Express(Failure)+Request(CorrectAnswer),
              Acknowledgement(CorrectAnswer), "Request(AnswersAgain)", "Provide(Answer,Guess)",
              "Provide(RunningScore)", "Express(*)", Retrieve(GameScore),
              "Provide(GamePerformance,I)"]
    precondition: "Asker == user and PlayGame == ready and QuizGame in [null, playing] and GameOver != yes"
    terminal: "ExpressedScore == yes or GameOver == yes"
    initial_states: {symbol: L, select: {Quiz: UserAsks}}
    q: linear
    rewards:
      same_state: -10
      terminal: 10
      rules:
        - {when: "AnswerState == correct", actions: [Provide(Answer), "Provide(Answer,Guess)"], value: 10}

# The person's own initiative, after any primitive step of the subtask in focus.
events:
  - name: let me ask
    probability: 0.04
    subtasks: [RobotAsks]
    when: "wants == none and QuestionState in [askedWithAnswers, reaskedWithAnswers, confirmed]"
    effects:
      - set: {wants: userAsks, insist: "Let me ask you a question now!", Asker: user,
              QuestionState: unasked, AnswerState: "null", MaxQuestions: "no", GameScore: "null",
              ExpressedScore: "null", asked: "0", right: "0"}
        user: "Wait, let me ask you a question now!"
        act: "SwitchRole(Asker=user)"
  - name: you ask me
    probability: 0.04
    subtasks: [UserAsks]
    when: "wants == none and QuestionState in [askedWithoutAnswers, askedWithAnswers, confirmed]"
    effects:
      - set: {wants: robotAsks, insist: "No, you ask me now!", Asker: robot,
              QuestionState: unasked, AnswerState: "null", MaxQuestions: "no", GameScore: "null",
              ExpressedScore: "null", asked: "0", right: "0"}
        user: "Now you ask me a question!"
        act: "SwitchRole(Asker=robot)"
  - name: stop
    probability: 0.015
    subtasks: [RobotAsks, UserAsks]
    when: "wants == none"
    effects:
      - set: {wants: stop, insist: "I want to stop playing.", QuizGame: stopPlaying,
              GlobalGameScore: unprovided}
        user: "I want to stop playing."
        act: "Stop(Game)"
  - name: resume
    probability: 0.3
    subtasks: [root]
    when: "wants == none and resumed == no and GameOver != yes and QuizGame == stopPlaying and GlobalGameScore in [unprovided, provided] and GameFun == null and rounds in [\"0\", \"1\"]"
    effects:
      - set: {resumed: "yes", QuizGame: playing, GlobalGameScore: "null", QuestionState: unasked,
              AnswerState: "null", MaxQuestions: "no", GameScore: "null", ExpressedScore: "null",
              asked: "0", right: "0"}
        user: "Actually, I changed my mind: let's keep playing!"
        act: "Provide(QuizGame=keepPlaying)"
      - {set: {wants: robotAsks, insist: "No, you ask me now!"}, when: "Asker == robot"}
      - {set: {wants: userAsks, insist: "Let me ask you a question now!"}, when: "Asker == user"}
  # the request is met: the person plays along again
  - {name: request met, probability: 1.0, subtasks: [UserAsks], when: "wants == userAsks", effects: [{set: {wants: none, insist: "-"}}]}
  - {name: request met, probability: 1.0, subtasks: [RobotAsks], when: "wants == robotAsks", effects: [{set: {wants: none, insist: "-"}}]}
  - {name: request met, probability: 1.0, subtasks: [root], when: "wants == stop", effects: [{set: {wants: none, insist: "-"}}]}
  # ... or, ignored, they give up after a while
  - name: give up
    probability: 0.25
    when: "(wants == userAsks and Quiz != UserAsks) or (wants == robotAsks and Quiz != RobotAsks)"
    effects:
      - {set: {Asker: robot}, when: "wants == userAsks"}
      - {set: {Asker: user}, when: "wants == robotAsks"}
      - {set: {wants: none, insist: "-"}, user: "Okay, have it your way.", act: "Accept"}
  - name: give up
    probability: 0.25
    when: "wants == stop and Quiz != root"
    effects:
      - {set: {wants: none, insist: "-", GlobalGameScore: "null"}, user: "Fine, one more then.", act: "Accept"}
      # back to the round; or, when the round is already over, on to another one (root)
      - {set: {QuizGame: playing}, when: "ExpressedScore != yes"}
      - {set: {QuizGame: keepPlaying}, when: "ExpressedScore == yes"}

# G, declared: honoured under flexible control only.
transitions:
  - {from: [RobotAsks, root], when: "wants == userAsks", to: UserAsks}
  - {from: [UserAsks, root], when: "wants == robotAsks", to: RobotAsks}
  - {from: [RobotAsks, UserAsks], when: "wants == stop", to: root}

# Which parts of the world are fitted to example dialogues (`flexhrl fit domains/quiz.yaml`;
# `train` fits them when they are missing or when the corpus or the domain changed since).  The corpus is synthetic:
# domains/quiz/make_corpus.py made it on the declared world above (docs/corpus-format.md).
models:
  corpus: quiz/corpus.jsonl
  output: quiz/models
  user: latent                  # user acts: a kind of person per dialogue (EM, kinds below), each
  #                               kind's model per system act the state variable BIC picks, else
  #                               Witten-Bell over (a_sys, the user's last act) (user: context),
  #                               backing off to the paper's bigram P(a_usr | a_sys) (user: bigram);
  #                               chosen by docs/user-model-selection.md's rule over the grid
  kinds: 3                      # ... three kinds (K = 2 was held-out likelihood's pick of 1-4;
  #                               K = 3 with insist_declared is the rule's, ninth session)
  memory: pending               # ... the last act kept through insisting: the request still pending
  transitions: corpus           # T: one joint change per (a_sys, a_usr, state), Witten-Bell
  #                               backoff to a Bayesian network over {f_i, a_sys, a_usr, f'_i}
  subtask_transitions: corpus   # G: a Bayesian network over {m, f_i, a_sys, a_usr, m'}
  # the robot's own counters: it knows how many questions it asked and how many were answered
  # right (it says so), and how many rounds were played; the corpus logs them and T models them
  logged: [asked, right, rounds]
  recognition:
    error_rate: 0.2             # the value of a user response is misrecognised at 20 %
    confidence: ConfScore       # Beta(6,2) when heard right, Beta(2,6) when not
    good: [6, 2]
    bad: [2, 6]
    families:                   # a misrecognised value stays within its act's family
      - [Confirm(yes), Confirm(no)]
      - [Confirm(PlayGame=yes), Confirm(PlayGame=no)]
      - [Provide(Asker=robot), Provide(Asker=user)]
      - [Provide(GameFun=yes), Provide(GameFun=no)]
      - [Provide(QuizGame=keepPlaying), Provide(QuizGame=stopPlaying)]
      - [Feedback(CorrectAnswer), Feedback(IncorrectAnswer)]
      - [SwitchRole(Asker=robot), SwitchRole(Asker=user)]
      # one act, a value of its own: a wrong name, choice or question is heard, the act is kept
      - [Provide(Name)]
      - [Confirm(no)+Provide(Name)]
      - [Provide(Answer)]
      - [Provide(CorrectAnswer)]
      - [Provide(Question)]
      - [Provide(Question+Answers)]
      - [Provide(Answers)]
  structure: {max_indegree: 3, equivalent_sample_size: 5}   # f_i and a_sys are required parents of f'_i
  # where the corpus's evidence ends (docs/corpus-format.md, "The support"): a step whose user
  # context or T/G parent configuration has fewer corpus turns runs the declared world's step
  # a person's initiative act (a request, stop, resume, giving up) that the fitted user drew is
  # kept where T lacks evidence for it, and its declared event says what follows (keep_act;
  # docs/user-model-selection.md, "The drawn act kept where T lacks evidence": the rule's pick)
  # ... and, where T lacks evidence, a drawn act of no initiative keeps the step quiet, except
  # while the person insists (the `unresponsive` rule): there the declared events decide
  # (insist_declared, which implies keep_choice; "Three kinds of person": the rule's pick)
  support: {min_count: 5, keep_act: true, insist_declared: true}  # min_count fixed before any result
  # off the support, the YAML's person with event rates fitted to the corpus, per kind
  # (docs/corpus-format.md, "The fallback person"; chosen by the same rule)
  fallback: fitted
  # off G's support, G's rules with probabilities fitted to the corpus's next_subtask
  # (docs/corpus-format.md, "G's rules off the support"; chosen by the same rule)
  subtask_fallback: fitted
  # the person's initiative (requests, stop, giving up) from the declared events after every
  # step on the support, at the kind's fitted rates; the fitted user draws without those acts
  # (docs/corpus-format.md, "The person's initiative from the events"; the rule's pick by its
  # confirmatory test, eleventh session: docs/user-model-selection.md, "The evaluation's one
  # draw"). Under it the support's keep_act and insist_declared have nothing to keep.
  initiative: events

# What `flexhrl play` needs to talk with a person in the terminal.
play:
  templates: quiz/nlg.yaml              # 3-5 variations per act, in the style of Table V
  utterances: quiz/utterances.yaml      # what the dialogue-act recogniser learns from
  questions: quiz/questions.yaml        # the question bank
  answer_variable: knows                # yes/no: whether the person's answer was right
  returning_user: {UserName: known}     # a person the robot has met is re-greeted by name
  speaker: NAO
  # what the person's dialogue acts are to play (docs/domain-spec.md, "play")
  acts:
    answer: ["Provide(Answer)"]                         # judged against the bank question
    dont_know: ["Provide(IDontKnow)"]                   # a try at the question, too
    name: ["Provide(Name)", "Confirm(no)+Provide(Name)"]  # hold the person's name
    name_request: ["Salutation(Greet)", "Request(Name)", "Apology(Name)", "Confirm(Name)"]
    question: ["Provide(Question)", "Provide(Question+Answers)"]  # the person asks
    answers: ["Provide(Answers)", "Provide(Question+Answers)"]    # ... and reads choices
    their_answer: ["Provide(CorrectAnswer)"]            # ... and tells the right one
    wrong: ["Feedback(IncorrectAnswer)"]                # the robot's pick was wrong
    switch: ["SwitchRole(Asker=user)", "SwitchRole(Asker=robot)"]
    repeat: ["Request(Repeat)", "Repeat"]               # say that again
    acknowledge: ["Acknowledgement"]                    # an empty line (Enter) where expected
    # requests done at the first point they can be, when said where they cannot take effect
    later: ["SwitchRole(Asker=user)", "SwitchRole(Asker=robot)", "Provide(Asker=user)",
            "Provide(Asker=robot)", "Provide(Question)", "Provide(Question+Answers)"]
    meet: ["Salutation(WithName)"]                      # a returning person hears welcome_back
    # said at any point: where the context finds no act, the words alone are read for these
    anywhere: ["Stop(Game)"]
  # what your acts mean where the robot's effects do not expect them
  replies:
    Request(PlayGame): &play-and-ask                    # "I'll ask": yes, and I ask first
      SwitchRole(Asker=user): {PlayGame: "yes"}
      SwitchRole(Asker=robot): {PlayGame: "yes"}
      Provide(Asker=user): {PlayGame: "yes"}
      Provide(Asker=robot): {PlayGame: "yes"}
      Stop(Game): {PlayGame: "no"}                      # "I want to stop playing": no
    Request(PlayGameAgain): *play-and-ask
    Request(Asker): &stop-now                           # "I want to stop playing": we stop
      Stop(Game): {QuizGame: stopPlaying, GlobalGameScore: unprovided}
    Request(AskerAgain): *stop-now
    Provide(Answer): &yes-right                         # "yes" to "My answer is Paris."
      Confirm(yes): {AnswerState: correct}
    Provide(Answer,Guess): *yes-right
    Request(KeepPlaying):                               # "let me ask you": yes, and I ask
      SwitchRole(Asker=user): {QuizGame: keepPlaying}
      SwitchRole(Asker=robot): {QuizGame: keepPlaying}
      Stop(Game): {QuizGame: stopPlaying}               # "I want to stop playing": no
  repeat_limit: 2                       # no system act more than twice in a row
  questionnaire:                        # rated 1-5 after play: the paper's Table VI
    Q1: "Was the robot easy to understand?"
    Q2: "Did the robot understand what you said?"
    Q3: "Was it easy to ask questions?"
    Q4: "Was it easy to answer questions?"
    Q5: "Was the pace of the interaction with the robot appropriate?"
    Q6: "Did you know what you could say at each point?"
    Q7: "Was the robot fast and quick to reply to you?"
    Q8: "Did the robot work the way you expected it?"
    Q9: "Do you think you would use the robot in the future?"
  reveal: {action: Provide(CorrectAnswer), after: 2}   # the answer, after two wrong tries
  # off-topic replies: the None class of the word model beside the network; an act whose words
  # support it against None below 0.003 is not taken; 0.003 by docs/domain-spec.md's rule
  # ("Everyday replies", candidate C)
  off_topic: quiz/off_topic.yaml
  word_support: 0.003
