# What the taxi says in `flexhrl play domains/taxi.yaml`: variations of every action of
# domains/taxi.yaml (format: flexhrl_cli/dialogue/nlg.py; docs/domain-spec.md, "play").
# Written for the flexhrl project.
#
# Placeholders: any variable of the domain is its value; the places (R, G, B, Y) are said with
# the first words of the `places` slot of the domain's `play:` section ("the red stand").
# `lines:` are the taxi's own words outside its actions (see domains/quiz/nlg.yaml).
format: 1
templates:
  north: ["[drives north from {taxiLoc}]"]
  south: ["[drives south from {taxiLoc}]"]
  east: ["[drives east from {taxiLoc}]"]
  west: ["[drives west from {taxiLoc}]"]
  pickup:
    - "[stops at {passengerLoc} and picks you up]"
  putdown:
    - "[stops at {passengerDest} and lets you out]"
  hello:
    - "Hi there, this is your taxi! I am on my way to {passengerLoc}."
    - "Hello! Your taxi here, coming to pick you up at {passengerLoc}."
  askDestination:
    - "Where are you going?"
    - "Where would you like to go?"
    - "Where can I take you?"
  rejectDestination:
    - "Sorry, say that again: where to?"
    - "I didn't get the place. Where are you going?"
  confirmDestination:
    - "{heardDest}, is that right?"
    - "Did you say {heardDest}?"
    - "So, to {heardDest}?"
  acknowledgeDestination:
    - "Okay, to {heardDest}."
    - "Alright, {heardDest} it is."
  askPayment:
    - "Here we are. The fare is £7.50."
    - "That will be £7.50, please."
  rejectPayment:
    - "Sorry, how much did you give me?"
    - "Sorry, I didn't catch that. The fare is £7.50."
  confirmPayment:
    - "That's right, seven fifty."
    - "Seven fifty, thank you. All good?"
  acknowledgePayment:
    - "Thank you!"
    - "Thanks very much!"
  bye:
    - "Good bye, and have a nice day!"
    - "Bye! Enjoy your day."

lines:
  clarify:
    - "Sorry, I didn't understand that. {said}"
    - "Pardon? {said}"
  repeat:
    - "{said}"
  unsure:
    - "Hmm."
  interject:
    - "(While we drive, press Enter to ride on, or speak to change where we go.)"
  closing:
    - "Alright, I'll stop here. Goodbye!"
