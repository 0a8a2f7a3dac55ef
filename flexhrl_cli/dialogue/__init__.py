"""Dialogue: NLU, NLG templates, question bank, user profiles and questionnaires."""
