"""flexhrl fit DOMAIN"""

from __future__ import annotations


from .common import ModelsDomainArgument, SetOption, guarded


@guarded
def fit(
    domain: ModelsDomainArgument,
    set_: SetOption = None,
) -> None:
    """Fit the user simulation and the T and G networks to the domain's corpus (pgmpy).

    Warns when a random policy is much off the corpus's support, or rates rest on few firings."""
    from ..experiment.runs import check_models_folder
    from ..models.fit import fit_models
    from ..render.console import err, out
    from ..render.models import fit_summary
    from ..domain import load_domain

    spec = load_domain(domain, overrides=set_ or ())
    check_models_folder(spec)  # a missing corpus, or another domain's models folder: one line
    manifest = fit_models(spec, progress=lambda text: err.print(f"[cyan]{text}[/]"))
    out.print(fit_summary(spec, manifest))
    _warn_support(spec)
    _warn_few_firings(spec)


SHOWN = 4  # the few-firings warning names this many rates, the fewest first


def _warn_few_firings(spec) -> None:
    """A warning when some of the fallback person's fitted rates rest on few firings
    (``models.fallback: fitted``; docs/corpus-format.md, "Rates from few firings")."""
    from pathlib import Path

    from ..models.fallback import few_firings
    from ..readers.json import read_json
    from ..render.console import err
    from ..world.fallbackperson import FILE

    assert spec.models is not None
    if spec.models.fallback != "fitted":
        return
    few, count = few_firings(read_json(Path(spec.models.output) / FILE,
                                       what="fitted fallback person"))
    if few:
        err.print(f"[yellow]{few_firings_warning(few, count, spec.source)}[/]")


def few_firings_warning(few: list[dict], count: int, source: str = "DOMAIN") -> str:
    """The warning for :func:`flexhrl_cli.models.fallback.few_firings`'s ``few`` of ``count``
    fitted rates."""
    from ..models.fallback import FEW_FIRINGS

    def one(r: dict) -> str:
        kind = f"kind {r['kind']}, " if r["kind"] is not None else ""
        return (f"{kind}events[{r['index']}] ({r['name']}) {r['firings']:.1f} firings in "
                f"{r['opportunities']:.0f} chances")
    shown = "; ".join(one(r) for r in few[:SHOWN]) + ("; ..." if len(few) > SHOWN else "")
    return (f"warning: {len(few)} of the {count} fitted rates of the person rest on fewer than "
            f"{FEW_FIRINGS:g} firings in the corpus ({shown}). A rate from n firings is "
            f"uncertain by about 1/√n of itself (n = 4: by half), so what the fitted world pays "
            f"a policy moves with the corpus's chance; `flexhrl evaluate {source} --policy "
            f"POLICY --bootstrap 20` says by how much, and with `--against OTHER` whether "
            f"one policy's lead over another stands beyond it (docs/corpus-format.md, \"Rates "
            f"from few firings\"). More dialogues would narrow it.")


def _warn_support(spec) -> None:
    """The random policy's steps off the support, and a warning when they are many (docs/
    corpus-format.md, "The support")."""
    from ..experiment.ladder import CHECK_DIALOGUES, WARN_SHARE, support_check
    from ..render.console import err

    assert spec.models is not None
    if not spec.models.min_support or not (spec.models.user or spec.models.transitions):
        return
    check = support_check(spec)
    shares = ", ".join(f"{c} {v['share']:.1%}" for c, v in check.items())
    err.print(f"support (models.support.min_count {spec.models.min_support}): the uniformly "
              f"random policy spends {shares} of its fitted-world steps off the corpus's "
              f"support ({CHECK_DIALOGUES} dialogues per control)")
    worst = max(check, key=lambda c: check[c]["share"])
    if check[worst]["share"] > WARN_SHARE:
        text = support_warning(worst, check[worst]["share"], spec.models.fallback,
                               spec.models.subtask_fallback)
        err.print(f"[yellow]{text}[/]")


def support_warning(control: str, share: float, fallback: str = "declared",
                    rules: str = "declared") -> str:
    """What a share off the support above ``WARN_SHARE`` means for the fitted world's figures
    (``fallback``: ``models.fallback``, the person who answers there; ``rules``:
    ``models.subtask_fallback``, G's rules there)."""
    from ..experiment.ladder import WARN_SHARE

    person = ("the YAML's person at event rates fitted to the corpus, still not the people who "
              "made it" if fallback == "fitted" else
              "the YAML's person rather than the people who made the corpus")
    person += (" and G's rules at probabilities fitted to the corpus" if rules == "fitted" else
               " and the YAML's G rules")
    return (f"warning: the corpus leaves much of what a policy may do unsupported: a random "
            f"{control} policy spends {share:.1%} of its steps off the support (more than "
            f"{WARN_SHARE:.0%}). There the fitted world runs the declared world's step, "
            f"{person}, so its rewards for such policies may be far from theirs (docs/grid.md). "
            f"More dialogues, or dialogues where the wizard does what the policy does, would "
            f"cover it.")
