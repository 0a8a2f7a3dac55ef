"""flexhrl fit DOMAIN"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from .common import SetOption, guarded


@guarded
def fit(
    domain: Annotated[Path, typer.Argument(help="Domain YAML file with a 'models:' section, "
                                                "e.g. domains/quiz.yaml.")],
    set_: SetOption = None,
) -> None:
    """Fit the user simulation and the T and G networks to the domain's corpus (pgmpy)."""
    from ..experiment.runs import check_models_folder
    from ..models.fit import fit_models
    from ..render.console import err, out
    from ..render.models import fit_summary
    from ..domain import load_domain

    spec = load_domain(domain, overrides=set_ or ())
    check_models_folder(spec)  # a missing corpus, or another domain's models folder: one line
    manifest = fit_models(spec, progress=lambda text: err.print(f"[cyan]{text}[/]"))
    out.print(fit_summary(spec, manifest))
