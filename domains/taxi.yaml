# The interactive taxi of Cuayáhuitl, Kruijff-Korbayová & Dethlefs (ACM TiiS 2014), section 3:
# Fig. 1 (state variables and actions), Table I (hierarchy), Table II (goal and terminal states),
# Table III (a passenger who changes their destination while the taxi navigates).
# User manual: docs/domains/taxi.md.  Format reference: docs/domain-spec.md.
format: 1
name: taxi
description: >
  A taxi on a 10x5 grid must pick a passenger up at one of four landmarks, ask where they
  want to go (speech recognition is right 80 % of the time), drive there (each move goes
  the wrong way 20 % of the time), collect the fare and say goodbye. The passenger may
  change their mind about the destination while the taxi drives.
discount: 0.95
grammar: ../grammars/taxi.cfg

variables:
  # --- the seven state variables of Fig. 1 (6,000,000 state-actions as one flat MDP) ---
  taxiLoc: {grid: {width: 10, height: 5}}          # values "x,y"; north is y+1, east is x+1
  passengerLoc: [R, G, B, Y, Taxi]
  passengerDest: [R, G, B, Y, unknown]             # the destination the taxi has acknowledged
  destination: [unrequested, requested, confirmed, rejected, acknowledged]
  payment: [unrequested, requested, confirmed, rejected, acknowledged]
  salutation: [none, greeted, closed]
  confScore: [none, low, medium, high]
  # --- what only the simulated world knows (not part of any subtask's state) ---
  wantedDest: {values: [R, G, B, Y], hidden: true}    # where the passenger really wants to go
  heardDest: {values: [R, G, B, Y], hidden: true}     # what speech recognition heard
  fareHeard: {values: [right, wrong], hidden: true}   # whether the fare exchange was understood
  changedMind: {values: ["no", "yes"], hidden: true}  # the passenger changes their mind once at most

maps:
  landmark: {R: "0,4", B: "3,0", G: "4,4", Y: "8,0"}

start:
  - uniform: {taxiLoc: all, passengerLoc: [R, G, B, Y]}
  - copy: {wantedDest: passengerLoc}       # p = 0: always "a random other value"
    p: 0.0
    otherwise: other
  - set: {passengerDest: unknown, destination: unrequested, payment: unrequested,
          salutation: none, confScore: none, heardDest: R, fareHeard: right, changedMind: "no"}

success: "passengerLoc == wantedDest and payment == acknowledged and salutation == closed"

episode: {max_steps: 400}

# The world fitted to example dialogues (`flexhrl fit domains/taxi.yaml`, `--world learnt`): the
# user's acts, T and G from domains/taxi/corpus.jsonl, a SYNTHETIC corpus made in the declared
# world by domains/taxi/make_corpus.py (docs/corpus-format.md, "The bundled taxi corpus").
# The declared world stays the default (`world: declared`): the taxi is the paper's declared MDP.
models:
  corpus: taxi/corpus.jsonl
  output: taxi/models
  world: declared               # train, simulate, evaluate, compare, gym: --world declared unless asked
  user: context                 # user acts: Witten-Bell over (a_sys, the passenger's last act)
  transitions: corpus           # T: joint changes, backing off to a Bayesian network
  subtask_transitions: corpus   # G: a Bayesian network over {m, f_i, a_sys, a_usr, m'}
  # the taxi's recognition is declared in its effects (heardDest right at 80 %, confScore), so the
  # recognised act is the act; an annotated log holds the hidden state: where the passenger
  # really wants to go, what the recogniser heard, whether the fare was understood, and whether
  # they changed their mind (docs/corpus-format.md says why)
  logged: [wantedDest, heardDest, fareHeard, changedMind]
  recognition: {error_rate: 0.0}
  structure: {max_indegree: 3}
  support: {min_count: 5}       # fewer corpus turns: the declared step (docs/corpus-format.md)

learning:
  episodes: 4000
  alpha: 0.2
  epsilon: {start: 1.0, end: 0.01, decay: 0.8}    # linear decay over the first 80 % of episodes

actions:
  north: &move
    say: "[drives north]"
    effects:
      - move: {taxiLoc: north}
        p: 0.8
        otherwise: neighbour                # a random neighbouring cell otherwise
  south: {say: "[drives south]", effects: [{move: {taxiLoc: south}, p: 0.8, otherwise: neighbour}]}
  east: {say: "[drives east]", effects: [{move: {taxiLoc: east}, p: 0.8, otherwise: neighbour}]}
  west: {say: "[drives west]", effects: [{move: {taxiLoc: west}, p: 0.8, otherwise: neighbour}]}
  pickup:
    say: "[picks the passenger up]"
    precondition: "passengerLoc != Taxi and taxiLoc == landmark[passengerLoc]"
    effects: [{set: {passengerLoc: Taxi}}]
  putdown:
    say: "[puts the passenger down]"
    precondition: "passengerLoc == Taxi and taxiLoc in [\"0,4\", \"3,0\", \"4,4\", \"8,0\"]"
    effects:
      - {set: {passengerLoc: R}, when: "taxiLoc == landmark[R]"}
      - {set: {passengerLoc: B}, when: "taxiLoc == landmark[B]"}
      - {set: {passengerLoc: G}, when: "taxiLoc == landmark[G]"}
      - {set: {passengerLoc: Y}, when: "taxiLoc == landmark[Y]"}
  askDestination:
    say: "Where are you going?"
    precondition: "destination == unrequested"
    effects: &hear
      - copy: {heardDest: wantedDest}       # speech recognition: right with p = 0.8
        p: 0.8
        otherwise: other
        user: "To location '{wantedDest}' please."
        act: Provide(Destination)
      - {set: {destination: requested}}
      - {choose: {confScore: {high: 0.3, medium: 0.6, low: 0.1}}, when: "heardDest == wantedDest"}
      - {choose: {confScore: {high: 0.1, medium: 0.3, low: 0.6}}, when: "heardDest != wantedDest"}
  rejectDestination:
    say: "Say that again."
    precondition: "destination in [requested, rejected]"
    effects: *hear
  confirmDestination:
    say: "Location '{heardDest}'?"
    precondition: "destination == requested"
    effects:
      - {set: {destination: confirmed, confScore: high}, when: "heardDest == wantedDest", user: "Yes.",
         act: Confirm(yes)}
      - {set: {destination: rejected, confScore: low}, when: "heardDest != wantedDest", user: "No, '{wantedDest}'.",
         act: Confirm(no)+Provide(Destination)}
  acknowledgeDestination:
    say: "Okay, to location '{heardDest}'."
    precondition: "destination in [requested, confirmed]"
    effects: [{copy: {passengerDest: heardDest}}, {set: {destination: acknowledged}}]
  askPayment:
    say: "The fare is £7.50."
    precondition: "payment == unrequested"
    effects: &fare
      - {choose: {fareHeard: {right: 0.8, wrong: 0.2}}, user: "Seven fifty?", act: Provide(Payment)}
      - {set: {payment: requested}}
      - {choose: {confScore: {high: 0.3, medium: 0.6, low: 0.1}}, when: "fareHeard == right"}
      - {choose: {confScore: {high: 0.1, medium: 0.3, low: 0.6}}, when: "fareHeard == wrong"}
  rejectPayment:
    say: "Sorry, how much did you say?"
    precondition: "payment in [requested, rejected]"
    effects: *fare
  confirmPayment:
    say: "That's right, seven fifty."
    precondition: "payment == requested"
    effects:
      - {set: {payment: confirmed, confScore: high}, when: "fareHeard == right", user: "There you go.",
         act: Confirm(yes)}
      - {set: {payment: rejected, confScore: low}, when: "fareHeard == wrong", user: "Sorry, what?",
         act: Request(Repeat)}
  acknowledgePayment:
    say: "Thank you!"
    precondition: "payment in [requested, confirmed]"
    effects: [{set: {payment: acknowledged}}]
  hello:
    say: "Hi there!"
    precondition: "salutation == none"
    effects: [{set: {salutation: greeted}}]
  bye:
    say: "Good bye!"
    precondition: "salutation == greeted and payment == acknowledged"
    effects: [{set: {salutation: closed}}]

subtasks:
  root:
    variables: [passengerLoc, passengerDest, payment, salutation]
    actions: [get, put, where, pay, hello, bye]
    # the goal of Table II, judged against where the passenger really wants to be
    goal: "passengerLoc == wantedDest and payment == acknowledged and salutation == closed"
    terminal: "salutation == closed"
    initial_states: $root
    q: tabular
    rewards: {goal: 100}
  get:
    variables: [passengerLoc, taxiLoc]
    actions: ["nav(*)", pickup]
    precondition: "passengerLoc != Taxi and passengerLoc != passengerDest"
    terminal: "passengerLoc == Taxi"
    initial_states: $get
    q: tabular
    rewards: {terminal: 100}
  put:
    variables: [passengerLoc, passengerDest, taxiLoc]
    actions: ["nav(*)", putdown]
    precondition: "passengerLoc == Taxi and passengerDest != unknown"
    goal: "passengerLoc == passengerDest"
    terminal: "passengerLoc != Taxi"
    initial_states: $put
    q: tabular
    rewards: {goal: 100}
  nav:
    parameters: {L: [R, B, G, Y]}          # four subtasks nav(R), nav(B), nav(G), nav(Y)
    variables: [taxiLoc]
    actions: [north, south, east, west]
    goal: "taxiLoc == landmark[{L}]"
    q: linear
    rewards: {goal: 100}
  where:
    variables: [destination, confScore]
    actions: [askDestination, confirmDestination, rejectDestination, acknowledgeDestination]
    goal: "destination == acknowledged and passengerDest == wantedDest"   # acknowledged right
    terminal: "destination == acknowledged"
    initial_states: $where
    q: linear
    rewards: {goal: 100}
  pay:
    variables: [payment, confScore]
    actions: [askPayment, confirmPayment, rejectPayment, acknowledgePayment]
    precondition: "passengerLoc == passengerDest"
    goal: "payment == acknowledged and fareHeard == right"
    terminal: "payment == acknowledged"
    initial_states: $pay
    q: linear
    rewards: {goal: 100}

# Table III, line 20: while the taxi drives the passenger, they may ask for another destination.
events:
  - name: change of destination
    probability: 0.08                       # per primitive step while the condition holds
    subtasks: ["nav(*)"]
    when: "passengerLoc == Taxi and destination == acknowledged and changedMind == no"
    effects:
      - copy: {wantedDest: wantedDest}
        p: 0.0
        otherwise: other
      - copy: {heardDest: wantedDest}
        p: 0.8
        otherwise: other
        user: "Take me to '{wantedDest}' instead."
        act: ChangeDestination
      - {set: {destination: requested, changedMind: "yes"}}
      - {choose: {confScore: {low: 0.6, medium: 0.3, high: 0.1}}}

# The subtask transition function G, declared (honoured under flexible control only).
transitions:
  - {from: ["nav(*)", put, get, pay], when: "destination == requested", to: where}

# `flexhrl play domains/taxi.yaml`: you are the passenger (docs/domain-spec.md, "play").
# None of this changes a simulation (it is left out of the domain's hash).
play:
  templates: taxi/nlg.yaml
  utterances: taxi/utterances.yaml
  speaker: TAXI
  slots:
    places:                     # the words that name a stand, in what you type and the taxi says
      variables: [wantedDest, heardDest, passengerDest, passengerLoc]
      words:
        R: [the red stand, red stand, red, the red one, R]
        G: [the green stand, green stand, green, the green one, G]
        B: [the blue stand, blue stand, blue, the blue one, B]
        Y: [the yellow stand, yellow stand, yellow, the yellow one, Y]
  # what your acts mean after each of the taxi's actions (its effects carry no act labels)
  replies:
    hello: {Salutation(Greet): {}}
    askDestination: &destination-replies
      Provide(Destination): {wantedDest: "{places}", heardDest: "{places}"}
    rejectDestination: *destination-replies
    confirmDestination:
      Confirm(yes): {wantedDest: "{heardDest}"}
      Confirm(no): {wantedDest: "!{heardDest}"}       # not what it heard (you say where next)
      Confirm(no)+Provide(Destination): {wantedDest: "{places}", heardDest: "{places}"}
    askPayment: &fare-replies
      Provide(Payment): {fareHeard: right}
      Request(Repeat): {fareHeard: wrong}
    rejectPayment: *fare-replies
    confirmPayment:
      Confirm(yes): {fareHeard: right}
      Provide(Payment): {fareHeard: right}
      Confirm(no): {fareHeard: wrong}
      Request(Repeat): {fareHeard: wrong}
  confidence: {variable: confScore, levels: {low: 0.0, medium: 0.6, high: 0.9}}
  # while the taxi drives, you may speak between its moves: a change of destination is the
  # declared event (Table III), honoured at once under flexible control (G), not under strict
  interject:
    subtasks: ["nav(*)"]
    acts:
      ChangeDestination:
        event: change of destination
        set: {wantedDest: "{places}", heardDest: "{places}"}
  acts:
    repeat: ["Request(Repeat)"]
    # the greeting expects only this: Enter is it, and anything understood counts as it ("blue"
    # at the greeting is the destination, kept for "where to?")
    acknowledge: ["Salutation(Greet)"]
    # "No, the red one" gives the place for the taxi's next "where to?": it is not asked again
    later: ["Provide(Destination)"]
    # "here you go" before the ride: no effect there, and the taxi says why (lines: not_now)
    not_now: ["Provide(Payment)"]
  # at the greeting (it expects only "go on"), words that say another act at 0.9 or more from
  # the words alone are that act, not the greeting: "here you go" is a payment (the taxi says
  # why not yet); 0.9 by docs/domain-spec.md's rule (go-on points), held out at 12/12 right
  words_alone: 0.9
  # the recogniser takes no act the typed words give under 0.1 of the best act's probability
  # from the words alone ("no" at the fare is no payment, "stop" at "Did you say the blue
  # stand?" no yes); 0.1 by docs/domain-spec.md's rule ("Everyday replies": fewest wrong labels
  # on domains/taxi/everyday.yaml's dev half, held-out accuracy within 1 point)
  text_support: 0.1
  repeat_limit: 3                # the taxi's words: never one line more than three times in a row
  questionnaire:                 # rated 1-5 after the ride (Table VI's questions, for a taxi)
    Q1: "Was the taxi easy to understand?"
    Q2: "Did the taxi understand what you said?"
    Q3: "Was it easy to tell the taxi where to go?"
    Q4: "Was it easy to change your destination on the way?"
    Q5: "Was the pace of the ride and the talk appropriate?"
    Q6: "Did you know what you could say at each point?"
    Q7: "Was the taxi fast and quick to reply to you?"
    Q8: "Did the taxi work the way you expected it?"
    Q9: "Would you take this taxi again?"
  # off-topic replies: the None class of the word model beside the network; an act whose words
  # support it against None below 0.1 is not taken ("can you tell me a joke" at the fare is no
  # payment); 0.1 by docs/domain-spec.md's rule ("Everyday replies", candidate C)
  off_topic: taxi/off_topic.yaml
  word_support: 0.1
