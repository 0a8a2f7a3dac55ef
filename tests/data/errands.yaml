# A test domain for the dialogue reward (tests/engine/test_dialogue_reward.py): three sibling
# errands under the root, and a user who switches between them.  Every errand step costs 1, the
# root's goal is worth 20 and nothing else is a real reward, so every dialogue, under strict or
# flexible control, must score 20·[goal] − (errand steps).  Under flexible control a switch is a
# case-2 transition (the sibling is not on the stack), and a switch back while the sibling runs
# is a case-1 jump.
format: 1
name: errands
description: >
  An assistant runs three errands for a user (book a hotel, a taxi and a table), each in two
  steps, then says goodbye. While an errand runs, the user may ask for another one.
discount: 0.95

variables:
  hotelState: [todo, half, done]
  taxiState: [todo, half, done]
  tableState: [todo, half, done]
  topic: [none, hotel, taxi, table]     # the errand the user just asked for
  closed: ["no", "yes"]

start:
  - set: {hotelState: todo, taxiState: todo, tableState: todo, topic: none, closed: "no"}

success: "hotelState == done and taxiState == done and tableState == done and closed == yes"

episode: {max_steps: 60}

learning:
  episodes: 300
  alpha: 0.3
  epsilon: {start: 1.0, end: 0.0, decay: 0.7}

x-anchors:
  - &forget {set: {topic: none}}

actions:
  workHotel:
    say: "[books the hotel]"
    precondition: "hotelState != done"
    effects:
      - *forget
      - {set: {hotelState: done}, when: "hotelState == half"}
      - {set: {hotelState: half}, when: "hotelState == todo"}
  workTaxi:
    say: "[books the taxi]"
    precondition: "taxiState != done"
    effects:
      - *forget
      - {set: {taxiState: done}, when: "taxiState == half"}
      - {set: {taxiState: half}, when: "taxiState == todo"}
  workTable:
    say: "[books the table]"
    precondition: "tableState != done"
    effects:
      - *forget
      - {set: {tableState: done}, when: "tableState == half"}
      - {set: {tableState: half}, when: "tableState == todo"}
  chat:
    say: "Lovely weather."
    effects: [*forget]
  bye:
    say: "All done, goodbye!"
    precondition: "hotelState == done and taxiState == done and tableState == done"
    effects: [{set: {closed: "yes"}}]

subtasks:
  root:
    variables: [hotelState, taxiState, tableState, closed]
    actions: [bookHotel, bookTaxi, bookTable, bye]
    goal: "closed == yes and hotelState == done and taxiState == done and tableState == done"
    terminal: "closed == yes"
    q: tabular
    rewards: {goal: 20}
  bookHotel:
    variables: [hotelState]
    actions: [workHotel, chat]
    precondition: "hotelState != done"
    goal: "hotelState == done"
    q: tabular
    rewards: {step: -1, goal: 5}
  bookTaxi:
    variables: [taxiState]
    actions: [workTaxi, chat]
    precondition: "taxiState != done"
    goal: "taxiState == done"
    q: tabular
    rewards: {step: -1, goal: 5}
  bookTable:
    variables: [tableState]
    actions: [workTable, chat]
    precondition: "tableState != done"
    goal: "tableState == done"
    q: tabular
    rewards: {step: -1, goal: 5}

events:
  - name: the user asks for another errand
    probability: 0.3
    subtasks: [bookHotel, bookTaxi, bookTable]
    effects:
      - {choose: {topic: {hotel: 0.34, taxi: 0.33, table: 0.33}}, user: "And the {topic}?"}

transitions:
  - {when: "topic == hotel and hotelState != done", to: bookHotel}
  - {when: "topic == taxi and taxiState != done", to: bookTaxi}
  - {when: "topic == table and tableState != done", to: bookTable}
