"""The gaits: one :class:`~heubr_gait.gaits.base.Gait` per letter (A, B, C), their registry and presets.

``gait("C")`` is gait C (:mod:`heubr_gait.gaits.c`); :func:`gait_letters` the registered letters in order;
:data:`PRESETS` every registered gait's presets (name -> ``(letter, parameters)``); :func:`register` adds a
gait (a test's toy gait: no package file changes). :class:`~heubr_gait.gaits.parameters.GaitParameters` and
its bounds are in :mod:`heubr_gait.gaits.parameters`. How to add a gait: ``docs/architecture.md``.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Generic, TypeVar

from heubr_gait.exceptions import InvalidParameter
from heubr_gait.gaits import a, b, c
from heubr_gait.gaits.base import Gait, PlotStyle, SearchBox
from heubr_gait.gaits.parameters import GaitParameters, with_overrides

__all__ = [
    "PRESETS",
    "UNUSED_FIELDS",
    "PAPER_COMPARISON",
    "PACKAGE_LETTERS",
    "PAPER_PAIRS",
    "ByLetter",
    "Comparison",
    "Gait",
    "PlotStyle",
    "SearchBox",
    "check_gait",
    "defaults_for",
    "gait",
    "gait_letters",
    "gait_parameters",
    "gaits",
    "in_words",
    "letters_or",
    "preset",
    "register",
    "registered",
    "toe_driven_letters",
    "toe_locked_letters",
    "unregister",
]

_REGISTRY: dict[str, Gait] = {g.letter: g for g in (a.GAIT, b.GAIT, c.GAIT)}
PACKAGE_LETTERS: tuple[str, ...] = tuple(_REGISTRY)
"""The letters of the package's own gaits: the ones a process that did not :func:`register` a gait knows (a Dask
worker, which imports the package afresh)."""


@dataclass(frozen=True)
class Comparison:
    """A comparison of gaits the reports and claims make: ``subject`` against each of ``references`` (letters)."""

    subject: str
    references: tuple[str, ...]

    @property
    def letters(self) -> tuple[str, ...]:
        """The compared gaits' letters, sorted."""
        return tuple(sorted({self.subject, *self.references}))

    def pairs(self, present: Iterable[str]) -> list[tuple[str, str]]:
        """``(subject, reference)`` for each reference in ``present``, in order; none without the subject."""
        present = set(present)
        if self.subject not in present:
            return []
        return [(self.subject, r) for r in self.references if r in present]


PAPER_COMPARISON = Comparison("C", ("A", "B"))
"""The paper's question: does gait C (the toe driven) walk further, faster, cheaper than A and B (the toe locked)?
The letters are the claim's data (keys such as ``C_vs_A`` in envelope.json), not a behaviour of a gait."""

PAPER_PAIRS: tuple[tuple[str, str], ...] = (("C", "A"), ("C", "B"), ("B", "A"))
"""The paper's comparisons of its cases (Fig. 4, Table II): (subject, reference) gait letters (the claims' data)."""


def gait_letters() -> tuple[str, ...]:
    """The registered gaits' letters, in order of registration (``("A", "B", "C")`` in the package)."""
    return tuple(_REGISTRY)


def gaits() -> tuple[Gait, ...]:
    """The registered gaits, in the order of :func:`gait_letters`."""
    return tuple(_REGISTRY.values())


def toe_locked_letters() -> tuple[str, ...]:
    """The registered gaits whose toe is locked (``("A", "B")`` in the package), in order."""
    return tuple(g.letter for g in _REGISTRY.values() if g.toe_locked)


def letters_or() -> str:
    """The registered letters as a case file writes them: ``"'A', 'B' or 'C'"`` in the package."""
    return in_words([repr(g) for g in _REGISTRY], "or")


def toe_driven_letters() -> tuple[str, ...]:
    """The registered gaits whose toe joint is driven (``("C",)`` in the package), in order."""
    return tuple(g.letter for g in _REGISTRY.values() if not g.toe_locked)


def in_words(words: Sequence[str], conjunction: str = "and") -> str:
    """``("A", "B")`` as ``"A and B"``, ``("A", "B", "C")`` as ``"A, B and C"`` (for the reports' prose)."""
    return words[0] if len(words) == 1 else ", ".join(words[:-1]) + f" {conjunction} " + words[-1]


def gait(letter: object) -> Gait:
    """The gait of ``letter`` (``"A"``, ``"B"``, ``"C"`` or a registered one).

    Raises:
        InvalidParameter: ``letter`` is not a registered gait's (the message lists them).
    """
    found = _REGISTRY.get(letter) if isinstance(letter, str) else None
    if found is None:
        raise InvalidParameter("gait", letter, f"must be one of {list(_REGISTRY)}")
    return found


def check_gait(letter: object) -> str:
    """Return ``letter`` if it is a registered gait's (``"A"``, ``"B"``, ``"C"``); else raise as :func:`gait`."""
    return gait(letter).letter


def register(new: Gait) -> Gait:
    """Add ``new`` to the registry (after the others) and return it; :func:`unregister` takes it out.

    Raises:
        InvalidParameter: ``new`` is not a :class:`Gait`, its letter is taken, or one of its preset names is.
    """
    if not isinstance(new, Gait):
        raise InvalidParameter("gait", new, "must be a heubr_gait.gaits.Gait")
    if new.letter in _REGISTRY:
        raise InvalidParameter("gait", new.letter, f"letter taken: not one of {list(_REGISTRY)}", fix="unregister it")
    for name in new.presets:
        if name in PRESETS:
            raise InvalidParameter("preset", name, f"name taken: not one of {sorted(PRESETS)}", fix="rename it")
    _REGISTRY[new.letter] = new
    return new


def unregister(letter: str) -> Gait:
    """Take the gait of ``letter`` out of the registry and return it (raises as :func:`gait`)."""
    return _REGISTRY.pop(gait(letter).letter)


@contextmanager
def registered(new: Gait) -> Iterator[Gait]:
    """``new`` registered for the ``with`` block (:func:`register`, then :func:`unregister`)."""
    register(new)
    try:
        yield new
    finally:
        _REGISTRY.pop(new.letter, None)


class _Presets(Mapping[str, tuple[str, GaitParameters]]):
    """Every registered gait's presets, in registration order: name -> ``(letter, parameters)`` (read only)."""

    def _all(self) -> dict[str, tuple[str, GaitParameters]]:
        return {name: (g.letter, p) for g in _REGISTRY.values() for name, p in g.presets.items()}

    def __getitem__(self, name: str) -> tuple[str, GaitParameters]:
        return self._all()[name]

    def __iter__(self) -> Iterator[str]:
        return iter(self._all())

    def __len__(self) -> int:
        return len(self._all())

    def __repr__(self) -> str:
        return repr(self._all())


_V = TypeVar("_V")


class ByLetter(Mapping[str, _V], Generic[_V]):
    """A read-only view letter -> ``attribute(gait)`` of every registered gait, in order (it follows :func:`register`).

    ``FREE_PARAMETERS = ByLetter(lambda g: g.search.free)`` is the search box of every gait, as a dict was.
    """

    def __init__(self, attribute: Callable[[Gait], _V]) -> None:
        self._attribute = attribute

    def __getitem__(self, letter: str) -> _V:
        return self._attribute(_REGISTRY[letter])

    def __iter__(self) -> Iterator[str]:
        return iter(tuple(_REGISTRY))

    def __len__(self) -> int:
        return len(_REGISTRY)

    def __repr__(self) -> str:
        return repr(dict(self))


PRESETS: Mapping[str, tuple[str, GaitParameters]] = _Presets()
"""The paper's four cases and ``C_D0.5_toe`` (gait C whose toe acts; not a paper case), and any registered
gait's presets: name -> (gait, parameters)."""
UNUSED_FIELDS: Mapping[str, tuple[str, ...]] = ByLetter(lambda g: g.unused_fields)
"""Fields a gait's plan does not depend on: a case file that sets one is refused (it would be ignored)."""


def preset(name: str) -> tuple[str, GaitParameters]:
    """The preset ``name`` as ``(gait, params)``; raises :class:`InvalidParameter` listing the names."""
    if name not in PRESETS:
        raise InvalidParameter("preset", name, f"must be one of {sorted(PRESETS)}")
    return PRESETS[name]


def defaults_for(letter: str) -> GaitParameters:
    """Default parameters of a gait: its default preset (``A_D0.5``, ``B_D0.5``, ``C_D0.5``: the paper's D = 0.5 m)."""
    return gait(letter).defaults


def gait_parameters(letter: str, overrides: Mapping[str, object] | None = None) -> GaitParameters:
    """:func:`defaults_for` ``letter`` with ``overrides`` applied (what a TOML case file gives).

    Raises:
        InvalidParameter: as a case file: an unknown field, a field the gait does not use (it would be
            ignored: ``gamma`` for gait B), or a value out of bounds.
    """
    g = gait(letter)
    if overrides is not None and not isinstance(overrides, Mapping):
        raise InvalidParameter("overrides", overrides, "must be a dict of field name -> value")
    for name, value in (overrides or {}).items():
        if name in g.unused_fields:
            raise InvalidParameter(
                name, value, f"gait {g.letter} does not use {name} (it would be ignored)", fix=f"remove {name}"
            )
    return with_overrides(g.defaults, overrides or {})
