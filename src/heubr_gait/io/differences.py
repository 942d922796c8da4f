"""Compare a generated artefact with a committed one by structure and numbers, never as text.

The last one or two digits of a float computed by the package differ between CPUs and numpy builds (fused
multiply-adds, SIMD reductions), so a generated URDF or search result is never compared with its committed copy
character for character. :func:`urdf_differences` compares two URDF texts as XML trees, :func:`json_differences`
two JSON values as trees; both return one line per difference (an empty list: the same artefact) and let each
number differ by a stated relative tolerance. The default tolerances are far above the last bits of a double
(about 1e-16 relative) and far below any change of physical meaning.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from collections.abc import Mapping, Sequence
from typing import Any

URDF_REL_TOL = 1e-12
"""Relative tolerance of a URDF number (a mass [kg], a length [m], an inertia [kg m^2]) against its committed copy."""
JSON_REL_TOL = 1e-9
"""Relative tolerance of a number of a committed JSON result (a searched parameter, a usage ratio)."""
ABS_TOL = 1e-300
"""Absolute tolerance near zero: a number that should be 0 may be a denormal on another CPU."""


def numbers_close(expected: float, actual: float, rel: float, abs_tol: float = ABS_TOL) -> bool:
    """Whether ``actual`` is within ``rel`` relative (or ``abs_tol`` absolute) of ``expected``; NaN equals NaN."""
    if math.isnan(expected) or math.isnan(actual):
        return math.isnan(expected) and math.isnan(actual)
    return math.isclose(expected, actual, rel_tol=rel, abs_tol=abs_tol)


def _numbers(text: str) -> list[float] | None:
    """The whitespace-separated numbers of an attribute, or ``None`` if it is not all numbers."""
    try:
        return [float(token) for token in text.split()]
    except ValueError:
        return None


def _same_value(expected: str, actual: str, rel: float) -> bool:
    """Equal text, or the same count of numbers, each within ``rel`` of the other (1e-300 absolute near 0)."""
    if expected == actual:
        return True
    a, b = _numbers(expected), _numbers(actual)
    if a is None or b is None or len(a) != len(b) or not a:
        return False
    return all(numbers_close(x, y, rel) for x, y in zip(a, b, strict=True))


def _element_differences(e: ET.Element, a: ET.Element, where: str, rel: float, out: list[str]) -> None:
    tag = "comment" if e.tag is ET.Comment else e.tag
    here = f"{where}/{tag}" + (f"[@name='{e.get('name')}']" if e.get("name") is not None else "")
    if e.tag != a.tag:
        out.append(f"{here}: element <{a.tag}> instead of <{e.tag}>")
        return
    if sorted(e.attrib) != sorted(a.attrib):
        out.append(f"{here}: attributes {sorted(a.attrib)} instead of {sorted(e.attrib)}")
    for key in sorted(set(e.attrib) & set(a.attrib)):
        if not _same_value(e.attrib[key], a.attrib[key], rel):
            out.append(f"{here}@{key}: {a.attrib[key]!r} instead of {e.attrib[key]!r}")
    if (e.text or "").strip() != (a.text or "").strip():
        out.append(f"{here}: text {(a.text or '').strip()!r} instead of {(e.text or '').strip()!r}")
    if len(e) != len(a):
        out.append(f"{here}: {len(a)} child elements instead of {len(e)}")
        return
    for ce, ca in zip(e, a, strict=True):
        _element_differences(ce, ca, here, rel, out)


def _parse_with_comments(text: str) -> ET.Element:
    parser = ET.XMLParser(target=ET.TreeBuilder(insert_comments=True))
    return ET.fromstring(text, parser=parser)


def urdf_differences(expected: str, actual: str, rel: float = URDF_REL_TOL) -> list[str]:
    """Where the URDF text ``actual`` differs from ``expected``, one line each (empty: the same URDF).

    Compares the XML structure of ``<robot>``: the same elements and comments in the same order, the same
    attribute names and the same text, exactly; an attribute of numbers (``xyz="0.1 0 -0.2"``) may differ by
    ``rel`` relative in each number (the last bits of a float computed by another numpy or CPU). Layout
    between elements, the XML declaration and the comments before ``<robot>`` are not compared.
    """
    out: list[str] = []
    _element_differences(_parse_with_comments(expected), _parse_with_comments(actual), "", rel, out)
    return out


def _kind(value: Any) -> str:
    if isinstance(value, bool) or value is None:
        return repr(value)
    if isinstance(value, int | float):
        return "number"
    if isinstance(value, str):
        return "string"
    if isinstance(value, Mapping):
        return "object"
    if isinstance(value, Sequence):
        return "array"
    return type(value).__name__


def _json_walk(expected: Any, actual: Any, where: str, rel: float, abs_tol: float, out: list[str]) -> None:
    ke, ka = _kind(expected), _kind(actual)
    if ke == "number" and ka == "number":
        if not numbers_close(float(expected), float(actual), rel, abs_tol):
            out.append(f"{where or '/'}: {actual!r} instead of {expected!r} (beyond {rel:g} relative)")
        return
    if ke != ka or ke in ("True", "False", "None"):
        if ke != ka:
            out.append(f"{where or '/'}: {ka} {actual!r} instead of {ke} {expected!r}"[:300])
        return
    if ke == "string":
        if expected != actual:
            out.append(f"{where or '/'}: {actual!r} instead of {expected!r}"[:300])
        return
    if ke == "object":
        missing, extra = sorted(set(expected) - set(actual)), sorted(set(actual) - set(expected))
        if missing or extra:
            out.append(f"{where or '/'}: keys missing {missing}, unexpected {extra}"[:300])
        for key in sorted(set(expected) & set(actual)):
            _json_walk(expected[key], actual[key], f"{where}/{key}", rel, abs_tol, out)
        return
    if len(expected) != len(actual):
        out.append(f"{where or '/'}: {len(actual)} items instead of {len(expected)}")
        return
    for i, (e, a) in enumerate(zip(expected, actual, strict=True)):
        _json_walk(e, a, f"{where}/{i}", rel, abs_tol, out)


def json_differences(expected: Any, actual: Any, rel: float = JSON_REL_TOL, abs_tol: float = ABS_TOL) -> list[str]:
    """Where the JSON value ``actual`` differs from ``expected``, one line each with its path (empty: the same).

    Objects must have the same keys, arrays the same length, strings, booleans and nulls be equal; numbers
    (int or float alike) may differ by ``rel`` relative or ``abs_tol`` absolute. The paths are JSON-pointer
    like (``/outcome/BC/worst/B/0/1``).
    """
    out: list[str] = []
    _json_walk(expected, actual, "", rel, abs_tol, out)
    return out


def differences_message(what: str, differences: Sequence[str], rel: float, shown: int = 8) -> str:
    """One paragraph for a failed comparison: what differs, beyond which tolerance, the first ``shown`` lines."""
    head = (
        f"{what}: {len(differences)} difference(s) beyond {rel:g} relative in numbers (or in structure); "
        "the last digits of a float may differ between CPUs, these differ more:"
    )
    more = [f"... and {len(differences) - shown} more"] if len(differences) > shown else []
    return "\n  ".join([head, *differences[:shown], *more])
