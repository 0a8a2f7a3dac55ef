"""flexhrl info DOMAIN"""

from __future__ import annotations


from .common import DomainArgument, SetOption, guarded


@guarded
def info(
    domain: DomainArgument,
    set_: SetOption = None,
) -> None:
    """Show the hierarchy as a tree and each subtask's variables, actions and |S×A| (Table I).

    The last line says which engine training runs (FLEXHRL_ENGINE: auto, python or compiled)."""
    from ..experiment.train import engine_for
    from ..render.console import escape, out
    from ..render.info import hierarchy_tree, space_table
    from ..domain import load_domain

    spec = load_domain(domain, overrides=set_ or ())
    out.print(hierarchy_tree(spec))
    out.print(space_table(spec))
    out.print(f"engine: {escape(engine_for(spec))}", soft_wrap=True)
