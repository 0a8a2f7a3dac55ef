"""The policy file: a documented, versioned ``.npz`` (no pickle) holding θ and JSON metadata.

Layout (format ``flexhrl-policy``, version 1; see docs/policy-format.md):

* ``meta``: a uint8 array holding UTF-8 JSON: format, version, flexhrl version, domain name,
  ``spec_hash`` (of the YAML and its grammar), control, seed, episodes, and per subtask its name,
  actions, feature templates (variable names), whether it has θ0, the number of weights and the
  state keys outside its initial state space that it acted in (``states_unseen``) and those
  of them first acted in at a landing after a flexible transition (``states_switch``);
* ``theta/<i>``: float64 weights of subtask ``i`` (dense), or ``theta/<i>/index`` (int64) and
  ``theta/<i>/value`` (float64) for a sparse one.

Loading uses ``allow_pickle=False`` and checks every field before anything is used.
"""

from __future__ import annotations

import io
import json
import re
from collections import defaultdict
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from .. import __version__
from ..engine import FlexHSMQ
from ..errors import FlexHRLError, OutputError, PolicyFileError
from ..domain.model import Domain
from ..readers import parse_json, read_npz, shown
from ..readers.limits import MAX_POLICY_META_BYTES
from ..writers.files import Writer, write_atomic

FORMAT = "flexhrl-policy"
VERSION = 1
CONTROLS = ("flexible", "strict", "flat")


@dataclass(frozen=True)
class PolicyInfo:
    """What a policy file says about itself."""

    domain: str
    spec_hash: str
    control: str
    seed: int | None
    episodes: int | None
    meta: dict
    changes: tuple[str, ...] = ()  # the world's --set that differ from training (world knobs)


def save_policy(path: Path, learner: FlexHSMQ, domain: Domain, *, control: str,
                seed: int | None, episodes: int | None, world: str = "declared",
                overrides: Sequence[str] = ()) -> None:
    """Write ``learner``'s θ and metadata to ``path`` atomically."""
    write_atomic(Path(path), policy_writer(learner, domain, control=control, seed=seed,
                                           episodes=episodes, world=world, overrides=overrides))


def policy_writer(learner: FlexHSMQ, domain: Domain, *, control: str, seed: int | None,
                  episodes: int | None, world: str = "declared",
                  overrides: Sequence[str] = ()) -> Writer:
    """What ``save_policy`` writes, as a writer for a set of files (``write_set``)."""
    arrays: dict[str, np.ndarray] = {}
    subtasks = []
    for i, (task, qf, space) in enumerate(zip(learner.tasks, learner.q, learner.spaces)):
        names = [v.name for v in domain.variables]
        subtasks.append({
            "name": task.name, "actions": list(task.actions),
            "templates": [[names[v] for v in t] for t in task.templates],
            "bias": qf.bias, "size": qf.size, "dense": qf.dense,
            "states_unseen": sorted(int(k) for k in space.unseen),
            "states_switch": sorted(int(k) for k in space.switch),
        })
        if qf.dense:
            arrays[f"theta/{i}"] = np.asarray(qf.weights, dtype=np.float64)
        else:
            items = sorted(qf.weights.items())
            arrays[f"theta/{i}/index"] = np.asarray([k for k, _ in items], dtype=np.int64)
            arrays[f"theta/{i}/value"] = np.asarray([v for _, v in items], dtype=np.float64)
    meta = {"format": FORMAT, "version": VERSION, "flexhrl": __version__,
            "domain": domain.name, "spec_hash": domain.spec_hash,
            "identity_hash": domain.identity_hash, "control": control, "world": world,
            "seed": seed, "episodes": episodes, "overrides": list(overrides),
            "subtasks": subtasks}
    arrays["meta"] = np.frombuffer(json.dumps(meta).encode("utf-8"), dtype=np.uint8)
    for name, array in arrays.items():
        if array.dtype.kind == "f" and not np.all(np.isfinite(array)):
            raise OutputError("refusing to save weights that are not finite",
                              where=f"subtask {learner.tasks[int(name.split('/')[1])].name}",
                              expected="finite weights (lower alpha or the rewards)")
    return lambda handle: np.savez_compressed(handle, **arrays)


def load_policy(path: Path, learner: FlexHSMQ, domain: Domain, reuse: bool = False,
                overrides: Sequence[str] = ()) -> PolicyInfo:
    """Read ``path`` into ``learner`` (same domain) after checking the whole file.

    ``reuse`` (``train --init``): the domain may differ in its ``learning:`` settings only.
    ``overrides``: the ``--set`` the domain was loaded with; they may differ from the policy's
    own in the world's knobs only (:data:`KNOBS`), and those differences are returned.
    """
    where = str(path)
    arrays = _read_arrays(Path(path))
    meta = _meta(arrays, where)
    check_domain(meta, domain, where)
    changes: tuple[str, ...] = ()
    if not (reuse and same_identity(meta, domain)):
        changes = check_overrides(meta, domain, where, overrides)
    subtasks = meta["subtasks"]
    if [s.get("name") for s in subtasks] != [t.name for t in learner.tasks]:
        raise PolicyFileError("policy's subtasks differ from the domain's", where=where,
                              found=[s.get("name") for s in subtasks],
                              expected=str([t.name for t in learner.tasks]))
    for i, (sub, qf, space) in enumerate(zip(subtasks, learner.q, learner.spaces)):
        weights = _weights(arrays, i, sub, qf.size, where)
        if qf.dense:
            qf.weights[:] = weights.tolist() if isinstance(weights, np.ndarray) else \
                _densify(weights, qf.size)
        else:
            sparse = defaultdict(float)
            sparse.update(weights if isinstance(weights, dict) else
                          {i: v for i, v in enumerate(weights.tolist()) if v})
            qf.weights = sparse
        space.unseen = set(int(k) for k in sub.get("states_unseen", []))
        space.switch = set(int(k) for k in sub.get("states_switch", [])) & space.unseen
    return PolicyInfo(meta["domain"], meta["spec_hash"], meta.get("control", "flexible"),
                      meta.get("seed"), meta.get("episodes"), meta, changes)


# What a --set may change between training and a later run: how the world behaves, never the
# policy's spaces (variables, actions, subtasks) nor what it was rewarded for.
KNOBS = tuple(re.compile(k) for k in (
    r"events\.\d+\.probability", r"transitions\.\d+\.probability",
    r"models\.recognition\.(error_rate|good|bad)", r"(.+\.)?(effects|start)\.\d+\.p"))
KNOBS_TEXT = "event and G-rule probabilities and recognition rates"


def parse_overrides(overrides: Sequence[str]) -> dict[str, str]:
    """``key.path=value`` strings as {key path: value text}, the last of a key winning."""
    out: dict[str, str] = {}
    for override in overrides:
        key, _, value = override.partition("=")
        out[".".join(p for p in key.strip().split(".") if p)] = value.strip()
    return out


def override_changes(trained: Sequence[str], given: Sequence[str]
                     ) -> list[tuple[str, str | None, str | None]]:
    """(key path, value at training, value now) of every key the two lists set differently."""
    old, new = parse_overrides(trained), parse_overrides(given)
    return [(k, old.get(k), new.get(k)) for k in sorted(set(old) | set(new))
            if old.get(k) != new.get(k)]


def is_knob(key: str) -> bool:
    return any(k.fullmatch(key) for k in KNOBS)


def _describe(key: str, old: str | None, new: str | None) -> str:
    return (f"{key}: {old if old is not None else 'not set'} when trained, "
            f"{new if new is not None else 'not set'} now")


def check_overrides(meta: dict, domain: Domain, where: str,
                    overrides: Sequence[str]) -> tuple[str, ...]:
    """Refuse a policy of another version of the domain, naming the ``--set`` overrides that
    differ and how to repeat them; return the world knobs that differ (``key=value``)."""
    if meta["spec_hash"] == domain.spec_hash:
        return ()
    name = meta.get("domain")
    trained = meta.get("overrides")
    if not isinstance(trained, list) or not all(isinstance(o, str) for o in trained):
        raise PolicyFileError(  # a policy file from before the overrides were recorded
            f"policy was trained on another version of domain '{name}' (or with other --set "
            "overrides)", where=where, found=f"spec hash {meta['spec_hash']}",
            expected=f"{domain.spec_hash} ({domain.source}); repeat the --set overrides it was "
                     "trained with, or retrain with flexhrl train")
    changes = override_changes(trained, overrides)
    repeat = " ".join(f"--set {o}" for o in trained) or "no --set at all"
    fixed = [c for c in changes if not is_knob(c[0])]
    if fixed:
        raise PolicyFileError(
            "policy was trained with other --set overrides: "
            + "; ".join(_describe(*c) for c in fixed), where=where,
            expected=f"repeat the policy's own: {repeat}; only {KNOBS_TEXT} may differ")
    if changes:  # world knobs only: the rest must be the policy's domain as it was trained
        from ..domain import load_domain

        try:
            as_trained = load_domain(domain.source, overrides=trained).spec_hash
        except FlexHRLError:  # its overrides no longer apply: the file changed
            as_trained = None
        if as_trained == meta["spec_hash"]:
            return tuple(f"{k}={new}" if new is not None else f"{k} as in the file"
                         for k, _, new in changes)
    raise PolicyFileError(
        f"policy was trained on another version of domain '{name}': the file changed since",
        where=where, found=f"spec hash {meta['spec_hash']}",
        expected=f"{domain.spec_hash} ({domain.source}); retrain with flexhrl train"
                 + (f" {repeat}" if trained else ""))


def check_domain(meta: dict, domain: Domain, where: str) -> None:
    """A policy of another domain is refused before anything is built for it."""
    if meta["domain"] != domain.name:
        raise PolicyFileError("policy belongs to another domain", where=where,
                              found=meta["domain"], expected=f"a policy of '{domain.name}'")


def same_identity(meta: dict, domain: Domain) -> bool:
    """The policy is of this domain as it is now, whatever ``learning:`` settings trained it
    (a policy file from before ``identity_hash`` was recorded: the whole spec hash)."""
    if isinstance(meta.get("identity_hash"), str):
        return meta["identity_hash"] == domain.identity_hash
    return meta["spec_hash"] == domain.spec_hash


def read_policy_info(path: Path) -> PolicyInfo:
    """The metadata of a policy file, checked, without a domain."""
    meta = _meta(_read_arrays(Path(path)), str(path))
    return PolicyInfo(meta["domain"], meta["spec_hash"], meta.get("control", "flexible"),
                      meta.get("seed"), meta.get("episodes"), meta)


def _read_arrays(path: Path) -> dict[str, np.ndarray]:
    """Every array, headers checked before allocation and values finite (readers.read_npz)."""
    return read_npz(path, what="policy file", error=PolicyFileError,
                    expected=f"an .npz written by 'flexhrl train' ({FORMAT} v{VERSION})")


def _meta(arrays: dict[str, np.ndarray], where: str) -> dict[str, Any]:
    raw = arrays.get("meta")
    if raw is None or raw.dtype != np.uint8:
        raise PolicyFileError("policy file has no metadata", where=where,
                              expected=f"a 'meta' entry ({FORMAT} v{VERSION})")
    if raw.size > MAX_POLICY_META_BYTES:  # refused before it is decoded and parsed
        raise PolicyFileError("policy metadata is too large", where=f"{where} meta",
                              found=f"{raw.size} bytes",
                              expected=f"at most {MAX_POLICY_META_BYTES} bytes "
                                       "(docs/input-limits.md)")
    try:
        text = raw.tobytes().decode("utf-8")
    except UnicodeDecodeError:
        raise PolicyFileError("policy metadata is not UTF-8", where=where) from None
    meta = parse_json(text, f"{where} meta", what="policy metadata", error=PolicyFileError)
    if not isinstance(meta, dict) or meta.get("format") != FORMAT:
        raise PolicyFileError("not a flexhrl policy", where=where,
                              found=meta.get("format") if isinstance(meta, dict) else type(meta),
                              expected=FORMAT)
    if meta.get("version") != VERSION:
        raise PolicyFileError("unsupported policy format version", where=where,
                              found=meta.get("version"), expected=str(VERSION))
    for key, kind in (("domain", str), ("spec_hash", str), ("subtasks", list)):
        if not isinstance(meta.get(key), kind):
            raise PolicyFileError(f"policy metadata lacks '{key}'", where=where,
                                  expected=kind.__name__)
    if meta.get("control", "flexible") not in CONTROLS:
        raise PolicyFileError("policy metadata names an unknown control", where=f"{where} control",
                              found=meta.get("control"), expected=", ".join(CONTROLS))
    for key in ("seed", "episodes"):
        if meta.get(key) is not None and not _is_int(meta.get(key)):
            raise PolicyFileError(f"policy metadata has a malformed '{key}'",
                                  where=f"{where} {key}", found=meta.get(key),
                                  expected="a whole number")
    for i, sub in enumerate(meta["subtasks"]):
        if not isinstance(sub, dict) or not _is_int(sub.get("size")) or sub["size"] < 0:
            raise PolicyFileError("policy metadata has a malformed subtask entry",
                                  where=f"{where} subtasks[{i}]", found=sub)
        for key in ("states_unseen", "states_switch"):
            states = sub.get(key, [])
            if not isinstance(states, list) or not all(_is_int(k) and k >= 0 for k in states):
                raise PolicyFileError(f"policy metadata has malformed {key.replace('_', ' ')}",
                                      where=f"{where} subtasks[{i}].{key}",
                                      found=shown(repr(states), 60),
                                      expected="a list of state keys (whole numbers)")
            if any(a >= b for a, b in zip(states, states[1:])):  # as saved: sorted, each once
                raise PolicyFileError(f"policy metadata repeats or disorders its "
                                      f"{key.replace('_', ' ')}",
                                      where=f"{where} subtasks[{i}].{key}",
                                      expected="state keys in increasing order, each once")
    return meta


def _is_int(value: object) -> bool:
    return isinstance(value, int) and not isinstance(value, bool)


def _weights(arrays, i: int, sub: dict, size: int, where: str):
    if sub["size"] != size:
        raise PolicyFileError(f"subtask '{sub.get('name')}' has another number of weights",
                              where=where, found=sub["size"], expected=str(size))
    dense = arrays.get(f"theta/{i}")
    if dense is not None:
        if dense.dtype != np.float64 or dense.shape != (size,):
            raise PolicyFileError(f"weights of subtask '{sub.get('name')}' are malformed",
                                  where=where, found=f"{dense.dtype}{list(dense.shape)}",
                                  expected=f"float64[{size}]")
        if not np.all(np.isfinite(dense)):
            raise PolicyFileError(f"weights of subtask '{sub.get('name')}' are not finite",
                                  where=where)
        return dense
    index, value = arrays.get(f"theta/{i}/index"), arrays.get(f"theta/{i}/value")
    if index is None or value is None or index.dtype != np.int64 or value.dtype != np.float64 \
            or index.ndim != 1 or index.shape != value.shape or (
            index.size and (index.min() < 0 or index.max() >= size)):
        raise PolicyFileError(f"weights of subtask '{sub.get('name')}' are missing or malformed",
                              where=where, expected=f"theta/{i} or theta/{i}/index+value")
    return dict(zip(index.tolist(), value.tolist()))


def _densify(weights: dict[int, float], size: int) -> list[float]:
    out = [0.0] * size
    for k, v in weights.items():
        out[k] = v
    return out


def policy_bytes(learner: FlexHSMQ) -> bytes:
    """θ of every subtask as bytes (for reproducibility checks)."""
    buffer = io.BytesIO()
    for qf in learner.q:
        values = qf.weights if qf.dense else [v for _, v in sorted(qf.weights.items())]
        buffer.write(np.asarray(values, dtype=np.float64).tobytes())
    return buffer.getvalue()
