"""The arguments of the functions beside the config: each is refused as
:class:`InvalidInput` naming the argument (``points``, ``shard``, ``samples``, ``seed``,
``timeout``, ``cancel``, ``progress``) when it is not of its kind; a value of the right
kind is then checked by the request layer (``points`` in 2..=1000, ``shard`` k < n, …),
which names it the same way.

No value is converted with loss: ``2.9`` is not a whole number, ``"10"`` is not a number,
``True`` is not a count.
"""

from __future__ import annotations

import math
import operator
from typing import Any, Callable, Optional, Tuple

from ._errors import InvalidArgumentType, InvalidInput

#: The largest whole number an argument may be: the request layer counts in 64 bits.
MAX_WHOLE = 2**64 - 1


def _shown(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def whole(value: Any, path: str) -> int:
    """A whole number in 0..=2⁶⁴-1: an ``int`` or anything with ``__index__`` (numpy
    integers), never a bool, a float or a string."""
    if isinstance(value, bool):
        raise InvalidInput(path, f"expected a whole number ≥ 0, got {value!r}")
    try:
        n = operator.index(value)
    except TypeError:
        raise InvalidInput(
            path, f"expected a whole number ≥ 0, got {_shown(value)}"
        ) from None
    if n < 0:
        raise InvalidInput(path, f"expected a whole number ≥ 0, got {n}")
    if n > MAX_WHOLE:
        raise InvalidInput(path, f"must be at most {MAX_WHOLE}, got {n:.3e}")
    return n


def optional_whole(value: Any, path: str) -> Optional[int]:
    """:func:`whole`, or None."""
    return None if value is None else whole(value, path)


def shard(value: Any) -> Optional[Tuple[int, int]]:
    """``shard=(k, n)``: a tuple or list of two whole numbers, or None."""
    if value is None:
        return None
    if not isinstance(value, (tuple, list)) or len(value) != 2:
        raise InvalidInput(
            "shard", f"expected (k, n), two whole numbers, got {_shown(value)}"
        )
    return whole(value[0], "shard[0]"), whole(value[1], "shard[1]")


def timeout(value: Any) -> Optional[float]:
    """``timeout=`` seconds: a finite number > 0, or None."""
    if value is None:
        return None
    if isinstance(value, (bool, str, bytes)) or not hasattr(value, "__float__"):
        raise InvalidInput(
            "timeout", f"expected a number of seconds > 0, got {_shown(value)}"
        )
    try:
        s = float(value)
    except (TypeError, ValueError, OverflowError):
        raise InvalidInput(
            "timeout", f"expected a number of seconds > 0, got {_shown(value)}"
        ) from None
    if not (math.isfinite(s) and s > 0):
        raise InvalidInput("timeout", f"expected a number of seconds > 0, got {s!r}")
    return s


def cancel(value: Any) -> Any:
    """``cancel=``: an object with ``is_set()`` (a ``threading.Event``, a
    ``multiprocessing.Event``), or None."""
    if value is not None and not callable(getattr(value, "is_set", None)):
        raise InvalidArgumentType(
            "cancel",
            "expected an object with an is_set() method, such as a threading.Event, "
            f"got {type(value).__name__}",
        )
    return value


def progress(value: Any) -> Optional[Callable[[int, int], Any]]:
    """``progress=``: a callable, or None."""
    if value is not None and not callable(value):
        raise InvalidArgumentType(
            "progress",
            f"expected a callable progress(done, total), got {type(value).__name__}",
        )
    return value
