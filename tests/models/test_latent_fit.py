"""``models.user: latent`` end to end: the spec's ``kinds``, ``flexhrl fit``'s user.json and
held-out figure, the learnt world drawing one kind per dialogue, and K = 1 as the state model.

The corpus is test_fit.py's: 8 synthetic quiz dialogues in a temporary directory, networks
with their required parents only (``max_indegree`` 2), so that fitting takes seconds.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from typer.testing import CliRunner

pytest.importorskip("pgmpy")

from flexhrl_cli.cli.main import app  # noqa: E402
from flexhrl_cli.experiment.train import TrainConfig, engine_for, train  # noqa: E402
from flexhrl_cli.models.corpus import write_corpus  # noqa: E402
from flexhrl_cli.models.fit import fit_models, read_fitted  # noqa: E402
from flexhrl_cli.world.latentuser import LatentUser  # noqa: E402
from .test_fit import QUIZ, import_make_corpus, load_quiz  # noqa: E402

runner = CliRunner()


@pytest.fixture(scope="module")
def folder(tmp_path_factory) -> Path:
    directory = tmp_path_factory.mktemp("quiz-latent")
    header, turns = import_make_corpus().generate(8, 3, 0.2, 0.3)
    write_corpus(directory / "corpus.jsonl", header, turns, domain=load_quiz(directory))
    return directory


def fitted_domain(folder: Path, name: str, **models):
    out = folder / name
    domain = load_quiz(folder, **{"models.output": out, **{f"models.{k}": v
                                                          for k, v in models.items()}})
    return domain, fit_models(domain)


@pytest.fixture(scope="module")
def latent2(folder):
    return fitted_domain(folder, "latent2", user="latent", kinds=2)


def test_fit_writes_a_latent_user_model_and_its_mixture_likelihood(latent2):
    domain, manifest = latent2
    user = manifest["fidelity"]["user"]
    assert user["model"] == "latent" and user["kinds"] == 2
    assert len(user["weights"]) == 2 and sum(user["weights"]) == pytest.approx(1, abs=1e-3)
    assert user["log_likelihood"] < 0 and user["turns"] > 0
    data = json.loads((Path(domain.models.output) / "user.json").read_text())
    assert data["format"] == LatentUser.FORMAT and len(data["kinds"]) == 2
    fitted = read_fitted(domain)
    model = LatentUser.from_dict(fitted.user)
    assert model.base == "state" and model.em["seed"] == 0


def test_one_kind_fits_and_trains_as_the_state_model(folder):
    state, m_state = fitted_domain(folder, "state1", user="state")
    latent, m_latent = fitted_domain(folder, "latent1", user="latent", kinds=1)
    assert m_latent["fidelity"]["user"]["log_likelihood"] == pytest.approx(
        m_state["fidelity"]["user"]["log_likelihood"], abs=1e-4)
    assert m_latent["fidelity"]["user"]["state_variables"] == \
        m_state["fidelity"]["user"]["state_variables"]
    runs = []
    for domain in (state, latent):
        result = train(domain, TrainConfig(control="strict", world="learnt", episodes=40,
                                           seed=5), fitted=read_fitted(domain))
        runs.append([(r.reward, r.steps, r.success) for r in result.curve])
    assert runs[0] == runs[1]  # the same dialogues, draw for draw


def test_the_learnt_world_draws_the_kind_once_per_dialogue(latent2, monkeypatch):
    domain, _ = latent2
    calls = []
    start, draw = LatentUser.start, LatentUser.draw

    def counted_start(self, u):
        calls.append("start")
        return start(self, u)

    def counted_draw(self, a, m, u, kb=()):
        calls.append(self.kind)
        return draw(self, a, m, u, kb)

    # the reference's calls (the compiled loop draws as it does: tests/engine/test_compiled_latent)
    monkeypatch.setenv("FLEXHRL_ENGINE", "python")
    monkeypatch.setattr(LatentUser, "start", counted_start)
    monkeypatch.setattr(LatentUser, "draw", counted_draw)
    train(domain, TrainConfig(control="flexible", world="learnt", episodes=60, seed=2),
          fitted=read_fitted(domain))
    assert calls.count("start") == 60
    dialogues = " ".join(map(str, calls)).split("start")[1:]
    kinds = [set(d.split()) for d in dialogues]
    assert all(len(k) <= 1 for k in kinds)  # one kind through each dialogue
    assert {"0"} in kinds and {"1"} in kinds  # and both kinds met


def test_info_says_the_learnt_step_runs_in_c(latent2, monkeypatch):
    monkeypatch.delenv("FLEXHRL_ENGINE", raising=False)
    domain, _ = latent2
    said = engine_for(domain)
    assert "the learnt world's step in Python" not in said


def one_line(*args: str) -> str:
    result = runner.invoke(app, list(args), env={"COLUMNS": "200"})
    assert result.exit_code == 2, result.output
    lines = [line for line in result.output.splitlines() if line.strip()]
    assert len(lines) == 1 and lines[0].startswith("error:"), result.output
    return lines[0]


@pytest.mark.parametrize("sets, found", [
    (["models.user=latent", "models.kinds=0"], "found 0"),
    (["models.user=latent", "models.kinds=17"], "found 17"),
    (["models.user=latent", "models.kinds=2.5"], "found 2.5"),
    (["models.user=latent", "models.kinds=two"], "found 'two'"),
    (["models.user=latent", "models.kinds=true"], "found True"),
    (["models.user=latent", "models.kinds=null"], "bad number of kinds"),
    (["models.user=state", "models.kinds=0"], "found 0"),  # checked, though state ignores it
])
def test_bad_kinds_give_one_line_and_exit_2(tmp_path, sets, found):
    args = ["fit", str(QUIZ), "--set", f"models.output={tmp_path / 'm'}"]
    for s in sets:
        args += ["--set", s]
    line = one_line(*args)
    assert "models.kinds" in line and found in line and "quiz.yaml" in line


def test_kinds_are_needed_by_the_latent_model_and_ignored_by_the_others(tmp_path):
    """The quiz's YAML declares `kinds: 2`, so `--set models.user=state` must still load (kinds
    ignored: 1); a latent model with no kinds is one line naming the key."""
    from flexhrl_cli.domain import load_domain
    from flexhrl_cli.errors import SpecError

    from .test_fallback_rates import TINY

    def load(models: str):
        path = tmp_path / "tiny.yaml"
        text = TINY + "models:\n  corpus: c.jsonl\n  output: m\n" + models
        path.write_text(text, encoding="utf-8")
        return load_domain(path)

    assert load("  user: state\n  kinds: 2\n").models.kinds == 1
    assert load("  user: state\n").models.fallback == "declared"  # the key's default
    assert load("  user: latent\n  kinds: 3\n").models.kinds == 3
    with pytest.raises(SpecError, match="needs its number of kinds") as caught:
        load("  user: latent\n")
    assert "models.kinds" in caught.value.line()
    with pytest.raises(SpecError, match="bad number of kinds"):
        load("  user: state\n  kinds: 0\n")  # checked, though state ignores it
