"""Learnt models of a domain's dynamics (Cuayáhuitl et al. 2014, section 5.1).

``bayesnet`` learns the state transition network over {f_i, f'_i, a} and the subtask transition
network over {f_i, a, m, m'} with pgmpy, and compiles each class label's conditional table to
numpy so that the training loop samples without calling pgmpy.  pgmpy is imported lazily inside
its functions (``import pgmpy`` takes about 2 s), never by importing this package.  ``fit``
fits the user, T and G to a corpus (``corpus``, recorded by ``recording``) and reads them back
for the world (``read_fitted``); ``classifier`` fits the dialogue-act recogniser's naive-Bayes
network.  pgmpy is imported in no other room.
"""
