"""The exceptions of tether_opt: invalid input, a failed run and a cancelled call.

An infeasible or unconverged optimisation is not an exception: it is an answer whose
``status`` field says so.
"""

from __future__ import annotations

from typing import Any, Iterable, List, NamedTuple, Optional, Tuple

__all__ = [
    "TetherOptError",
    "FieldIssue",
    "InvalidInput",
    "InputNotFound",
    "InvalidArgumentType",
    "RunFailed",
    "Cancelled",
    "TimedOut",
]


class TetherOptError(Exception):
    """Base class of every exception tether_opt raises."""


class FieldIssue(NamedTuple):
    """One offending field of an invalid input: its JSON path (``""``: the document itself)
    and what is wrong with the value given."""

    path: str
    message: str


def _line(path: str, message: str) -> str:
    return f"{path}: {message}" if path else message


class InvalidInput(TetherOptError, ValueError):
    """The input is malformed or a value is out of range (the CLI's exit code 2).

    ``errors`` lists every offending field as :class:`FieldIssue` (path, message), in
    document order. ``path`` and ``message`` are the first of them: ``path`` is the JSON path
    of the bad value in the document (``system.tug_mass_kg``, ``law.coefficients[3]``; the
    argument's name for a bad argument, ``points``; ``""`` for the document itself) and
    ``message`` says what is wrong with the value given.
    """

    def __init__(
        self,
        path: str,
        message: str,
        errors: Optional[Iterable[Tuple[str, str]]] = None,
    ) -> None:
        super().__init__(path, message)
        self.path = path
        self.message = message
        issues = [FieldIssue(str(p), str(m)) for p, m in (errors or ())]
        self.errors: List[FieldIssue] = issues or [FieldIssue(path, message)]

    def __str__(self) -> str:
        return "\n".join(_line(i.path, i.message) for i in self.errors)

    def __reduce__(self) -> Any:
        return (type(self), (self.path, self.message, [tuple(i) for i in self.errors]))


class InputNotFound(InvalidInput, FileNotFoundError):
    """The input file does not exist: an :class:`InvalidInput` (path ``""``, the document
    itself) that is also a ``FileNotFoundError`` whose ``filename`` is the path tried."""

    def __init__(self, filename: str, strerror: str = "No such file or directory") -> None:
        super().__init__("", f"{filename}: {strerror}")
        self.errno = 2
        self.strerror = strerror
        self.filename = filename

    def __reduce__(self) -> Any:
        return (type(self), (self.filename, self.strerror))


class InvalidArgumentType(InvalidInput, TypeError):
    """An argument of the wrong kind where Python code would raise ``TypeError`` (a
    ``progress`` that is not callable, a ``cancel`` without ``is_set``): an
    :class:`InvalidInput` naming the argument that is also a ``TypeError``."""


class RunFailed(TetherOptError, RuntimeError):
    """The input was valid but the run could not complete (the CLI's exit code 1)."""

    def __init__(self, message: str) -> None:
        super().__init__(message)
        self.message = message

    def __str__(self) -> str:
        return self.message


class Cancelled(TetherOptError):
    """The call was stopped by its ``cancel`` handle (its ``is_set()`` became true) before it
    finished; nothing of the partial run is kept."""

    def __init__(self, message: str = "cancelled") -> None:
        super().__init__(message)
        self.message = message

    def __str__(self) -> str:
        return self.message


class TimedOut(Cancelled, TimeoutError):
    """The call ran longer than its ``timeout`` (seconds) and was stopped: a
    :class:`Cancelled` that is also a ``TimeoutError``."""
