# What the quiz robot says: several natural variations of every dialogue act of domains/quiz.yaml,
# in the style of the paper's Table V (Cuayáhuitl, Kruijff-Korbayová & Dethlefs 2014, section 6).
# Written for the flexhrl project.
#
# Loaded and validated by flexhrl_cli.dialogue.nlg.Templates.load(path, domain):
#   - every key under `templates` is a primitive action of the domain;
#   - every value is a list of distinct, non-empty strings (the variations);
#   - an action left out here falls back to its `say` text in the domain file;
#   - placeholders are written {name} and must be one of those below.
# Each time an act is verbalised one variation is drawn at random, never the same one twice in
# a row for the same act.  A placeholder with no value given stays visible, e.g. "{name}".
#
# Placeholders:
#   {name}      the person's name                              "Harry"
#   {question}  the question being played, as read out         "What is a typical magic instrument?"
#   {choices}   its choices, read out with their numbers       "1 guitar, 2 drums, 3 violin, 4 flute"
#   {answer}    the correct choice, read out                   "number four, flute"
#   {choice}    the choice the person named, or the robot's pick among the choices the person
#               read out                                       "drums"
#   {wrong}     a wrong choice of the question the person has not named (hints)   "drums"
#   {right}     questions answered right in this round         "2"
#   {asked}     questions asked in this round                  "3"
#   {rounds}    rounds played in this session                  "2"
#   {score}     the session's score so far                     "4 out of 6"
#   any variable of domains/quiz.yaml, e.g. {rounds}, is its value
# A variation is said only when all its placeholders have a value (nothing is made up); when
# none can be, the `unsure` line below is said instead.
# A key "ACTION Var=value" gives the variations said for ACTION while Var has that value.
#
# `lines:` are the robot's own words outside the dialogue acts: `clarify` when it did not
# understand (then it asks again; {said} is what it said last), `repeat` when asked to say it
# again, `unsure` (above), `closing` when the person ends the conversation.
format: 1
templates:
  # ------------------------------------------------------------------ root: greeting, set-up
  Salutation(Greet):
    - "Hi, my name is NAO. What's your name?"
    - "Hello there! I'm NAO, and you are?"
    - "Hi! I am NAO, the quiz robot. What is your name?"
    - "Hello! My name is NAO. Who am I talking to?"
  Salutation(Regreet):
    - "Welcome back, {name}! Nice to see you again."
    - "Hi {name}, good to see you again!"
    - "Oh, hello again, {name}! I remember you."
    - "{name}! Welcome back. I missed our quiz games."
  Request(Name):
    - "Sorry, what is your name?"
    - "I didn't catch your name. What is it?"
    - "And what should I call you?"
    - "Could you tell me your name, please?"
  Confirm(Name):
    - "Did you say {name}?"
    - "{name}, is that right?"
    - "Your name is {name}, did I get that right?"
    - "So you are {name}?"
  Apology(Name):
    - "Sorry, I did not get your name. Can you say it again?"
    - "Oops, I misheard your name. Could you repeat it?"
    - "I'm sorry, my ears are not perfect. What was your name again?"
  Salutation(WithName):
    - "Nice to meet you, {name}."
    - "Pleased to meet you, {name}!"
    - "Hello {name}, it is nice to meet you."
    - "Great to meet you, {name}!"
  Request(PlayGame):
    - "Do you want to play a quiz game?"
    - "Shall we play a quiz game?"
    - "Would you like to play a quiz with me?"
    - "How about a quiz game, {name}?"
  Request(PlayGameAgain):
    - "Are you sure? It is a fun game, and it does not take long."
    - "Really? Just a few questions, it will be fun!"
    - "Oh, come on, just one short game?"
  Provide(Instructions):
    - "One of us asks questions and offers possible answers. The other answers by selecting one of those answers."
    - "Here is how it works: one of us asks a question and gives some choices, and the other picks one of them."
    - "It is simple: the asker reads a question with a few possible answers, and the other one chooses an answer."
  Request(Asker):
    - "Do you want to ask me questions or shall I ask you?"
    - "Who asks first: you or me?"
    - "Would you like to ask the questions, or should I?"
    - "Shall I ask you, or do you want to ask me?"
  SwitchRole(Asker=robot):
    - "Okay, I'll ask you."
    - "Alright, I'll ask the questions."
    - "Fine, then I ask and you answer."
    - "Good, my turn to ask!"
  SwitchRole(Asker=user):
    - "Okay, let's switch roles. Now you ask me."
    - "Alright, your turn to ask me a question."
    - "Sure, you ask and I'll answer."
    - "Okay, now I am the one answering. Go ahead!"
  Request(KeepPlaying):
    - "Shall we keep playing?"
    - "Do you want to play some more?"
    - "Another round?"
    - "Shall we go on, {name}?"
  Stop(Game):
    - "I think that is enough for today."
    - "Let's stop here for today."
    - "That was a lot of questions. Let's call it a day."
  Provide(GlobalGameScore):
    - "Rounds you played with me in this session: {rounds}."
    - "In this session you got {score} questions right."
    - "Rounds played today: {rounds}, and you got {score} right."
    - "All in all, you got {score} questions right in this session."
  Request(GameFun):
    - "Did you like playing the quiz game?"
    - "Did you enjoy the game?"
    - "So, was it fun?"
    - "Did you have fun playing with me, {name}?"
  Confirm(PlayGame):
    - "So you want to play, did I get that right?"
    - "Just to be sure: do we play or not?"
    - "Did I get that right about playing?"
  Confirm(Asker):
    - "Did I get that right, about who asks?"
    - "Just to be sure: who asks the questions?"
    - "So who asks first, did I hear that right?"
  Confirm(GameFun):
    - "Did I get that right, about the fun?"
    - "Sorry, did you enjoy it or not?"
    - "Just to be sure: did you like the game?"
  Confirm(QuizGame):
    - "Did I get that right: do you want to keep playing?"
    - "Just to be sure: shall we go on or stop?"
    - "So do we continue or not?"
  Salutation(Closing,Fun):
    - "I am glad to hear that. It was nice playing with you, see you soon. Bye!"
    - "Great, I enjoyed it too! See you next time, {name}. Bye!"
    - "That makes me happy. Thanks for playing, and goodbye!"
    - "Wonderful! Come back soon for another quiz. Bye bye!"
  Salutation(Closing,NoFun):
    - "Sorry to hear that. Maybe next time it will be more fun. Bye!"
    - "Oh, that's a pity. I'll try to do better next time. Goodbye!"
    - "I'm sorry it was not more fun. See you, {name}!"
  Salutation(Closing,NoPlay):
    - "Okay, maybe another time. Bye!"
    - "No problem, some other day then. Goodbye!"
    - "Alright. Come back when you feel like a quiz. Bye!"
  Acknowledgement(UserName):
    - "Okay, got it."
    - "Alright, {name}."
    - "Got it, {name}."
  Acknowledgement(PlayGame):
    - "Okay, got it."
    - "Alright."
    - "Very good."
  Acknowledgement(Asker):
    - "Okay, got it."
    - "Alright, understood."
    - "Fine."
  Acknowledgement(QuizGame):
    - "Okay, got it."
    - "Alright."
    - "Understood."
  Acknowledgement(GameFun):
    - "Okay, got it."
    - "I see."
    - "Thanks for telling me."
  Apology(PlayGame):
    - "Sorry, I did not understand. Could you say that again?"
    - "Sorry, do you want to play or not?"
    - "I didn't get that. Shall we play?"
  Apology(Asker):
    - "Sorry, I did not understand. Could you say that again?"
    - "Sorry, who should ask, you or me?"
    - "I didn't get that. Do you want to ask, or shall I?"
  Apology(GameFun):
    - "Sorry, I did not understand. Could you say that again?"
    - "Sorry, was it fun or not?"
    - "I didn't quite get that. Did you like the game?"
  Request(AskerAgain):
    - "So, who asks first, you or me?"
    - "You decide: do you ask, or do I?"
    - "Let's settle it: are you asking or am I?"
  Offer(SwitchRole):
    - "Shall we switch roles?"
    - "Do you want to swap roles now?"
    - "How about we change roles?"
    - "Want to take turns the other way round now?"
  Provide(NewRound):
    - "Let's play another round with the same roles."
    - "Okay, one more round, same as before."
    - "Another round then, we keep our roles."
  Provide(GlobalGameScore,SoFar):
    - "Rounds played so far: {rounds}."
    - "Rounds done so far: {rounds}."
    - "Rounds played until now: {rounds}, and your score is {score}."
  Salutation(Closing,Thanks):
    - "Thank you for playing with me. Bye!"
    - "Thanks for the game, {name}. Goodbye!"
    - "It was a pleasure playing with you. See you soon!"

  # ---------------------------------------------------------------- both games: shared acts
  Provide(GameInstructions):           # the rules were given at the start: a start, not them again
    - "Right, let's begin!"
    - "Okay, here we go."
    - "Good, let's start this round."
  Confirm(Answer):
    - "Did you say {choice}?"
    - "{choice}, is that your answer?"
    - "Is {choice} your final answer?"
    - "So you pick {choice}?"
  Retrieve(GameScore):
    - "Let me count the points of this round."
    - "Let's see how this round went."
    - "Okay, time to count the right answers."
  Provide(GamePerformance,you):
    - "That was the round: you got {right} out of {asked} right."
    - "Well done, you got {right} questions out of {asked} right."
    - "End of the round! You answered {right} of {asked} correctly."
    - "You got {right} out of {asked} in this round."
  Provide(GamePerformance,I):
    - "That was the round: I got {right} out of {asked} right."
    - "Not bad, I got {right} questions out of {asked} right."
    - "End of the round! I answered {right} of {asked} correctly."
    - "I got {right} out of {asked} in this round."
  Express(Pride):
    - "Yay! I am so proud!"
    - "Woohoo, that went really well!"
    - "Yes! That was a great round!"
  Express(Sadness):
    - "Oh, that was a bit sad."
    - "Hmm, that round could have gone better."
    - "Oh well, we'll do better next time."
  # the robot's feeling follows the round's score, whichever of the two the policy chose
  # (both are allowed after any round, and the reward does not tell them apart):
  "Express(Pride) GameScore=bad":
    - "Oh well, we'll do better next time."
    - "Hmm, that round could have gone better."
    - "Never mind, the next round will be better."
  "Express(Sadness) GameScore=good":
    - "Yay! That was a great round!"
    - "Woohoo, that went really well!"
    - "Yes! I am so proud!"
  Provide(RunningScore):
    - "So far: {right} right out of {asked}."
    - "That makes {right} out of {asked} so far."
    - "The score is {right} out of {asked} for now."

  # ------------------------------------------------------------------ RobotAsks (M(1,0))
  Retrieve(Question)+Provide(Question)+Provide(Answers)+Request(Answer):
    - "Here is your question: {question} Your choices are: {choices}. What is your choice?"
    - "Here is a question: {question} The choices are {choices}. What do you say?"
    - "Here's one for you: {question} Your choices are {choices}. What do you think?"
    - "Listen carefully: {question} Choose from {choices}."
    - "Try this one: {question} The choices are {choices}. Which one is it?"
  Provide(Question,Again):
    - "Sure. The question is: {question} Your choices are: {choices}."
    - "Of course. Again: {question} The choices are {choices}."
    - "No problem. {question} You can choose {choices}."
  Classify(Answer):
    - "Let me check..."
    - "Hmm, let me see..."
    - "Okay, {choice}. Let's see..."
  Feedback(CorrectAnswer):
    - "Yes, correct."
    - "That's right, well done!"
    - "Correct! {answer} it is."
    - "Exactly right!"
  Feedback(IncorrectAnswer)+Request(AnswerAgain):
    - "That is not quite right. Which other choice is it?"
    - "No, it is not {choice}. Try again: which one is it?"
    - "Sorry, that's not it. Guess again: which one?"
    - "Not quite. Which other one could it be?"
  Provide(CorrectAnswer):
    - "The correct answer is {answer}."
    - "The right answer was {answer}."
    - "It was {answer}."
    - "Actually, the answer is {answer}."
  Request(AnswerAgain):
    - "Take a guess! Which one do you think it is?"
    - "Don't worry, just guess. Which one?"
    - "No idea? Pick the one that sounds best!"
  Provide(Hint):
    - "Here is a hint: it is not {wrong}."
    - "A little help: you can forget about {wrong}."
    - "I'll give you a clue: {wrong} is wrong."

  # ------------------------------------------------------------------- UserAsks (M(1,1))
  Request(Question):
    - "What is your question?"
    - "Okay, ask me a question."
    - "Go ahead, I'm ready for your question."
    - "What do you want to ask me?"
  Apology(Question):
    - "Sorry, I did not get that. Could you read the question again?"
    - "Sorry, could you repeat the question?"
    - "I missed that. Can you read the question once more?"
  Request(Answers):
    - "What are my choices?"
    - "And what are the choices?"
    - "Which answers can I choose from?"
  Provide(Answer):
    - "I think it is {choice}."
    - "I choose {choice}."
    - "My answer is {choice}."
    - "Hmm... {choice}!"
    - "I'll go with {choice}."
  Express(Success):
    - "Yay, I got it!"
    - "Yes! I knew it!"
    - "Great, one point for me!"
  Express(Failure)+Request(CorrectAnswer):
    - "Oh no. So what is the right answer?"
    - "Oh, too bad. Which one was it?"
    - "Oops! What is the correct answer then?"
  Acknowledgement(CorrectAnswer):
    - "I see, thank you."
    - "Ah, {answer}. Now I know."
    - "Oh, I'll remember that."
  Request(AnswersAgain):
    - "Could you read the choices again?"
    - "Sorry, what were the choices again?"
    - "Can you repeat the choices, please?"
  Provide(Answer,Guess):
    - "I have no idea. I will guess {choice}."
    - "That's a tough one. Maybe {choice}?"
    - "I'm not sure... let's say {choice}."

lines:
  clarify:
    - "Hmm, I didn't understand that. {said}"
    - "Sorry, I did not catch that. {said}"
    - "I'm not sure what you mean. {said}"
  repeat:
    - "Sure. {said}"
    - "Of course. {said}"
  unsure:
    - "Hmm, I really don't know."
    - "I have no idea, to be honest."
  way_on:
    - "Let me help: you can type {options}. {said}"
    - "If you are stuck, type {options}. {said}"
    - "To go on, you can type {options}. {said}"
  # the way on after one action (lines "way_on ACTION"): how to ask, where the person asks
  "way_on Salutation(Greet)":
    - "Just type your name, like 'I am Ada', or type {options}. {said}"
  "way_on Request(Name)":
    - "Just type your name, like 'I am Ada', or type {options}. {said}"
  "way_on Apology(Name)":
    - "Just type your name, like 'I am Ada', or type {options}. {said}"
  "way_on Request(Question)":
    - "You are the asker: type a question and its choices, like 'What is the capital of France?
       1 Paris, 2 Rome or 3 Madrid', or say 'you ask me', or type {options}. {said}"
  "way_on Apology(Question)":
    - "Type a question and its choices, like 'What is the capital of France? 1 Paris, 2 Rome or
       3 Madrid', or say 'you ask me', or type {options}. {said}"
  "way_on Request(Answers)":
    - "Type the choices, like '1 Paris, 2 Rome or 3 Madrid', or type {options}. {said}"
  ask_again:                      # the question in play asked again ("yes" is no choice)
    - "So, once more: {question} Your choices are {choices}. Which one is it?"
    - "The question again: {question} The choices are {choices}. What do you say?"
  later:
    - "Sure, I'll do that as soon as we can. {said}"
    - "Okay, in a moment. First: {said}"
  # under strict control the robot finishes the round it is in before it stops or switches:
  # it says so, and does it when the round is over (lines "not_yet ACT": for the person's act)
  not_yet:
    - "Let's finish this round first; then I'll do that. {said}"
  "not_yet Stop(Game)":
    - "Let's finish this round first, then we can stop. {said}"
    - "We can stop as soon as this round is over. First: {said}"
  "not_yet SwitchRole(Asker=user)":
    - "Let's finish this round first; then you can ask the questions. {said}"
    - "You can ask as soon as this round is over. First: {said}"
  "not_yet SwitchRole(Asker=robot)":
    - "Let's finish this round first; then I'll ask you. {said}"
    - "I'll ask you as soon as this round is over. First: {said}"
  # ... said when the round is over and the robot does it ("taken ACT": only where declared)
  "taken Stop(Game)":
    - "As you asked, let's stop here."
  "cannot Stop(Game)":            # "I want to stop" where nothing stops (a name, "did you like it?")
    - "Okay, we'll keep it short. {said}"
  cannot:                         # a request no later point of the game can do
    - "Sorry, I can't do that any more: our game is over. {said}"
  welcome_back:
    - "Good to see you again, {name}!"
    - "Welcome back, {name}! Nice to see you again."
  same_person:
    - "{name}! Have we played together before?"
  namesake:
    - "Then nice to meet you, {name}! I will keep your notes as {filed}."
  lost:
    - "I am having trouble understanding you, so let's stop here. Thank you, {name}. Bye!"
  closing:
    - "Okay, let's stop here. Thank you for playing with me, {name}. Bye!"
    - "Alright, that's it for today. Thanks for playing, {name}. Goodbye!"
