"""Strict JSON: what the package writes, and the structure check of what it reads back from a cache.

:func:`dumps_strict` writes every non-finite float (NaN, +-Infinity, which are not JSON) as ``null``
and numpy scalars and arrays as plain numbers and lists, so every output parses with
:func:`loads_strict` (``json.loads`` refusing ``NaN`` and ``Infinity``). A ``null`` where a number is
expected means "no value" (for example no ZMP where no normal force acts); a report states why next to
it where a reason can be given.

:func:`conforms` checks a parsed value against a small schema (see its docstring): a cache entry that
does not conform is treated as missing.
"""

from __future__ import annotations

import json
import math
import re
from collections.abc import Mapping
from typing import Any

FINITE = "finite"
"""Schema of a finite real number (an int or a float, not a bool)."""
POSITIVE = "positive"
"""Schema of a finite real number > 0."""
_JSON_BRACKETS = re.compile(r'"(?:[^"\\]|\\.)*"|[\[\]{}]')


def _clean(value: Any) -> Any:
    """``value`` with non-finite floats as None and numpy values as Python ones (recursively)."""
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, (str, int, bool)) or value is None:
        return value
    if isinstance(value, Mapping):
        return {k: _clean(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_clean(v) for v in value]
    tolist = getattr(value, "tolist", None)  # a numpy scalar or array
    if callable(tolist):
        return _clean(tolist())
    return value


def dumps_strict(value: Any, **kwargs: Any) -> str:
    """``json.dumps(value, **kwargs)`` with NaN and +-Infinity written as ``null`` (the text is strict JSON).

    Raises:
        ValueError: never for non-finite floats; ``allow_nan`` is forced off, so anything left that is not
            JSON fails loudly instead of being written.
    """
    kwargs["allow_nan"] = False
    return json.dumps(_clean(value), **kwargs)


def _refuse_constant(name: str) -> Any:
    raise ValueError(f"{name} is not JSON")


def loads_strict(text: str | bytes) -> Any:
    """``json.loads`` refusing ``NaN``, ``Infinity`` and ``-Infinity`` (``ValueError``)."""
    return json.loads(text, parse_constant=_refuse_constant)


class TooDeep(ValueError):
    """A JSON text nested more deeply than its reader allows (a ``ValueError``: handled where bad JSON is)."""


MAX_JSON_DEPTH = 32
"""Most levels of arrays and objects :func:`loads_bounded` parses (the package's own files nest at most 6)."""


def json_depth(text: str | bytes) -> int:
    """The deepest nesting of arrays and objects in a JSON text, counted on its brackets outside strings.

    Linear in the text and without recursion (``json.loads`` recurses once per level: 100 000 levels raise
    ``RecursionError``).
    """
    if isinstance(text, bytes):
        text = text.decode("utf-8", errors="replace")
    depth = deepest = 0
    for m in _JSON_BRACKETS.finditer(text):
        c = m.group()[0]
        if c in "[{":
            depth += 1
            deepest = max(deepest, depth)
        elif c in "]}":
            depth -= 1
    return deepest


def loads_bounded(text: str | bytes, max_depth: int = MAX_JSON_DEPTH) -> Any:
    """:func:`loads_strict` of a text nested at most ``max_depth`` levels (counted before it is parsed).

    Raises:
        TooDeep: deeper than ``max_depth`` (a ``ValueError``, as any other bad JSON).
        ValueError: not strict JSON.
    """
    depth = json_depth(text)
    if depth > max_depth:
        raise TooDeep(f"nested {depth} levels deep, more than the bound {max_depth}")
    return loads_strict(text)


class Opt:
    """Schema of a dict key that may be absent (its value, when present, must match ``schema``)."""

    def __init__(self, schema: Any) -> None:
        self.schema = schema


def conforms(value: Any, schema: Any) -> bool:
    """True if ``value`` (parsed JSON) matches ``schema``.

    A schema is :data:`FINITE` (a finite real number), :data:`POSITIVE` (one > 0), ``int`` (not a
    bool), ``bool``, ``str``, ``None`` (the value None), ``object`` (anything), a tuple (any of its
    schemas), a one-element list ``[s]`` (a list of values matching ``s``), ``{str: s}`` (an object
    whose every value matches ``s``), or a dict of keys to schemas (an object with at least these keys;
    :class:`Opt` marks one that may be absent).
    """
    if schema is object:
        return True
    if schema is None:
        return value is None
    if schema in (FINITE, POSITIVE):
        return _conforms_number(value, positive=schema == POSITIVE)
    if schema is bool:
        return isinstance(value, bool)
    if schema is int:
        return isinstance(value, int) and not isinstance(value, bool)
    if schema is str:
        return isinstance(value, str)
    if isinstance(schema, tuple):
        return any(conforms(value, s) for s in schema)
    if isinstance(schema, list):
        return isinstance(value, list) and all(conforms(v, schema[0]) for v in value)
    if isinstance(schema, dict):
        return _conforms_object(value, schema)
    raise TypeError(f"not a schema: {schema!r}")


def _conforms_number(value: Any, positive: bool) -> bool:
    """True if ``value`` is a finite real number (not a bool), and > 0 when ``positive``."""
    if not isinstance(value, (int, float)) or isinstance(value, bool):
        return False
    try:
        x = float(value)
    except OverflowError:  # an integer of hundreds of digits
        return False
    return math.isfinite(x) and (not positive or x > 0)


def _conforms_object(value: Any, schema: dict[Any, Any]) -> bool:
    """True if ``value`` is an object matching the dict schema ``schema`` (see :func:`conforms`)."""
    if not isinstance(value, dict):
        return False
    if len(schema) == 1 and str in schema:
        return all(isinstance(k, str) and conforms(v, schema[str]) for k, v in value.items())
    for key, sub in schema.items():
        if isinstance(sub, Opt):
            if key in value and not conforms(value[key], sub.schema):
                return False
        elif key not in value or not conforms(value[key], sub):
            return False
    return True
