# The world the bundled corpus (corpus.jsonl) was made in: who its simulated people were and
# how the scripted wizard treated their requests. make_corpus.py makes the corpus from it;
#   flexhrl fidelity domains/quiz.yaml --policy P --population domains/quiz/population.yaml
# runs the declared side of the comparison in it (docs/corpus-format.md).
format: flexhrl-population
version: 1
people:        # --set overrides of domains/quiz.yaml per kind of person, taken in turn
  follower: ["events.0.probability=0.005", "events.1.probability=0.005",
             "events.2.probability=0.003", "events.3.probability=0.05"]   # hardly any initiative
  average: []                                                            # the domain's own
  switcher: ["events.0.probability=0.15", "events.1.probability=0.15"]    # switches roles often
  quitter: ["events.2.probability=0.06", "events.3.probability=0.7"]      # stops, often resumes
wizard:
  follow: 0.5      # per turn, how likely a following wizard meets a pending request
  strict_every: 3  # every third dialogue comes from a wizard who never meets one (strict)
