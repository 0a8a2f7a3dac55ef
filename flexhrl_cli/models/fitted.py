"""What ``flexhrl fit`` wrote, read back: the manifest, whether it is stale, the models' contents.

``read_fitted`` is the one place that opens the fitted models, giving the world its
``FittedModels``; ``models_status`` tells ``train`` when the models are missing or stale (the
hashes of the corpus, of the spec's inputs and of every file the manifest lists).
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

from ..domain.model import Domain
from ..errors import SpecError
from ..readers import read_json, read_npz
from ..world.learnt import FittedModels
from .fallback import FILE as FALLBACK
from .rules import FILE as RULES
from .recording import user_acts

MANIFEST = "manifest.json"
FORMAT = "flexhrl-models"
VERSION = 6
USER = "a_usr"


def file_hash(path: Path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()[:16]


def inputs_hash(domain: Domain) -> str:
    """What the fitted models depend on in the spec: variables, acts, subtasks, the models part."""
    spec = domain.models
    data = {"variables": [(v.name, v.values, v.hidden) for v in domain.variables],
            "actions": [a.name for a in domain.actions],
            "subtasks": [s.name for s in domain.subtasks],
            "user_acts": list(user_acts(domain)),
            "models": None if spec is None else [spec.user, spec.transitions,
                                                 spec.subtask_transitions, spec.confidence,
                                                 spec.max_indegree, spec.equivalent_sample_size,
                                                 spec.user_model, list(spec.logged),
                                                 spec.memory]
                                                + ([spec.kinds] if spec.user_model == "latent"
                                                   else [])
                                                + (["fallback: fitted"]
                                                   if spec.fallback == "fitted" else [])
                                                + (["subtask_fallback: fitted"]
                                                   if spec.subtask_fallback == "fitted" else [])
                                                + (["repeat_turns: same_subtask"]
                                                   if spec.repeat_turns == "same_subtask"
                                                   else [])
                                                + (["fallback_check: changes"]
                                                   if spec.fallback_check == "changes"
                                                   and "fitted" in (spec.fallback,
                                                                    spec.subtask_fallback)
                                                   else [])}
    return hashlib.sha256(json.dumps(data, sort_keys=True).encode()).hexdigest()[:16]


def models_status(domain: Domain) -> str | None:
    """Why the fitted models must be (re)fitted, or None when they are up to date."""
    spec = domain.models
    if spec is None:
        return None
    path = Path(spec.output) / MANIFEST
    if not path.is_file():
        return "no fitted models yet"
    try:
        manifest = read_json(path, what="models' manifest")
    except SpecError:
        return "the models' manifest is unreadable"
    if not isinstance(manifest, dict) or manifest.get("format") != FORMAT \
            or manifest.get("version") != VERSION:
        return "the models were written by another version"
    damaged = _damaged(Path(spec.output), manifest.get("files"))
    if damaged:
        return f"the fitted models are not the set the manifest lists ({damaged})"
    if manifest.get("inputs_hash") != inputs_hash(domain):
        return "the domain's variables, acts or models changed since the models were fitted"
    if not Path(spec.corpus).is_file() or manifest.get("corpus_hash") != file_hash(spec.corpus):
        return "the corpus changed since the models were fitted"
    return None


def _damaged(folder: Path, files: object) -> str | None:
    """The first model file that is missing or differs from its hash in the manifest."""
    if not isinstance(files, dict) or not files:
        return "the manifest lists no file hashes"
    for name, digest in files.items():
        path = folder / str(name)
        if not path.is_file():
            return f"{name} is missing"
        if file_hash(path) != digest:
            return f"{name} changed"
    return None


def read_manifest(domain: Domain) -> dict:
    spec = domain.models
    if spec is None:
        raise SpecError("the domain declares no learnt models", where=domain.source,
                        expected="--world declared, or a 'models:' section naming a corpus")
    path = Path(spec.output) / MANIFEST
    manifest = read_json(path, what="models' manifest")
    if not isinstance(manifest, dict) or not isinstance(manifest.get("states"), dict) \
            or not isinstance(manifest.get("parts"), dict):
        raise SpecError("the models' manifest is malformed", where=str(path),
                        expected="run: flexhrl fit " + domain.source)
    return manifest


def read_fitted(domain: Domain) -> FittedModels:
    """Read manifest.json, user.json and compiled.npz of ``domain``'s models into memory, for
    ``world.build(..., fitted=)``: the world itself opens no model file."""
    spec = domain.models
    assert spec is not None
    out = Path(spec.output)
    manifest = read_manifest(domain)
    user = None
    if spec.user:  # the readers turn any problem into one SpecError naming the file
        user = read_json(out / "user.json", what="fitted user model")
    arrays = read_npz(out / "compiled.npz", what="fitted models", error=SpecError,
                      expected=f"run: flexhrl fit {domain.source}")
    fallback = None
    if spec.fallback == "fitted":  # the fallback person's rates (models/fallback.py)
        fallback = read_json(out / FALLBACK, what="fitted fallback person")
    rules = None
    if spec.subtask_fallback == "fitted":  # G's rules (models/rules.py)
        rules = read_json(out / RULES, what="fitted G rules")
    return FittedModels(manifest, user, arrays, fallback, rules)


def user_act_names(manifest: dict) -> list[str]:
    return list(manifest["states"][USER])
