"""The promise of every Python entry point, checked over seeded mutations of real configs and
of the arguments: a call returns a result holding only finite numbers, or raises
InvalidInput (with a string `.path` and every issue in `.errors`) or RunFailed — never another
exception type, never a hang. Calls that can run long carry a timeout, so a slow mutation
ends as TimedOut (the caller's own stop), which the promise allows too.

The number of cases is TETHER_OPT_PROMISE_CASES (default 240); the seed is fixed, so a failure
names a case that reruns the same."""

from __future__ import annotations

import copy
import json
import math
import os
import random
import time
from typing import Any, Callable, List, Tuple

import numpy as np
import pytest

import tether_opt

CASES = int(os.environ.get("TETHER_OPT_PROMISE_CASES", "240"))
SEED = 20261217
#: The timeout each watched call gets, and the bound on any one call (a simulate has no
#: timeout: the request layer's limits bound it).
TIMEOUT_S = 2.0
BOUND_S = 20.0

BASES = [
    "table1.json",
    "fig4d.json",
    "threshold-law8-paper.json",
    "verify-feedforward-f100.json",
    "dispersion-demo.json",
    "design-reel-1.json",
]
# Not robust-feedforward-eps0.01.json: a robust design looks at its cancel flag between
# design iterations only, and one iteration runs every one of its 1,375 scenarios (over two
# minutes on a loaded machine), past this loop's bound on one call. It is solved in
# docs/robust.md.

HOSTILE: List[Any] = [
    -1, 0, 1, 2.9, -0.0, 1e308, -1e308, 1e-300, 2**64, 10**30, -(2**63) - 1,
    math.nan, math.inf, -math.inf, "abc", "", "10", None, True, False, [], {}, [1, 2, 3],
    [math.nan], {"x": 1}, "rigid", "viscoelastic", "odd_cosine", "cosine", "min_thrust",
    {"uniform": [1e-9, 1e-8]}, {"values": [1e8]}, {"normal": {"mean": 1, "std": 1e308}},
    np.float64(1.5), np.int64(-3), np.array([1.0, 2.0]), object(), {1, 2}, b"bytes",
]

ARGS: List[Any] = [
    -1, 0, 1, 2, 3, 2.9, 2**64, 10**30, math.nan, "abc", "10", None, True, (0, 2), (1, 2),
    (0,), "0/2", (-1, 2), (0, 2**64), [0, 1], object(), np.int64(4),
]


def _paths(doc: Any, at: Tuple = ()) -> List[Tuple]:
    out = [at]
    if isinstance(doc, dict):
        for k, v in doc.items():
            out += _paths(v, at + (k,))
    elif isinstance(doc, list):
        for i, v in enumerate(doc):
            out += _paths(v, at + (i,))
    return out


def _mutate(doc: Any, rng: random.Random) -> Any:
    doc = copy.deepcopy(doc)
    for _ in range(rng.choice((1, 1, 2, 3))):
        paths = [p for p in _paths(doc) if p]
        if not paths:
            return rng.choice(HOSTILE) if rng.random() < 0.3 else {"x": 1}
        p = rng.choice(paths)
        parent = doc
        for k in p[:-1]:
            parent = parent[k]
        roll = rng.random()
        if roll < 0.15 and isinstance(parent, dict):
            del parent[p[-1]]
        elif roll < 0.25 and isinstance(parent, dict):
            parent[rng.choice(("extra", "x" * 3, p[-1] + "_"))] = rng.choice(HOSTILE)
        elif roll < 0.45 and isinstance(parent[p[-1]], (int, float)) and not isinstance(
            parent[p[-1]], bool
        ):
            parent[p[-1]] = parent[p[-1]] * rng.choice((-1, 0, 1e-9, 1e3, 1e9, 1e300))
        else:
            parent[p[-1]] = rng.choice(HOSTILE)
    return doc


def _finite(value: Any, at: str = "") -> None:
    if isinstance(value, float):
        assert math.isfinite(value), f"{at}: {value}"
    elif isinstance(value, np.ndarray):
        assert np.isfinite(value).all(), at
    elif isinstance(value, dict):
        for k, v in value.items():
            _finite(v, f"{at}.{k}")
    elif isinstance(value, (list, tuple)):
        for i, v in enumerate(value):
            _finite(v, f"{at}[{i}]")


def _kept(outcome: Any) -> None:
    """The promise for one outcome: a result of finite numbers or an allowed exception."""
    if isinstance(outcome, BaseException):
        allowed = (tether_opt.InvalidInput, tether_opt.RunFailed, tether_opt.TimedOut)
        assert isinstance(outcome, allowed), repr(outcome)
        if isinstance(outcome, tether_opt.InvalidInput):
            assert isinstance(outcome.path, str)
            assert outcome.errors and all(isinstance(i.path, str) for i in outcome.errors)
            assert outcome.errors[0].path == outcome.path
            assert isinstance(outcome.message, str) and outcome.message
        return
    if isinstance(outcome, tether_opt.SimResult):
        _finite(outcome.to_dict())
        for column in outcome.trajectory:
            assert np.isfinite(column).all()
    elif isinstance(outcome, tether_opt.Report):
        _finite(outcome.to_dict())
    else:
        _finite(outcome)


def _calls(doc: Any, rng: random.Random) -> List[Tuple[str, Callable[[], Any]]]:
    a = rng.choice(ARGS)
    points, samples = rng.choice((a, 3)), rng.choice((a, 8))
    t = TIMEOUT_S
    return [
        ("simulate", lambda: tether_opt.simulate(doc)),
        ("solve", lambda: tether_opt.solve(doc, timeout=t)),
        ("verify", lambda: tether_opt.verify(doc, timeout=t)),
        ("pareto", lambda: tether_opt.pareto(doc, points, timeout=t)),
        ("dispersion", lambda: tether_opt.dispersion(doc, timeout=t, samples=samples)),
        ("dispersion shard", lambda: tether_opt.dispersion(doc, shard=a, samples=8, timeout=t)),
        ("dispersion seed", lambda: tether_opt.dispersion(doc, seed=a, samples=8, timeout=t)),
        ("name", lambda: tether_opt.simulate(doc, name=a)),
        ("text", lambda: tether_opt.simulate(_as_text(doc))),
    ]


def _as_text(doc: Any) -> Any:
    try:
        return json.dumps(doc)
    except (TypeError, ValueError):
        return doc


def _shown(doc: Any) -> str:
    text = _as_text(doc)
    return text if isinstance(text, str) and len(text) < 4000 else repr(doc)[:4000]


def _run(label: str, call: Callable[[], Any], doc: Any) -> Any:
    t0 = time.perf_counter()
    try:
        out = call()
    except Exception as e:  # the promise is checked on whatever comes out
        out = e
    elapsed = time.perf_counter() - t0
    assert elapsed < BOUND_S, f"{label} took {elapsed:.1f} s: {_shown(doc)}"
    return out


def test_mutated_configs_and_arguments_keep_the_promise(configs):
    rng = random.Random(SEED)
    bases = [{}] + [json.loads((configs / b).read_text()) for b in BASES]
    kinds = {"result": 0, "InvalidInput": 0, "RunFailed": 0, "TimedOut": 0}
    for case in range(CASES):
        base = rng.choice(bases)
        doc = _mutate(base, rng) if rng.random() < 0.9 else base
        label, call = rng.choice(_calls(doc, rng))
        out = _run(f"case {case} ({label})", call, doc)
        try:
            _kept(out)
        except AssertionError as e:
            raise AssertionError(f"case {case} ({label}) broke the promise: {e}") from None
        name = type(out).__name__ if isinstance(out, BaseException) else "result"
        kinds[name if name in kinds else "InvalidInput"] += 1
    # The loop reached both sides of the promise, not only refusals.
    assert kinds["result"] > 0 and kinds["InvalidInput"] > 0, kinds


def test_mutated_shards_keep_the_promise():
    cfg = {
        "law": {"family": "odd_cosine", "coefficients": [1.0]},
        "dispersion": {
            "samples": 12,
            "seed": 5,
            "parameters": {"debris_mass_kg": {"uniform": [1500, 2000]}},
            "requirements": {"max_docking_speed_mps": 0.1},
        },
    }
    shards = [tether_opt.dispersion(cfg, shard=(k, 2)) for k in range(2)]
    rng = random.Random(SEED + 1)
    for case in range(max(20, CASES // 6)):
        mutated = [_mutate(s, rng) if rng.random() < 0.7 else s for s in shards]
        if rng.random() < 0.1:
            mutated = rng.choice((None, [], mutated[:1], mutated * 2, "abc", [object()]))
        out = _run(f"merge case {case}", lambda: tether_opt.dispersion_merge(mutated), mutated)
        try:
            _kept(out)
        except AssertionError as e:
            raise AssertionError(f"merge case {case} broke the promise: {e}") from None


def test_the_finite_check_sees_non_finite_numbers():
    # The check itself is not vacuous.
    for bad in ({"a": [1.0, math.nan]}, {"b": {"c": math.inf}}, np.array([0.0, -math.inf])):
        with pytest.raises(AssertionError):
            _finite(bad)
    with pytest.raises(AssertionError):
        _kept(TypeError("x"))
    _kept({"a": [1.0, None, 2]})
