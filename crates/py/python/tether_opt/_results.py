"""Result classes: a simulation (its summary, events and trajectory as numpy columns) and a
verification report. Both wrap the CLI's JSON document, give it back with ``to_dict()``,
compare equal when their documents are equal, and pickle (so multiprocessing, Dask and Ray
can ship them between processes)."""

from __future__ import annotations

import os
from typing import Any, Dict, Iterator, List, Mapping, Optional, Tuple, Union

import numpy as np

from . import _core

__all__ = ["Trajectory", "SimResult", "Report"]

#: Short attribute names of the trajectory's columns (a column without one is reached by its
#: JSON key).
_ALIASES: Dict[str, str] = {
    "time_s": "t",
    "tug_position_m": "x1",
    "debris_position_m": "x2",
    "tug_velocity_mps": "v1",
    "debris_velocity_mps": "v2",
    "length_m": "length",
    "tension_n": "tension",
}

#: The trajectory's columns: (attribute, key in the CLI's JSON), in the order the extension
#: declares them (``_core.SAMPLE_COLUMNS``, the CLI's CSV header).
COLUMNS: Tuple[Tuple[str, str], ...] = tuple(
    (_ALIASES.get(key, key), key) for key in _core.SAMPLE_COLUMNS
)


class Trajectory:
    """A trajectory: 1-D float64 numpy arrays of equal length, in time order — the samples at
    ``simulation.output_step_s`` plus the events, the located tension extrema and the end of
    the run, which ``marks`` names (index → kind, e.g. ``{812: "peak_tension"}``).

    ``t`` time (s), ``x1`` / ``x2`` tug / debris position (m), ``v1`` / ``v2`` their velocities
    (m/s), ``length`` the commanded tether length L (m), ``tension`` T (N).
    """

    __slots__ = tuple(a for a, _ in COLUMNS) + ("marks",)

    marks: Dict[int, str]

    t: np.ndarray
    x1: np.ndarray
    x2: np.ndarray
    v1: np.ndarray
    v2: np.ndarray
    length: np.ndarray
    tension: np.ndarray

    def __init__(self, columns: Mapping[str, Any]) -> None:
        """From columns keyed by the CLI's names (``time_s``, ``tug_position_m``, …) and an
        optional ``marks`` mapping (index → kind)."""
        for attr, key in COLUMNS:
            object.__setattr__(self, attr, np.asarray(columns[key], dtype=np.float64))
        marks = columns.get("marks") or {}
        object.__setattr__(self, "marks", {int(i): str(k) for i, k in marks.items()})

    def columns(self) -> Dict[str, Any]:
        """The columns keyed by the CLI's names, in the CLI's order, then ``marks``."""
        out: Dict[str, Any] = {key: getattr(self, attr) for attr, key in COLUMNS}
        out["marks"] = dict(self.marks)
        return out

    def regular(self) -> np.ndarray:
        """A boolean mask of the regular output samples (not events, extrema or the end)."""
        mask = np.ones(len(self), dtype=bool)
        mask[list(self.marks)] = False
        return mask

    def samples(self) -> List[Dict[str, Any]]:
        """The trajectory as the CLI's list of samples (one dict per sample; a marked sample
        carries its ``kind``)."""
        keys = [key for _, key in COLUMNS]
        cols = [getattr(self, attr).tolist() for attr, _ in COLUMNS]
        out: List[Dict[str, Any]] = [dict(zip(keys, row)) for row in zip(*cols)]
        for i, k in self.marks.items():
            out[i]["kind"] = k
        return out

    def __len__(self) -> int:
        return int(self.t.shape[0])

    def __iter__(self) -> Iterator[np.ndarray]:
        return (getattr(self, attr) for attr, _ in COLUMNS)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Trajectory):
            return NotImplemented
        return self.marks == other.marks and all(
            np.array_equal(getattr(self, a), getattr(other, a), equal_nan=True)
            for a, _ in COLUMNS
        )

    def __reduce__(self) -> Tuple[Any, Tuple[Dict[str, np.ndarray]]]:
        return (Trajectory, (self.columns(),))

    def __repr__(self) -> str:
        return f"Trajectory({len(self)} samples)"


class SimResult:
    """The result of :func:`tether_opt.simulate`: ``summary`` (dict), ``events`` (list of
    dicts), ``trajectory`` (:class:`Trajectory`), ``config`` (the input's name), ``input``
    (what was run), for a feedback law ``control`` (the controller's record) and, for a rigid
    ``solve`` result run on the viscoelastic tether, ``rigid_certificate``. ``to_dict()`` gives
    the CLI's document."""

    __slots__ = ("_doc", "trajectory")

    def __init__(self, document: Mapping[str, Any]) -> None:
        """From the CLI's document, or the extension's (whose ``trajectory`` is a dict of
        columns)."""
        doc = dict(document)
        traj = doc.get("trajectory", {})
        if isinstance(traj, Trajectory):
            trajectory = traj
        elif isinstance(traj, Mapping):
            trajectory = Trajectory(traj)
        else:
            cols: Dict[str, Any] = {key: [s[key] for s in traj] for _, key in COLUMNS}
            cols["marks"] = {i: s["kind"] for i, s in enumerate(traj) if "kind" in s}
            trajectory = Trajectory(cols)
        doc["trajectory"] = None
        self._doc: Dict[str, Any] = doc
        self.trajectory: Trajectory = trajectory

    @property
    def config(self) -> str:
        """The name of the input."""
        return self._doc["config"]

    @property
    def input(self) -> Dict[str, Any]:
        """What was run: system, tension form, law, initial state, settings."""
        return self._doc["input"]

    @property
    def summary(self) -> Dict[str, Any]:
        """Peak and minimum tension, work, collisions, docking."""
        return self._doc["summary"]

    @property
    def events(self) -> List[Dict[str, Any]]:
        """Collisions, slack/taut switches, docking, the end."""
        return self._doc["events"]

    @property
    def control(self) -> Optional[Dict[str, Any]]:
        """A feedback law's controller record: ``samples`` (at each controller instant the
        command, payout rate, length, reference length, true, measured and reference tension),
        the winch's largest rate and acceleration, the energy balance; ``None`` for an
        open-loop law."""
        return self._doc.get("control")

    @property
    def rigid_certificate(self) -> Optional[Dict[str, Any]]:
        """How a viscoelastic run of a rigid ``solve`` result compares with its certificate."""
        return self._doc.get("rigid_certificate")

    def to_dict(self) -> Dict[str, Any]:
        """The CLI's document (``json.loads`` of ``tether-opt simulate``)."""
        out = dict(self._doc)
        out["trajectory"] = self.trajectory.samples()
        return out

    def plot(self, path: Union[str, "os.PathLike[str]", None] = None) -> str:
        """The figure of this run, as ``tether-opt simulate --plot`` draws it (the same SVG,
        byte for byte): returns the SVG text and, given ``path``, writes it there. To overlay
        several runs, pass them together to :func:`tether_opt.plot`."""
        return _write(_core.plot_simulate([self.to_dict()]), path)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, SimResult):
            return NotImplemented
        return self._doc == other._doc and self.trajectory == other.trajectory

    def __reduce__(self) -> Tuple[Any, Tuple[Dict[str, Any]]]:
        doc = dict(self._doc)
        doc["trajectory"] = self.trajectory.columns()
        return (SimResult, (doc,))

    def __repr__(self) -> str:
        s = self.summary
        return (
            f"SimResult(config={self.config!r}, peak_tension_n={s.get('peak_tension_n')!r}, "
            f"{len(self.trajectory)} samples)"
        )


class Report:
    """The result of :func:`tether_opt.verify`: ``ok``, ``first_violation`` (``None`` when
    everything holds) and ``checks`` (a rigid check's requirements, or a scenario check's
    runs, one per scenario × tension form). ``to_dict()`` gives the CLI's report."""

    __slots__ = ("_doc",)

    def __init__(self, document: Mapping[str, Any]) -> None:
        """From the CLI's report."""
        self._doc: Dict[str, Any] = dict(document)

    @property
    def ok(self) -> bool:
        """Every requirement holds."""
        return bool(self._doc["ok"])

    @property
    def first_violation(self) -> Optional[Dict[str, Any]]:
        """The earliest failing check, or ``None``."""
        return self._doc.get("first_violation")

    @property
    def checks(self) -> List[Dict[str, Any]]:
        """Every check (rigid: ``checks``; scenarios: ``scenarios``)."""
        if "checks" in self._doc:
            return self._doc["checks"]
        return self._doc.get("scenarios", [])

    @property
    def model(self) -> str:
        """``rigid`` (exact extrema of the closed form) or ``viscoelastic`` (scenarios)."""
        return self._doc["model"]

    @property
    def config(self) -> str:
        """The name of the checked document."""
        return self._doc["config"]

    def to_dict(self) -> Dict[str, Any]:
        """The CLI's report (``json.loads`` of ``tether-opt verify``)."""
        return dict(self._doc)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Report):
            return NotImplemented
        return self._doc == other._doc

    def __reduce__(self) -> Tuple[Any, Tuple[Dict[str, Any]]]:
        return (Report, (self._doc,))

    def __repr__(self) -> str:
        return f"Report(config={self.config!r}, ok={self.ok}, first_violation={self.first_violation!r})"


def _write(svg: str, path: Union[str, "os.PathLike[str]", None]) -> str:
    """``svg``, written to ``path`` when one is given (UTF-8)."""
    if path is not None:
        with open(path, "wb") as f:
            f.write(svg.encode("utf-8"))
    return svg
