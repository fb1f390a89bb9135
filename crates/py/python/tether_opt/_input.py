"""Inputs as the request layer reads them: a dict, a path, a JSON string or bytes become
the JSON document (bytes) and the name the result is labelled with.

A mapping is walked once before it is written as JSON, so that what JSON cannot hold (NaN,
infinities, a set, an arbitrary object, a key that is not a string, nesting deeper than the
JSON reader takes) is refused as :class:`InvalidInput` naming the JSON path of the value, as
the request layer names the paths of the values it refuses. A file is read up to the
document limit and one byte more, never whole before its size is known.
"""

from __future__ import annotations

import json
import math
import os
from typing import Any, List, Mapping, Optional, Tuple, Union

from . import _core
from ._errors import InputNotFound, InvalidInput

#: What every function accepts as a config (or, for ``simulate`` and ``verify``, a
#: ``solve`` result): a mapping, a path, a JSON text or its bytes.
Source = Union[Mapping[str, Any], "os.PathLike[str]", str, bytes, bytearray, memoryview]

#: The name of an input given as data, as the CLI names its built-in default.
DEFAULT_NAME = "default"


def _key(path: str, key: str) -> str:
    return f"{path}.{key}" if path else key


def _plain_key(path: str, key: Any) -> str:
    """A mapping's key as JSON writes it (``json.dumps`` turns numbers, booleans and None
    into strings the same way)."""
    if isinstance(key, str):
        return key
    if isinstance(key, bool) or key is None:
        return json.dumps(key)
    if isinstance(key, int):
        return str(key)
    if isinstance(key, float) and math.isfinite(key):
        return repr(key)
    raise InvalidInput(
        path, f"a key must be a string, got {type(key).__name__} {key!r:.40}"
    )


def _as_data(value: Any) -> Any:
    """numpy scalars and arrays (``tolist()``) and results (``to_dict()``) as plain data;
    anything else as it is."""
    if isinstance(value, (str, int, float, bool, list, tuple, dict)) or value is None:
        return value
    tolist = getattr(value, "tolist", None)
    if callable(tolist):
        return tolist()
    to_dict = getattr(value, "to_dict", None)
    if callable(to_dict):
        return to_dict()
    return value


def plain(value: Any, path: str = "") -> Any:
    """``value`` as plain JSON data (dicts with string keys, lists, str, int, finite float,
    bool, None), or :class:`InvalidInput` naming the path of the first value JSON cannot
    hold (``path`` is where ``value`` sits in the document)."""
    out: List[Any] = [None]
    # An explicit stack, not recursion: a dict nested thousands deep is refused at its
    # depth limit, not by a RecursionError. Each entry: (value, its path, depth, where to
    # put its plain form).
    stack: List[Tuple[Any, str, int, Any, Any]] = [(value, path, 0, out, 0)]
    while stack:
        v, at, depth, into, slot = stack.pop()
        v = _as_data(v)
        if isinstance(v, bool) or v is None or isinstance(v, (str, int)):
            into[slot] = v if type(v) in (bool, str, int) or v is None else _base(v)
        elif isinstance(v, float):
            if not math.isfinite(v):
                raise InvalidInput(at, f"expected a finite number, got {v!r}")
            into[slot] = float(v)
        elif isinstance(v, (Mapping, list, tuple)):
            if depth >= _core.MAX_DEPTH:
                raise InvalidInput(
                    at,
                    f"nested more than {_core.MAX_DEPTH} levels deep, the most a document "
                    "may hold",
                )
            if isinstance(v, Mapping):
                d: dict = {}
                into[slot] = d
                items = [(_plain_key(at, k), x) for k, x in v.items()]
                for k, _ in items:
                    if k in d:
                        raise InvalidInput(
                            _key(at, k), "duplicate key: given more than once in the same object"
                        )
                    d[k] = None
                for k, x in reversed(items):
                    stack.append((x, _key(at, k), depth + 1, d, k))
            else:
                seq: List[Any] = [None] * len(v)
                into[slot] = seq
                for i in reversed(range(len(v))):
                    stack.append((v[i], f"{at}[{i}]", depth + 1, seq, i))
        else:
            raise InvalidInput(at, f"not JSON data: a {type(v).__name__}")
    return out[0]


def _base(v: Any) -> Any:
    """A subclass of str or int (an IntEnum, a str enum) as its plain value."""
    return str(v) if isinstance(v, str) else int(v)


def _read(path: str) -> bytes:
    """At most the document limit and one byte more of the file at ``path``."""
    limit = _core.MAX_DOCUMENT_BYTES
    try:
        with open(path, "rb") as f:
            data = f.read(limit + 1)
    except FileNotFoundError as e:
        raise InputNotFound(path, e.strerror or "No such file or directory") from e
    except OSError as e:
        raise InvalidInput("", f"{path}: {e.strerror or e}") from e
    if len(data) > limit:
        raise InvalidInput(
            "",
            f"{path}: larger than the limit of {limit} bytes for one document (a config is "
            "a few kilobytes; see docs/limits.md)",
        )
    return data


def check_name(name: Any) -> Optional[str]:
    """``name=`` as given: a string or None."""
    if name is not None and not isinstance(name, str):
        raise InvalidInput("name", f"expected a string, got {type(name).__name__}")
    return name


def document(source: Any, name: Any = None) -> Tuple[str, bytes]:
    """The name and JSON bytes of ``source``.

    - a mapping (or an object with ``to_dict()``, such as a result): written as JSON after
      :func:`plain` has checked it;
    - ``str`` starting with ``{`` (after blanks): JSON text; any other ``str`` or a
      ``PathLike``: a file, read as bytes (at most the document limit) and named by its
      path (as the CLI names it);
    - ``bytes`` / ``bytearray`` / ``memoryview``: JSON text.
    """
    name = check_name(name)
    if isinstance(source, (bytes, bytearray, memoryview)):
        return name or DEFAULT_NAME, bytes(source)
    if isinstance(source, str) and source.lstrip().startswith("{"):
        return name or DEFAULT_NAME, source.encode("utf-8", "surrogatepass")
    if isinstance(source, (str, os.PathLike)):
        try:
            path = os.fspath(source)
        except TypeError as e:
            raise InvalidInput("", f"not a path: {e}") from e
        if not isinstance(path, str):
            path = os.fsdecode(path)
        return name or path, _read(path)
    if not isinstance(source, Mapping) and callable(getattr(source, "to_dict", None)):
        source = source.to_dict()
    if not isinstance(source, Mapping):
        raise InvalidInput(
            "",
            f"expected a dict, a path, a JSON string or bytes, got {type(source).__name__}",
        )
    return name or DEFAULT_NAME, encode(source)


def encode(value: Any, path: str = "") -> bytes:
    """``value`` (at ``path`` in the document) as JSON bytes, checked by :func:`plain`."""
    return json.dumps(plain(value, path), allow_nan=False).encode("utf-8", "surrogatepass")
