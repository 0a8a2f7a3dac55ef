"""The ``flexhrl`` command line: one thin typer command per file."""
