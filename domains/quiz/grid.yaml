# When does a world fitted to example dialogues tell the truth about strict against flexible
# control? Each cell makes a corpus the Wizard-of-Oz way (make_corpus.py's people, a scripted
# wizard of the cell's design), fits the quiz's models to it, trains strict and flexible
# policies in the fitted world and runs them in the fitted world and in the world the corpus
# came from (fidelity --population). docs/grid.md describes the file and the table.
#   flexhrl grid domains/quiz/grid.yaml --quick        # the preset below: at most 15 min, 2 cores
#   flexhrl grid domains/quiz/grid.yaml                 # every cell (144)
# Designs, budgets and the quick preset were fixed before any grid was run (docs/grid.md).
format: flexhrl-grid
version: 1
domain: ../quiz.yaml
population: population.yaml     # the people of the bundled corpus; the wizard is the cell's
wizard_randomness: 0.3          # as make_corpus.py: how often the wizard takes any action
axes:
  follow: [1.0, 0.8, 0.5]       # per turn, how likely a following wizard meets a request
  strict_every: [0, 3]          # never-following dialogues: none, or every third (share 1/3)
  size: [21, 60]                # dialogues per corpus: the paper's 21, and the bundled 60
  corpus_seed: [0, 1, 2]        # three corpora of each design (seeds derived from --seed)
  user: [bigram, context-last, context-pending, state]   # the fitted user model (models.user)
  error_rate: [0.2]             # speech recognition errors, in the corpus and the fitted world
budget:
  runs: 5                       # training seeds per control, paired across controls and cells
  episodes: 3000                # training dialogues per run: the quiz's learning.episodes
  dialogues: 3000               # greedy dialogues per policy in each world (300 until the eleventh
  #                               session: one evaluation seed serves every cell, so its draw is
  #                               shared; docs/user-model-selection.md, "The evaluation's one draw")
quick:                          # 16 cells: the 60-dialogue corpora, two wizards, two user models
  axes:
    follow: [1.0, 0.5]
    strict_every: [0, 3]
    size: [60]
    corpus_seed: [0, 1]
    user: [bigram, context-pending]
  budget: {runs: 2, episodes: 3000, dialogues: 200}
