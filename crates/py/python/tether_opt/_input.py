"""Inputs as the request layer reads them: a dict, a path, a JSON string or bytes become
the JSON document (bytes) and the name the result is labelled with."""

from __future__ import annotations

import json
import os
from typing import Any, Mapping, Tuple, Union

from ._errors import InvalidInput

#: What every function accepts as a config (or, for ``simulate`` and ``verify``, a
#: ``solve`` result): a mapping, a path, a JSON text or its bytes.
Source = Union[Mapping[str, Any], "os.PathLike[str]", str, bytes, bytearray, memoryview]

#: The name of an input given as data, as the CLI names its built-in default.
DEFAULT_NAME = "default"


def _plain(value: Any) -> Any:
    """numpy scalars and arrays (and anything else with ``tolist``) as plain JSON data."""
    tolist = getattr(value, "tolist", None)
    if callable(tolist):
        return tolist()
    to_dict = getattr(value, "to_dict", None)
    if callable(to_dict):
        return to_dict()
    raise TypeError(f"{type(value).__name__} is not JSON data")


def document(source: Any, name: str | None = None) -> Tuple[str, bytes]:
    """The name and JSON bytes of ``source``.

    - a mapping (or an object with ``to_dict()``, such as a result): written as JSON; NaN and
      infinities are rejected, as JSON has none;
    - ``str`` starting with ``{`` (after blanks): JSON text; any other ``str`` or a
      ``PathLike``: a file, read as bytes and named by its path (as the CLI names it);
    - ``bytes`` / ``bytearray`` / ``memoryview``: JSON text.
    """
    if isinstance(source, (bytes, bytearray, memoryview)):
        return name or DEFAULT_NAME, bytes(source)
    if isinstance(source, str) and source.lstrip().startswith("{"):
        return name or DEFAULT_NAME, source.encode("utf-8")
    if isinstance(source, (str, os.PathLike)):
        path = os.fspath(source)
        try:
            with open(path, "rb") as f:
                data = f.read()
        except OSError as e:
            raise InvalidInput("", f"{path}: {e.strerror or e}") from e
        return name or str(path), data
    if not isinstance(source, Mapping) and callable(getattr(source, "to_dict", None)):
        source = source.to_dict()
    if not isinstance(source, Mapping):
        raise InvalidInput(
            "",
            f"expected a dict, a path, a JSON string or bytes, got {type(source).__name__}",
        )
    try:
        text = json.dumps(source, allow_nan=False, default=_plain)
    except ValueError as e:
        raise InvalidInput("", f"not JSON data: {e}") from e
    except TypeError as e:
        raise InvalidInput("", f"not JSON data: {e}") from e
    return name or DEFAULT_NAME, text.encode("utf-8")
