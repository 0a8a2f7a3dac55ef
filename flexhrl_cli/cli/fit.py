"""flexhrl fit DOMAIN"""

from __future__ import annotations


from .common import ModelsDomainArgument, SetOption, guarded


@guarded
def fit(
    domain: ModelsDomainArgument,
    set_: SetOption = None,
) -> None:
    """Fit the user simulation and the T and G networks to the domain's corpus (pgmpy)."""
    from ..models.fit import fit_models
    from ..render.console import err, out
    from ..render.models import fit_summary
    from ..domain import load_domain

    spec = load_domain(domain, overrides=set_ or ())
    manifest = fit_models(spec, progress=lambda text: err.print(f"[cyan]{text}[/]"))
    out.print(fit_summary(spec, manifest))
