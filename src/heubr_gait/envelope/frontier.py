"""The frontier of one gait: the longest feasible step at each cycle time, with D a decision variable.

An entry (:class:`FrontierEntry`) is one gait at one cycle time ``Tc``: :func:`search_and_certify` runs the
entry search of :mod:`heubr_gait.envelope.entry` for each seed (the main one and the restarts), confirms the
longest holding candidates at 1 ms (rounded down to the 1 cm lattice) together with the known feasible points
(the archive's, the entry's own earlier point), and searches the step one resolution longer: the entry's
``beyond``, whose binding limit is the entry's. The walk along the cycle times, the continuation sweeps, the
30 % gap rule and the top-speed search are :mod:`heubr_gait.envelope.continuation`'s. The method in full:
``docs/envelope.md``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

from heubr_gait.envelope.archive import ArchivedPoint
from heubr_gait.envelope.entry import (
    ACTIVE_USAGE,
    D_SEARCH_RANGE_M,
    RESOLUTION_M,
    SEARCH_BOUND,
    BracketSettings,
    FrontierSearch,
    Start,
    certify,
    confirmed_best,
    search_entry,
)
from heubr_gait.envelope.maximise import OptimumSettings
from heubr_gait.envelope.point import PointResult
from heubr_gait.envelope.space import SearchSpace
from heubr_gait.gaits.parameters import GaitParameters

__all__ = [
    "D_SEARCH_RANGE_M",
    "RESOLUTION_M",
    "SEARCH_BOUND",
    "BracketSettings",
    "FrontierEntry",
    "FrontierSearch",
    "GaitFrontier",
    "search_and_certify",
]


@dataclass(frozen=True)
class FrontierEntry:
    """The frontier of one gait at one cycle time.

    Attributes:
        gait, Tc [s]: where.
        max_D_m: the longest step confirmed feasible at 1 ms [m], on the resolution's lattice; None if none.
        binding: the limit that stops the step one resolution longer (the binding of ``beyond``; ``"search
            bound"`` at the top of the range; the bottom search's binding when none is feasible).
        at_search_bound: the search range, not a limit, stopped it.
        point: the confirmed frontier point, or None.
        beyond: the search one resolution beyond (infeasible), or None at the search bound.
        searches: every 1 ms run and point search of this entry, in order (confirmations, beyond searches).
        probes: unused (kept for envelope.json's ``probes_D_m``).
        refined: a cycle time added by the top-speed search.
        reused: (sensitivity) taken from the base frontier without a new search, and why.
        reason: (sensitivity) why the entry was searched again under the scaled limit.
        origin: ``"grid"`` (a cycle time of the run), ``"archive"`` (an archived point's cycle time) or
            ``"top speed"`` (the top-speed search's).
        restarts: the first pass's searches of this entry, one per seed (the main seed first), and the step
            each confirmed at 1 ms: ``{"seeds": [..], "max_D_m": [..]}`` (None where none held).
        active: the limits whose usage at the frontier point (1 ms) is at least ``ACTIVE_USAGE``.
        slices: the fixed steps searched above the best holding step [m] and whether one held.
        history: every search of this entry: ``{"stage", "seeds", "max_D_m"}`` (its confirmed step after it).
        gap: (continuation) a step more than ``gap_ratio`` away from a neighbour's, and what was done.
        n_evaluations: coarse evaluations of the maximisations and slices (the point searches count their own).
    """

    gait: str
    Tc: float
    max_D_m: float | None
    binding: str | None
    at_search_bound: bool
    point: PointResult | None
    beyond: PointResult | None
    searches: tuple[PointResult, ...] = ()
    probes: tuple[float, ...] = ()
    refined: bool = False
    reused: str = ""
    reason: str = ""
    origin: str = "grid"
    restarts: dict[str, list[Any]] = field(default_factory=dict)
    active: tuple[str, ...] = ()
    slices: tuple[tuple[float, bool], ...] = ()
    history: tuple[dict[str, Any], ...] = ()
    gap: str = ""
    n_evaluations: int = 0

    @property
    def speed_mps(self) -> float | None:
        """``max_D_m / Tc`` [m/s]."""
        return None if self.max_D_m is None else self.max_D_m / self.Tc

    @property
    def evaluations(self) -> int:
        """Coarse evaluations spent on this entry."""
        return self.n_evaluations + sum(p.evaluations for p in self.searches)

    def restart_spread_m(self) -> float | None:
        """The frontier step minus the shortest step a seed's search confirmed [m].

        None without restarts, or when no seed confirmed a step; a seed that confirmed none is left out
        (:meth:`missed_seeds`).
        """
        ds = [d for d in self.restarts.get("max_D_m", []) if d is not None]
        if len(self.restarts.get("max_D_m", [])) < 2 or self.max_D_m is None or not ds:
            return None
        return round(self.max_D_m - min(ds), 6)

    def missed_seeds(self) -> int:
        """How many of the first pass's seeds confirmed no step at all."""
        return sum(d is None for d in self.restarts.get("max_D_m", []))

    def monotonicity_failures(self) -> list[dict[str, float]]:
        """Pairs (a feasible D, a shorter D a point search did not find feasible) among this entry's searches [m].

        A 1 ms confirmation of one candidate that fails (no coarse evaluations of its own) is no verdict on
        its step and is not counted.
        """
        feasible = [p.D for p in self.searches if p.feasible]
        out = []
        for p in self.searches:
            if not p.feasible and p.evaluations > 0:
                longer = [d for d in feasible if d > p.D + 1e-9]
                if longer:
                    out.append({"infeasible_D_m": p.D, "feasible_D_m": max(longer)})
        return out

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form (one frontier entry of envelope.json)."""
        p = self.point
        pd = p.to_dict() if p is not None else None
        return {
            "Tc": self.Tc,
            "max_D_m": self.max_D_m,
            "speed_mps": self.speed_mps,
            "binding": self.binding,
            "at_search_bound": self.at_search_bound,
            "params": p.params_dict() if p is not None else None,
            "peak_load": pd["peak_load"] if pd is not None else None,
            "min_zmp_margin_m": pd["min_zmp_margin_m"] if pd is not None else None,
            "usage": p.usage if p is not None else {},
            "active": list(self.active),
            "beyond": self.beyond.to_dict() if self.beyond is not None else None,
            "point": pd,
            "searched_D_m": [s.D for s in self.searches],
            "searched_feasible": [s.feasible for s in self.searches],
            "probes_D_m": list(self.probes),
            "monotonicity_failures": self.monotonicity_failures(),
            "evaluations": self.evaluations,
            "n_evaluations": self.n_evaluations,
            "refined": self.refined,
            "origin": self.origin,
            "restarts": {k: list(v) for k, v in self.restarts.items()},
            "restart_spread_m": self.restart_spread_m(),
            "missed_seeds": self.missed_seeds(),
            "slices": [{"D_m": d, "holds": ok} for d, ok in self.slices],
            "history": list(self.history),
            "gap": self.gap,
            "reused": self.reused,
            "reason": self.reason,
            "searches": [s.to_dict() for s in self.searches],
        }

    @classmethod
    def from_dict(cls, gait: str, d: dict[str, Any]) -> FrontierEntry:
        """Inverse of :meth:`to_dict`."""

        def pr(x: dict[str, Any] | None) -> PointResult | None:
            return None if x is None else PointResult.from_dict(gait, x)

        return cls(
            gait,
            d["Tc"],
            d["max_D_m"],
            d["binding"],
            d["at_search_bound"],
            pr(d["point"]),
            pr(d["beyond"]),
            tuple(PointResult.from_dict(gait, s) for s in d["searches"]),
            tuple(d["probes_D_m"]),
            d["refined"],
            d["reused"],
            d.get("reason", ""),
            d.get("origin", "grid"),
            {k: list(v) for k, v in d.get("restarts", {}).items()},
            tuple(d.get("active", ())),
            tuple((s["D_m"], s["holds"]) for s in d.get("slices", ())),
            tuple(d.get("history", ())),
            d.get("gap", ""),
            d.get("n_evaluations", 0),
        )


def active_limits(point: PointResult | None) -> tuple[str, ...]:
    """The limits used at least :data:`ACTIVE_USAGE` at a frontier point (most used first)."""
    if point is None:
        return ()
    return tuple(k for k, u in sorted(point.usage.items(), key=lambda kv: -kv[1]) if u >= ACTIVE_USAGE)


def known_point(
    gait: str, Tc: float, D: float, u: Sequence[float], params: GaitParameters | None = None
) -> PointResult:
    """A point known feasible elsewhere (an archived one with its ``params``, an earlier search), to confirm again."""
    return PointResult(gait, D, Tc, True, params, math.nan, None, u=tuple(map(float, u)))


def archive_start(gait: str, a: ArchivedPoint, search: FrontierSearch) -> Start:
    """An archived point as a warm start ``(D, Tc, u)`` (its box point at its own step and cycle time)."""
    space = SearchSpace(gait, a.D_m, a.Tc_s, search.settings, search.robot)
    return (a.D_m, a.Tc_s, tuple(space.point(a.params)))


def search_and_certify(
    search: FrontierSearch,
    gait: str,
    Tc: float,
    starts: Sequence[Start],
    seeds: Sequence[int],
    effort: OptimumSettings | None = None,
    known: Sequence[PointResult] = (),
    known_beyond: PointResult | None = None,
    D_top: float | None = None,
    stage: str = "first pass",
) -> FrontierEntry:
    """One entry: the entry search per seed, the longest confirmed lattice point, the search beyond it.

    ``seeds``: the main seed first, then the restarts (their steps are recorded in ``restarts`` when more than
    one); ``known``: feasible points to confirm again (the archive's, an earlier point); ``known_beyond``, ``D_top``:
    a tighter limit's cap (:func:`heubr_gait.envelope.entry.certify`, :func:`~heubr_gait.envelope.entry.search_entry`).
    """
    runs: list[PointResult] = []
    best: PointResult | None = None
    per_seed: list[float | None] = []
    searched = [search_entry(search, gait, Tc, starts, s, effort, D_top) for s in seeds]
    for k, found in enumerate(searched):
        cands = [(c.D, c.Tc, c.u) for c in found.candidates]
        p, r = confirmed_best(search, gait, Tc, cands, known if k == 0 else ())
        runs += r
        per_seed.append(p.D if p is not None else None)
        if p is not None and (best is None or p.D > best.D + 1e-9):
            best = p
    failing = min((f.failing for f in searched if f.failing is not None), key=lambda c: c.violation, default=None)
    cert = certify(search, gait, Tc, best, runs, known_beyond, failing)
    restarts: dict[str, list[Any]] = {"seeds": list(seeds), "max_D_m": per_seed} if len(seeds) > 1 else {}
    history = ({"stage": stage, "seeds": list(seeds), "max_D_m": cert.max_D_m},)
    return FrontierEntry(
        gait, Tc, cert.max_D_m, cert.binding, cert.at_search_bound, cert.point, cert.beyond, cert.runs,
        restarts=restarts, active=active_limits(cert.point), slices=tuple(s for f in searched for s in f.slices),
        history=history, n_evaluations=sum(f.evaluations for f in searched),
    )  # fmt: skip


@dataclass(frozen=True)
class GaitFrontier:
    """A gait's frontier entries (sorted by Tc) and what follows from them."""

    gait: str
    entries: tuple[FrontierEntry, ...] = field(default_factory=tuple)

    def at(self, Tc: float) -> FrontierEntry | None:
        """The entry at cycle time ``Tc`` [s] (None if there is none)."""
        return next((e for e in self.entries if abs(e.Tc - Tc) < 1e-9), None)

    def max_D_at(self, Tc: float) -> float | None:
        """The longest feasible step at ``Tc`` [m]."""
        e = self.at(Tc)
        return e.max_D_m if e is not None else None

    def max_D(self) -> float | None:
        """The longest feasible step at any Tc [m]."""
        ds = [e.max_D_m for e in self.entries if e.max_D_m is not None]
        return max(ds) if ds else None

    def top_speed(self) -> FrontierEntry | None:
        """The entry of the highest speed (ties: the longer step)."""
        ok = [e for e in self.entries if e.max_D_m is not None]
        return max(ok, key=lambda e: (round(e.speed_mps or 0.0, 12), e.max_D_m)) if ok else None

    def monotonicity_failures(self) -> list[dict[str, float]]:
        """Every entry's monotonicity failures, with its Tc."""
        return [{"Tc": e.Tc, **f} for e in self.entries for f in e.monotonicity_failures()]

    def uncertain(self, resolution_m: float) -> list[dict[str, float]]:
        """The entries whose seeds' steps spread more than ``resolution_m`` [m], or where a seed found none.

        Each as ``{"Tc", "spread_m", "missed_seeds"}``.
        """
        out = []
        for e in self.entries:
            spread, missed = e.restart_spread_m(), e.missed_seeds()
            if (spread is not None and spread > resolution_m + 1e-9) or missed:
                out.append({"Tc": e.Tc, "spread_m": spread if spread is not None else 0.0, "missed_seeds": missed})
        return out

    def gaps(self) -> list[dict[str, Any]]:
        """The entries with a gap note (:mod:`heubr_gait.envelope.continuation`): ``{"Tc", "gap"}``."""
        return [{"Tc": e.Tc, "gap": e.gap} for e in self.entries if e.gap]
