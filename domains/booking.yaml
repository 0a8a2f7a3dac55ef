# A restaurant booking: three sub-dialogues (day, time, party size) that the customer switches
# between. The three are ONE template, `slot`, instantiated three times.
# User manual: docs/domains/booking.md.  Format reference: docs/domain-spec.md.
format: 1
name: booking
description: >
  A booking agent asks for the day, the time and the number of people. Speech recognition
  is right 75 % of the time and comes with a confidence of none, low, medium or high (the
  paper's Beta(6,2) and Beta(2,6) scores, put into three bins). The agent confirms what it
  heard, or accepts it without asking; accepting a misheard value ruins the booking. While
  one sub-dialogue is going on, the customer may bring up another one on their own.
discount: 0.95

# `topic` names the sub-dialogue in focus; the root sets it to `none`.
focus_variable: topic
focus_values: {root: none}

variables:
  topic: [none, Day, Time, Party]
  booked: ["no", "yes"]

templates:
  slot:
    description: Ask for one value, then confirm it or accept it, depending on the confidence.
    parameters: [S, label, choices]     # {name} (the instance's subtask name) comes for free
    variables:
      "{S}": [empty, heard, done]                                   # where this slot stands
      "conf-{S}": {values: [none, low, medium, high], bins: {low: 0.4, medium: 0.7, high: 1.0}}
      "want-{S}": {values: "{choices}", hidden: true}               # what the customer wants
      "right-{S}": {values: ["yes", "no"], hidden: true}            # heard right?
    start:
      - uniform: {"want-{S}": all}
    actions:
      "ask-{S}":
        say: "Which {label} would you like?"
        precondition: "{S} == empty"
        effects:
          - {set: {"{S}": heard}, user: "{want-{S}}, please."}
          - &recognise {choose: {"right-{S}": {"yes": 0.75, "no": 0.25}}}
          - &good {beta: {"conf-{S}": [6, 2]}, when: "right-{S} == yes"}
          - &bad {beta: {"conf-{S}": [2, 6]}, when: "right-{S} == no"}
      "confirm-{S}":
        say: "Did I get the {label} right?"
        precondition: "{S} == heard"
        effects:
          - {set: {"{S}": done, "conf-{S}": none}, when: "right-{S} == yes", user: "Yes."}
          - {set: {"{S}": empty, "conf-{S}": none}, when: "right-{S} == no", user: "No."}
      "accept-{S}":
        say: "Fine, the {label} is noted."
        precondition: "{S} == heard"
        effects: [{set: {"{S}": done, "conf-{S}": none}}]
    subtask:
      variables: ["{S}", "conf-{S}"]
      actions: ["ask-{S}", "confirm-{S}", "accept-{S}"]
      goal: "{S} == done"
      q: tabular
      rewards:
        turn: -1                        # each system turn costs 1
        rules:
          - {when: true, value: -1, actions: ["confirm-{S}"]}   # the customer's answer: a turn too
          - {when: "right-{S} == no", value: -10, actions: ["accept-{S}"]}  # reads a hidden var
    events:
      - name: "the customer brings up the {label}"
        probability: 0.1
        when: "{S} == empty and topic not in [none, {name}]"
        effects:
          - {set: {"{S}": heard, topic: "{name}"}, user: "Oh, and the {label}: {want-{S}}."}
          - *recognise
          - *good
          - *bad
    transitions:
      - {when: "topic == {name}", to: "{name}"}   # G: follow the customer to this sub-dialogue

success: "booked == yes and right-day == yes and right-time == yes and right-party == yes"
episode: {max_steps: 80}
learning: {episodes: 3000, alpha: 0.2}

actions:
  book:
    say: "Your table is booked."
    precondition: "day == done and time == done and party == done"
    effects: [{set: {booked: "yes"}}]

subtasks:
  root:
    variables: [day, time, party]
    actions: [Day, Time, Party, book]
    goal: "booked == yes"
    q: tabular
    rewards:
      turn: -1
      rules:
        - {when: "booked == yes and right-day == yes and right-time == yes and right-party == yes",
           value: 20}
  Day: {template: slot, with: {S: day, label: day, choices: [friday, saturday, sunday]}}
  Time: {template: slot, with: {S: time, label: time, choices: ["7pm", "8pm", "9pm"]}}
  Party: {template: slot, with: {S: party, label: party size, choices: [two, four, six]}}
