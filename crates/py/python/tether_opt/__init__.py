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

import os
from typing import Any, Callable, Dict, Mapping, Optional, Protocol, Sequence, Tuple, Union

from . import _args, _core
from ._errors import (
    Cancelled,
    FieldIssue,
    InputNotFound,
    InvalidInput,
    RunFailed,
    TetherOptError,
    TimedOut,
)
from ._input import Source, document, encode, plain
from ._results import Report, SimResult, Trajectory, _write

__version__: str = _core.__version__

__all__ = [
    "simulate",
    "solve",
    "verify",
    "pareto",
    "schema",
    "dispersion",
    "dispersion_merge",
    "plot",
    "SimResult",
    "Trajectory",
    "Report",
    "TetherOptError",
    "InvalidInput",
    "InputNotFound",
    "FieldIssue",
    "RunFailed",
    "Cancelled",
    "TimedOut",
    "Source",
    "Progress",
    "CancelHandle",
    "__version__",
]

#: A progress callback: ``progress(done, total)``, called from the calling thread at most
#: 20 times a second while a long call runs. An exception it raises stops the call and is
#: raised by it.
Progress = Callable[[int, int], Any]


class CancelHandle(Protocol):
    """What ``cancel=`` takes: anything with ``is_set()``, such as a ``threading.Event``.
    Set it from any thread; the call stops within about 50 ms of the computation's next
    check and raises :class:`Cancelled`."""

    def is_set(self) -> bool: ...


_DEFAULT: Dict[str, Any] = {}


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
    cancel: Optional[CancelHandle] = None,
    timeout: Optional[float] = None,
) -> Dict[str, Any]:
    """Optimises the law and thrust of a config (its ``optimise`` section), like
    ``tether-opt solve``: the same document, ``status`` included. ``None`` solves the
    built-in default (Table 1, ``cosine`` 12 terms, ``peak_tension``, F free in [0, 500] N).

    With ``optimise.model = "viscoelastic"`` this is the least thrust of a law over capture
    scenarios (``objective = "min_thrust"``) or a feedforward design (``"peak_tension"``);
    those report to ``progress(done, total)`` and stop on Ctrl-C (``KeyboardInterrupt``), on
    ``cancel.is_set()`` (:class:`Cancelled`) and after ``timeout`` seconds
    (:class:`TimedOut`). Infeasible and unconverged solves are answers (``status``), not
    exceptions.
    """
    n, doc = document(_DEFAULT if config is None else config, name)
    return _core.solve(
        n, doc, _args.progress(progress), _args.cancel(cancel), _args.timeout(timeout)
    )


def verify(
    config_or_result: Source,
    *,
    name: str | None = None,
    progress: Optional[Progress] = None,
    cancel: Optional[CancelHandle] = None,
    timeout: Optional[float] = None,
) -> Report:
    """Checks a law over the whole manoeuvre, like ``tether-opt verify``: a config (its
    ``verify`` section says what is required) or a ``solve`` result (its ``optimise``
    section). Stops on Ctrl-C, ``cancel`` and ``timeout`` as :func:`solve` does."""
    n, doc = document(config_or_result, name)
    return Report(
        _core.verify(
            n, doc, _args.progress(progress), _args.cancel(cancel), _args.timeout(timeout)
        )
    )


def pareto(
    config: Source | None = None,
    points: int = 20,
    *,
    name: str | None = None,
    progress: Optional[Progress] = None,
    cancel: Optional[CancelHandle] = None,
    timeout: Optional[float] = None,
) -> Dict[str, Any]:
    """The front of certified peak tension against work (thrust), like
    ``tether-opt pareto --points N`` (``points``: a whole number in 2..=1000); the config's
    ``optimise.thrust_n`` must be a range. Reports to ``progress(done, total)`` and stops on
    Ctrl-C (``KeyboardInterrupt``), ``cancel`` and ``timeout`` as :func:`solve` does."""
    n = _args.whole(points, "points")
    name, doc = document(_DEFAULT if config is None else config, name)
    return _core.pareto(
        name,
        doc,
        n,
        _args.progress(progress),
        _args.cancel(cancel),
        _args.timeout(timeout),
    )


def dispersion(
    config: Source,
    *,
    shard: Optional[Tuple[int, int]] = None,
    samples: Optional[int] = None,
    seed: Optional[int] = None,
    method: Optional[str] = None,
    plot: Union[str, "os.PathLike[str]", None] = None,
    progress: Optional[Progress] = None,
    cancel: Optional[CancelHandle] = None,
    timeout: Optional[float] = None,
) -> Dict[str, Any]:
    """The Monte Carlo dispersion of the config's law over its ``dispersion`` section, like
    ``tether-opt dispersion``: the summary (failure probabilities with Clopper-Pearson
    intervals, quantiles, worst samples, sensitivities). With ``shard=(k, n)`` only shard k's
    samples run and their records are returned; ``dispersion_merge`` of all n shards equals
    the whole run's summary exactly. Sample i depends only on (seed, i). ``samples`` and
    ``seed`` (whole numbers) and ``method`` (``"monte_carlo"``, ``"sobol"``, ``"lhs"``,
    ``"subset"`` or ``"importance"``) override the section's; with a rare-event method the
    result is the estimate per failure mode with its most probable failure point (no shard,
    no plot). With ``dispersion.sensitivity`` the whole run's summary also carries
    ``sobol_indices`` (first-order and total Sobol indices per output; not with ``shard``).
    ``plot`` (a path) also writes the
    figure ``tether-opt dispersion --plot`` draws (a whole run only: the summary does not
    hold the samples a figure draws). Stops on Ctrl-C, ``cancel`` and ``timeout`` as
    :func:`solve` does."""
    _, doc = document(config, None)
    if method is not None and not isinstance(method, str):
        raise InvalidInput("method", f"expected a string, got {type(method).__name__}")
    if plot is not None:
        if shard is not None:
            raise InvalidInput(
                "plot", "goes with a whole run, not with shard (merge the shards first)"
            )
        summary, svg = _core.dispersion_figure(
            doc,
            _args.optional_whole(samples, "samples"),
            _args.optional_whole(seed, "seed"),
            _args.progress(progress),
            _args.cancel(cancel),
            _args.timeout(timeout),
            method=method,
        )
        _write(svg, plot)
        return summary
    return _core.dispersion(
        doc,
        _args.shard(shard),
        _args.optional_whole(samples, "samples"),
        _args.optional_whole(seed, "seed"),
        _args.progress(progress),
        _args.cancel(cancel),
        _args.timeout(timeout),
        method=method,
    )


def dispersion_merge(shards: Sequence[Mapping[str, Any]]) -> Dict[str, Any]:
    """The summary of a dispersion from all of its shards' records (``dispersion(...,
    shard=(k, n))`` for k = 0..n-1), in any order: exactly the single run's summary. An
    error inside shard k names its path from ``shards[k]``."""
    if not isinstance(shards, (list, tuple)):
        raise InvalidInput(
            "shards", f"expected a list of shard documents, got {type(shards).__name__}"
        )
    docs = []
    for k, s in enumerate(shards):
        if not isinstance(s, Mapping):
            raise InvalidInput(
                f"shards[{k}]", f"expected a shard document (a dict), got {type(s).__name__}"
            )
        docs.append(encode(s, f"shards[{k}]"))
    return _core.dispersion_merge(docs)


def schema() -> Dict[str, Any]:
    """The JSON Schema (draft 2020-12) of a config, like ``tether-opt schema``."""
    return _core.schema()


def plot(
    result: Union[Mapping[str, Any], SimResult, Sequence[SimResult]],
    path: Union[str, "os.PathLike[str]", None] = None,
    *,
    config: Source | None = None,
) -> str:
    """The figure of a result, as the CLI's ``--plot`` draws it (the same SVG, byte for
    byte): a :func:`simulate` result (or a list of them, overlaid as ``tether-opt simulate A
    B --plot`` overlays them), a :func:`pareto` front or a :func:`solve` result. Returns the
    SVG text and, given ``path``, writes it there. (A dispersion's figure needs its samples:
    pass ``plot=`` to :func:`dispersion`.)

    ``config`` goes with a solve result: what was solved (``None``: the built-in default, as
    for :func:`solve`). A rigid solve result is drawn from its law (closed form); a
    viscoelastic result dict does not hold its scenario runs, so drawing it simulates them
    again."""
    if isinstance(result, SimResult):
        return result.plot(path)
    if isinstance(result, (list, tuple)):
        for k, r in enumerate(result):
            if not isinstance(r, SimResult):
                raise InvalidInput(
                    "result",
                    f"expected a list of simulate results (SimResult); item {k} is "
                    + type(r).__name__,
                )
        return _write(_core.plot_simulate([r.to_dict() for r in result]), path)
    if not isinstance(result, Mapping):
        raise InvalidInput(
            "result",
            "expected a simulate, pareto or solve result, got " + type(result).__name__,
        )
    if "points" in result and "work_per_newton_j" in result:
        return _write(_core.plot_pareto(plain(result, "result")), path)
    if "modes" in result and "worst" in result:
        raise InvalidInput(
            "result",
            "a dispersion summary does not hold the samples its figure draws: "
            "pass plot= to tether_opt.dispersion",
        )
    _, doc = document(_DEFAULT if config is None else config, None)
    return _write(_core.plot_solve(doc, plain(result, "result")), path)
