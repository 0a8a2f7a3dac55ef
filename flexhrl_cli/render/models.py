"""What `flexhrl fit` prints."""

from __future__ import annotations

from pathlib import Path

from rich.table import Table

from ..domain.model import Domain
from .console import escape


def fit_summary(domain: Domain, manifest: dict) -> Table:
    spec = domain.models
    assert spec is not None
    summary = manifest.get("corpus_summary", {})
    table = Table(title=f"{escape(domain.name)}: models fitted to {escape(spec.corpus)}",
                  title_justify="left", show_header=False)
    table.add_column("what", style="bold")
    table.add_column("value")
    table.add_row("corpus", f"{summary.get('dialogues', '?')} dialogues, "
                            f"{summary.get('turns', '?')}"
                  f" turns, {summary.get('user_turns', '?')} user turns")
    parts = manifest["parts"]
    if "user" in parts:
        chosen = manifest.get("fidelity", {}).get("user", {}).get("state_variables", {})
        kind = {"context": "Witten-Bell over (a_sys, previous user act), backing off to bigrams",
                "state": f"Witten-Bell over (a_sys, a state variable) for {len(chosen)} system "
                         f"acts, (a_sys, previous user act) for the rest, backing off to bigrams",
                "latent": f"{spec.kinds} latent kinds of person per dialogue (EM, weights "
                          f"{manifest.get('fidelity', {}).get('user', {}).get('weights')}), "
                          f"each the state model over {len(chosen)} system acts' variables"
                }.get(spec.user_model, "Witten-Bell bigrams")
        table.add_row("user", f"{kind} over {len(manifest['states']['a_usr'])} user "
                      f"acts × {len(manifest['states']['a_sys'])} system acts → {parts['user']}")
    for name, label in (("transitions", "T"), ("subtasks", "G")):
        if name in parts:
            part = parts[name]
            edges = sum(len(p) for p in part["parents"].values())
            seconds = manifest["seconds"].get(name, 0)
            table.add_row(label, f"{len(part['targets'])} targets, {edges} edges (hill climbing, "
                          f"BDeu) in {seconds:.1f} s → {part['bif']}")
    if "change" in parts:
        change = parts["change"]
        table.add_row("T changes", f"{change['changes']} joint changes; contexts per level "
                      f"(state, act+heard+relevant, act+relevant, act+heard, act): "
                      f"{', '.join(str(n) for n in change['contexts'])}; backoff to the network "
                      f"→ compiled.npz")
    fidelity = manifest.get("fidelity", {})
    held = manifest.get("held_out", {})
    if "transitions" in fidelity:
        t = fidelity["transitions"]
        table.add_row("held out", f"every {held.get('every', '?')}th dialogue: "
                      f"{len(held.get('dialogues', []))} dialogues, {t['turns']} turns")
        if t["next_state_accuracy"] is None:
            table.add_row("T fit", "not judged: no held-out turn")
        else:
            table.add_row("T fit", f"next-state accuracy {t['next_state_accuracy']:.3f}, "
                          f"never-seen joint states {t['never_seen_rate']:.3f} (the network "
                          f"alone: {t['network_next_state_accuracy']:.3f}, "
                          f"{t['network_never_seen_rate']:.3f})")
    if "user" in fidelity:
        u = fidelity["user"]
        if u["log_likelihood"] is None:
            table.add_row("user fit", f"not judged: no held-out user turn ({u['model']})")
        else:
            table.add_row("user fit", f"log-likelihood {u['log_likelihood']:.3f} per turn "
                          f"({u['model']}), bigram {u['bigram_log_likelihood']:.3f}")
    table.add_row("written", escape(str(Path(spec.output))))
    return table


def fidelity_table(rows, title: str) -> Table:
    """`flexhrl fidelity`: one line per policy and world."""
    table = Table(title=escape(title), title_justify="left")
    for name, justify in (("policy", "left"), ("control", "left"), ("trained in", "left"),
                          ("world", "left"), ("success", "right"), ("reward", "right"),
                          ("length", "right"), ("flexible / dialogue", "right"),
                          ("success gap to learnt", "right"),
                          ("act JS divergence to learnt", "right"),
                          ("learnt steps on acts not in corpus", "right"),
                          ("learnt steps off the support", "right")):
        table.add_column(name, justify=justify)
    for row in rows:
        for i, (world, s) in enumerate(row.summaries.items()):
            table.add_row(escape(row.label) if i == 0 else "", row.control if i == 0 else "",
                          row.trained_in if i == 0 else "", world, f"{s.success_rate:.3f}",
                          f"{s.average_reward:.1f}", f"{s.average_length:.1f}",
                          f"{s.flexible_transitions:.2f}",
                          f"{row.gap(world):.3f}" if world != "learnt" else "",
                          f"{row.divergence if world == 'declared' else row.corpus_divergence:.3f}"
                          if world != "learnt" else "",
                          f"{row.not_in_corpus_share:.1%}" if i == 0 else "",
                          _share(row.support) if i == 0 else "")
    return table


def _share(support: tuple[int, int] | None) -> str:
    if not support or not support[0]:
        return ""
    return f"{support[1] / support[0]:.1%}"


def ladder_table(ladder: dict, title: str) -> Table:
    """`flexhrl fidelity --ladder`: each policy in the fitted and the source world."""
    table = Table(title=escape(title), title_justify="left")
    for name, justify in (("policy", "left"), ("world", "left"), ("reward", "right"),
                          ("95 % interval", "right"), ("success", "right"),
                          ("95 % interval ", "right"), ("reward gap (fitted − source)", "right"),
                          ("fitted steps off the support", "right")):
        table.add_column(name, justify=justify)
    for row in ladder["policies"]:
        for i, world in enumerate(("fitted", "source")):
            w = row["worlds"][world]
            r, s = w["reward"], w["success"]
            table.add_row(escape(row["policy"]) if i == 0 else "", world, f"{r['mean']:.1f}",
                          f"[{r['low']:.1f}, {r['high']:.1f}]", f"{s['rate']:.3f}",
                          f"[{s['low']:.3f}, {s['high']:.3f}]",
                          f"{row['reward_gap']:+.1f}" if i == 0 else "",
                          f"{row['support']['share']:.1%}" if i == 0 else "")
    return table


def ladder_lines(ladder: dict, gap_limit: float, rho_target: float) -> list[str]:
    """The figures over the ladder, one line each."""
    rho, best, verdict = ladder["spearman"], ladder["best"], ladder["verdict"]
    lines = [f"Spearman rank correlation of the rewards: "
             f"{'undefined' if rho is None else f'{rho:.3f}'} (target ≥ {rho_target})",
             f"best policy: {best['fitted']} in the fitted world, {best['source']} in the source "
             f"world ({'the same' if best['agree'] else 'different'})"]
    if "fitted" in verdict:
        f, s = verdict["fitted"], verdict["source"]
        lines.append(f"verdict (full budget, flexible − strict): fitted world "
                     f"{f['flexible_minus_strict']:+.1f} ({f['winner']} wins), source world "
                     f"{s['flexible_minus_strict']:+.1f} ({s['winner']} wins): "
                     f"{'they agree' if verdict['agree'] else 'they DISAGREE'}")
    lines.append(f"largest |reward gap|: {ladder['largest_gap']:.1f} per dialogue "
                 f"({'within' if ladder['gaps_within'] else 'beyond'} {gap_limit:.0f})")
    pairs = ladder.get("source_unresolved") or []
    if pairs:
        dialogues = (ladder.get("settings") or {}).get("dialogues")
        at = f" at {dialogues} dialogues" if dialogues else ""
        lines.append(f"the source world cannot tell apart{at} (95 % intervals overlap): "
                     + "; ".join(f"{a} and {b}" for a, b in pairs)
                     + ". Their order there is not resolved, nor the part of the rank "
                       "correlation that depends on it; more --dialogues narrow the intervals")
    return lines


def not_in_corpus_lines(rows) -> list[str]:
    """One line per policy whose learnt-world dialogues use acts the corpus never shows."""
    lines = []
    for row in rows:
        if row.not_in_corpus:
            acts = ", ".join(f"{k} {v:.2f}" for k, v in
                             sorted(row.not_in_corpus.items(), key=lambda kv: -kv[1]))
            lines.append(f"{row.label}: {row.not_in_corpus_share:.1%} of its learnt-world steps "
                         f"are acts the corpus never shows (per dialogue: {acts}); the fitted "
                         f"world has no evidence for them and runs their declared effects")
    return lines
