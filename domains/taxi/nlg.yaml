# What the taxi says in `flexhrl play domains/taxi.yaml`: variations of every action of
# domains/taxi.yaml (format: flexhrl_cli/dialogue/nlg.py; docs/domain-spec.md, "play").
# Written for the flexhrl project.
#
# Placeholders: any variable of the domain is its value; the places (R, G, B, Y) are said with
# the first words of the `places` slot of the domain's `play:` section ("the red stand").
# `lines:` are the taxi's own words outside its actions (see domains/quiz/nlg.yaml).
format: 1
templates:
  # told once done: {taxiLoc} is where the taxi was, {now_taxiLoc} where it is; when it
  # slipped, {meant_taxiLoc} is where it meant to go (and only then is that variation said);
  # when it did not move at all (the edge of the town), {still_taxiLoc} is where it stayed
  north:
    - "[heads north from {taxiLoc}, now at {now_taxiLoc}]"
    - "[meant to head north from {taxiLoc} to {meant_taxiLoc}, but slipped: now at {now_taxiLoc}]"
    - "[can't head north from {taxiLoc}, the edge of the town: still at {still_taxiLoc}]"
    - "[meant to head north from {taxiLoc} to {meant_taxiLoc}, slipped: still at {still_taxiLoc}]"
  south:
    - "[heads south from {taxiLoc}, now at {now_taxiLoc}]"
    - "[meant to head south from {taxiLoc} to {meant_taxiLoc}, but slipped: now at {now_taxiLoc}]"
    - "[can't head south from {taxiLoc}, the edge of the town: still at {still_taxiLoc}]"
    - "[meant to head south from {taxiLoc} to {meant_taxiLoc}, slipped: still at {still_taxiLoc}]"
  east:
    - "[heads east from {taxiLoc}, now at {now_taxiLoc}]"
    - "[meant to head east from {taxiLoc} to {meant_taxiLoc}, but slipped: now at {now_taxiLoc}]"
    - "[can't head east from {taxiLoc}, the edge of the town: still at {still_taxiLoc}]"
    - "[meant to head east from {taxiLoc} to {meant_taxiLoc}, slipped: still at {still_taxiLoc}]"
  west:
    - "[heads west from {taxiLoc}, now at {now_taxiLoc}]"
    - "[meant to head west from {taxiLoc} to {meant_taxiLoc}, but slipped: now at {now_taxiLoc}]"
    - "[can't head west from {taxiLoc}, the edge of the town: still at {still_taxiLoc}]"
    - "[meant to head west from {taxiLoc} to {meant_taxiLoc}, slipped: still at {still_taxiLoc}]"
  pickup:
    - "[stops at {passengerLoc} and picks you up]"
  putdown:
    - "[stops at {now_passengerLoc} and lets you out]"
  hello:
    - "Hi there, this is your taxi! I am on my way to {passengerLoc}."
    - "Hello! Your taxi here, coming to pick you up at {passengerLoc}."
  askDestination:
    - "Where are you going?"
    - "Where would you like to go?"
    - "Where can I take you?"
  rejectDestination:              # after "no" to "Did you say ...?" too: no "I didn't get it"
    - "Sorry, say that again: where to?"
    - "Let me get it right this time: where are you going?"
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
  rejectPayment:                  # also the answer to "sorry, how much?": it was understood
    - "Once more: the fare is £7.50, seven pounds fifty."
    - "Let me say it again: the fare is £7.50."
  confirmPayment:                 # also the answer to "sorry, how much?": it says the fare
    - "It's £7.50, seven pounds fifty. Is that all right?"
    - "Seven pounds fifty, please: £7.50. All good?"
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
  way_on:                         # said at "where to?" and at the fare alike: both ways
    - "Just say 'here you go' when I ask for the fare, a stand (red, green, blue or yellow)
       when I ask where to, or type {options}. {said}"
    - "If you are stuck: 'here you go' pays the fare, a stand tells me where to go, or type
       {options}. {said}"
  go_on:                          # the way on where only "go on" is expected (the greeting)
    - "If you are stuck: press Enter or say hello, and I'll come for you, or type {options}. {said}"
    - "Just press Enter (or say hello) to let me come and get you, or type {options}. {said}"
  not_now:                        # why an act said clearly at the greeting does nothing there
    - "No need to pay yet: you pay when we get there."   # ("here you go"); then the taxi goes on
  later:                          # a destination said before the taxi asks: kept for "where to?"
    - "Okay, I'll remember that. {said}"
  cannot:                         # a request no later point of the ride can do
    - "Sorry, I can't do that now. {said}"
  "cannot Provide(Destination)":  # said at the fare: the ride is over
    - "We are already here, so I can't take you anywhere else now. {said}"
  # under strict control the taxi keeps to the route it acknowledged (no point can change it)
  "cannot ChangeDestination":
    - "Sorry, I can't change the route once we are on our way: I'll take you where we agreed."
  interject:
    - "(While we drive, press Enter to ride on, or speak to change where we go.)"
  closing:
    - "Alright, I'll stop here. Goodbye!"
