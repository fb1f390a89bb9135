"""tether_opt: design and verify tether length-control laws for active space-debris removal.

The Python face of the ``tether-opt`` CLI: each function takes a config (a dict, a path, a
JSON string or bytes) and returns the JSON document the CLI prints for it, as plain Python
data. The computation runs in Rust with the GIL released. See docs/python.md.

>>> import tether_opt
>>> r = tether_opt.simulate({"simulation": {"model": "rigid"}})
>>> round(r.summary["peak_tension_n"], 2)  # Table 1, law (8)
90.2
>>> tether_opt.solve()["status"]
'optimal'
"""

from __future__ import annotations

import json
from typing import Any, Callable, Dict, Optional, Sequence, Tuple

from . import _core
from ._errors import InvalidInput, RunFailed, TetherOptError
from ._input import Source, document
from ._results import Report, SimResult, Trajectory

__version__: str = _core.__version__

__all__ = [
    "simulate",
    "solve",
    "verify",
    "pareto",
    "schema",
    "dispersion",
    "dispersion_merge",
    "SimResult",
    "Trajectory",
    "Report",
    "TetherOptError",
    "InvalidInput",
    "RunFailed",
    "Source",
    "Progress",
    "__version__",
]

#: A progress callback: ``progress(done, total)``, called from the calling thread at most
#: 20 times a second while a long call runs. An exception it raises stops the call and is
#: raised by it.
Progress = Callable[[int, int], Any]

_DEFAULT: Dict[str, Any] = {}


def _checked(progress: Optional[Progress]) -> Optional[Progress]:
    if progress is not None and not callable(progress):
        raise TypeError(f"progress must be callable, got {type(progress).__name__}")
    return progress


def simulate(config: Source | None = None, *, name: str | None = None) -> SimResult:
    """Simulates a config, or a ``solve`` result (its system and law), like
    ``tether-opt simulate``. ``None`` runs the built-in default (Table 1, case (a)).

    ``name`` labels the result (default: the path for a file, ``"default"`` otherwise).
    Raises :class:`InvalidInput` or :class:`RunFailed`.
    """
    n, doc = document(_DEFAULT if config is None else config, name)
    return SimResult(_core.simulate(n, doc))


def solve(
    config: Source | None = None,
    *,
    name: str | None = None,
    progress: Optional[Progress] = None,
) -> Dict[str, Any]:
    """Optimises the law and thrust of a config (its ``optimise`` section), like
    ``tether-opt solve``: the same document, ``status`` included. ``None`` solves the
    built-in default (Table 1, ``cosine`` 12 terms, ``peak_tension``, F free in [0, 500] N).

    With ``optimise.model = "viscoelastic"`` this is the least thrust of a law over capture
    scenarios (``objective = "min_thrust"``) or a feedforward design (``"peak_tension"``);
    those report to ``progress(done, total)`` and stop on Ctrl-C (``KeyboardInterrupt``).
    Infeasible and unconverged solves are answers (``status``), not exceptions.
    """
    n, doc = document(_DEFAULT if config is None else config, name)
    return _core.solve(n, doc, _checked(progress))


def verify(config_or_result: Source, *, name: str | None = None) -> Report:
    """Checks a law over the whole manoeuvre, like ``tether-opt verify``: a config (its
    ``verify`` section says what is required) or a ``solve`` result (its ``optimise``
    section)."""
    n, doc = document(config_or_result, name)
    return Report(_core.verify(n, doc))


def pareto(
    config: Source | None = None,
    points: int = 20,
    *,
    name: str | None = None,
    progress: Optional[Progress] = None,
) -> Dict[str, Any]:
    """The front of certified peak tension against work (thrust), like
    ``tether-opt pareto --points N``; the config's ``optimise.thrust_n`` must be a range.
    Reports to ``progress(done, total)`` and stops on Ctrl-C (``KeyboardInterrupt``)."""
    n, doc = document(_DEFAULT if config is None else config, name)
    return _core.pareto(n, doc, int(points), _checked(progress))


def dispersion(
    config: Source,
    *,
    shard: Optional[Tuple[int, int]] = None,
    samples: Optional[int] = None,
    seed: Optional[int] = None,
    progress: Optional[Progress] = None,
) -> Dict[str, Any]:
    """The Monte Carlo dispersion of the config's law over its ``dispersion`` section, like
    ``tether-opt dispersion``: the summary (failure probabilities with Clopper-Pearson
    intervals, quantiles, worst samples, sensitivities). With ``shard=(k, n)`` only shard k's
    samples run and their records are returned; ``dispersion_merge`` of all n shards equals
    the whole run's summary exactly. Sample i depends only on (seed, i)."""
    _, doc = document(config, None)
    k_n = None if shard is None else (int(shard[0]), int(shard[1]))
    return _core.dispersion(doc, k_n, samples, seed, _checked(progress))


def dispersion_merge(shards: Sequence[Dict[str, Any]]) -> Dict[str, Any]:
    """The summary of a dispersion from all of its shards' records (``dispersion(...,
    shard=(k, n))`` for k = 0..n-1), in any order: exactly the single run's summary."""
    return _core.dispersion_merge([json.dumps(s).encode("utf-8") for s in shards])


def schema() -> Dict[str, Any]:
    """The JSON Schema (draft 2020-12) of a config, like ``tether-opt schema``."""
    return _core.schema()
