"""The exceptions of tether_opt: invalid input and a failed run.

An infeasible or unconverged optimisation is not an exception: it is an answer whose
``status`` field says so.
"""

from __future__ import annotations

__all__ = ["TetherOptError", "InvalidInput", "RunFailed"]


class TetherOptError(Exception):
    """Base class of every exception tether_opt raises."""


class InvalidInput(TetherOptError, ValueError):
    """The input is malformed or a value is out of range (the CLI's exit code 2).

    ``path`` is the JSON path of the bad value in the document (``system.tug_mass_kg``,
    ``law.coefficients[3]``; ``""`` for the document itself) and ``message`` says what is
    wrong with the value given.
    """

    def __init__(self, path: str, message: str) -> None:
        super().__init__(path, message)
        self.path = path
        self.message = message

    def __str__(self) -> str:
        return f"{self.path}: {self.message}" if self.path else self.message


class RunFailed(TetherOptError, RuntimeError):
    """The input was valid but the run could not complete (the CLI's exit code 1)."""

    def __init__(self, message: str) -> None:
        super().__init__(message)
        self.message = message

    def __str__(self) -> str:
        return self.message
