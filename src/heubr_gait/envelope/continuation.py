"""A gait's frontier over the cycle times: first pass, continuation sweeps, the gap rule, the top speed.

:func:`gait_frontier`:

1. **first pass**: the cycle times (the run's, and each archived point's cycle time within their range) from
   the one nearest the reference cycle time outwards, each entry searched from the previous one's point (its
   step as it is and scaled by the ratio of the cycle times), the archived points near it and the gait's
   defaults, with the main seed and ``restarts`` other seeds (:func:`~heubr_gait.envelope.frontier.search_and_certify`);
2. **continuation**: sweeps along Tc, up and down in turn, each entry whose neighbours changed since it was
   searched searched again from both neighbours' points and its own (the lighter ``again`` effort, a new
   seed); a longer confirmed step replaces the entry. The sweeps stop when none improves an entry by more
   than the resolution (``sweeps`` at most);
3. **gap rule**: neighbouring entries whose steps differ by more than ``gap_ratio`` under the same binding
   limit: the shorter is searched again from both neighbours (the full effort, two new seeds); a gap that
   remains is noted on the entry (``gap``), with the limit on each side;
4. **top speed**: ``D / Tc`` maximised with ``Tc`` a decision variable between the neighbours of the fastest
   entry (:class:`~heubr_gait.envelope.maximise.StepProblem`), its best candidates confirmed at their cycle
   time rounded to 1 ms; the entry (``origin`` ``"top speed"``, ``refined``) is added when it is faster (within
   5 ms of an entry's cycle time, the candidates are that entry's and lengthen it when they can).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Sequence
from typing import Any

from heubr_gait.envelope.archive import ArchivedPoint, points_for
from heubr_gait.envelope.entry import FrontierSearch, Start, certify, confirmed_best
from heubr_gait.envelope.frontier import (
    FrontierEntry,
    active_limits,
    archive_start,
    known_point,
    search_and_certify,
)
from heubr_gait.envelope.maximise import StepProblem, maximise_step, seed_of
from heubr_gait.envelope.space import SearchSpace

TOP_SPEED_TC_DIGITS = 3
"""The top-speed search's cycle time is rounded to this many decimals (1 ms) before its confirmation."""


def walk_order(Tcs: Sequence[float], reference_Tc: float) -> list[tuple[float, float | None]]:
    """The cycle times in the order of the first pass, each with the one it starts from.

    The nearest to ``reference_Tc`` first (no neighbour), then the shorter ones downwards, then the
    longer ones upwards.
    """
    ts = sorted(set(Tcs))
    i0 = min(range(len(ts)), key=lambda i: (abs(ts[i] - reference_Tc), ts[i]))
    out: list[tuple[float, float | None]] = [(ts[i0], None)]
    out += [(ts[i], ts[i + 1]) for i in range(i0 - 1, -1, -1)]
    out += [(ts[i], ts[i - 1]) for i in range(i0 + 1, len(ts))]
    return out


def point_starts(e: FrontierEntry | None, Tc: float) -> list[Start]:
    """Warm starts from an entry's point at cycle time ``Tc`` [s]: its step as it is and scaled by ``Tc / e.Tc``."""
    if e is None or e.point is None or e.point.u is None:
        return []
    D = e.point.D
    return [(D, Tc, e.point.u), (round(D * Tc / e.Tc, 4), Tc, e.point.u)]


def merged(old: FrontierEntry, new: FrontierEntry) -> FrontierEntry:
    """The entry after another search: the longer of the two (its runs), the history and evaluations of both."""
    better = new if (new.max_D_m or 0.0) > (old.max_D_m or 0.0) + 1e-9 else old
    spent = old.n_evaluations + new.n_evaluations + sum(p.evaluations for p in (new if better is old else old).searches)
    return dataclasses.replace(
        better, history=old.history + new.history, n_evaluations=spent, restarts=old.restarts, origin=old.origin,
        refined=old.refined, slices=old.slices + new.slices, gap=old.gap,
    )  # fmt: skip


class _Walk:
    """The entries of one gait and how to search one of them again."""

    def __init__(self, search: FrontierSearch, gait: str, default_D: float, archive: Sequence[ArchivedPoint]) -> None:
        self.search, self.gait, self.default_D = search, gait, default_D
        self.archive = points_for(archive, search.robot_name, gait)
        self.entries: dict[float, FrontierEntry] = {}

    def neighbours(self, tc: float) -> list[float]:
        ts = sorted(self.entries)
        i = ts.index(tc)
        return [ts[j] for j in (i - 1, i + 1) if 0 <= j < len(ts)]

    def starts(self, tc: float, around: Sequence[float]) -> list[Start]:
        """Warm starts at ``tc``: the entries ``around`` it, its own point, the archive near it, the defaults."""
        out: list[Start] = []
        for t in around:
            out += point_starts(self.entries.get(t), tc)
        out += point_starts(self.entries.get(tc), tc)
        lo, hi = min([tc, *around]), max([tc, *around])
        out += [archive_start(self.gait, a, self.search) for a in self.archive if lo - 1e-9 <= a.Tc_s <= hi + 1e-9]
        space = SearchSpace(self.gait, self.default_D, tc, self.search.settings, self.search.robot)
        return [*out, (self.default_D, tc, tuple(space.default_point()))]

    def known(self, tc: float) -> list[Any]:
        """Feasible points to confirm again at ``tc``: the entry's own, the archived ones at that cycle time."""
        out = []
        e = self.entries.get(tc)
        if e is not None and e.point is not None and e.point.u is not None:
            out.append(known_point(self.gait, tc, e.point.D, e.point.u, e.point.params))
        for a in self.archive:
            if abs(a.Tc_s - tc) < 1e-9:
                out.append(known_point(self.gait, tc, a.D_m, archive_start(self.gait, a, self.search)[2], a.params))
        return out

    def again(self, tc: float, seeds: Sequence[int], stage: str, full: bool = False) -> float:
        """Search entry ``tc`` again from both neighbours; the gain of its step [m]."""
        b = self.search.bracket
        old = self.entries[tc]
        new = search_and_certify(
            self.search, self.gait, tc, self.starts(tc, self.neighbours(tc)), seeds,
            None if full else b.again, self.known(tc), stage=stage,
        )  # fmt: skip
        self.entries[tc] = merged(old, new)
        return (self.entries[tc].max_D_m or 0.0) - (old.max_D_m or 0.0)


def gait_frontier(
    search: FrontierSearch,
    gait: str,
    Tcs: Sequence[float],
    reference_Tc: float,
    start_D: float | None = None,
    archive: Sequence[ArchivedPoint] = (),
    on_stage: Callable[[str], None] | None = None,
) -> list[FrontierEntry]:
    """The frontier of one gait over ``Tcs`` [s] and the archived cycle times within them (module docstring).

    ``start_D``: the step of the first entry's default start [m] (default the gait's default step on the
    robot). Entries sorted by Tc.
    """
    b = search.bracket
    first = SearchSpace(gait, 1.0, reference_Tc, search.settings, search.robot)
    walk = _Walk(search, gait, start_D if start_D is not None else first._defaults.D, archive)
    grid = sorted(set(Tcs))
    extra = sorted({a.Tc_s for a in walk.archive if grid[0] <= a.Tc_s <= grid[-1]} - set(grid))
    seeds = [b.seed + k for k in range(1 + b.restarts)]
    for tc, nb in walk_order([*grid, *extra], reference_Tc):
        e = search_and_certify(search, gait, tc, walk.starts(tc, [nb] if nb is not None else []), seeds,
                               known=walk.known(tc))  # fmt: skip
        walk.entries[tc] = dataclasses.replace(e, origin="archive" if tc in extra else "grid")
    _sweeps(walk, b.sweeps, b.seed)
    _gap_rule(walk, b.gap_ratio, b.seed)
    if b.top_speed:
        _top_speed(walk, b.seed)
    return [walk.entries[t] for t in sorted(walk.entries)]


def _sweeps(walk: _Walk, n: int, seed: int) -> None:
    """Continuation sweeps (module docstring, 2)."""
    seen: dict[float, tuple[Any, ...] | None] = dict.fromkeys(walk.entries)
    res = walk.search.bracket.resolution_m
    for k in range(1, n + 1):
        gain = 0.0
        for tc in sorted(walk.entries, reverse=k % 2 == 0):
            key = tuple(walk.entries[t].max_D_m for t in walk.neighbours(tc))
            if seen[tc] == key:
                continue
            gain = max(gain, walk.again(tc, [seed + 100 * k], f"sweep {k}"))
            seen[tc] = tuple(walk.entries[t].max_D_m for t in walk.neighbours(tc))
        if gain <= res + 1e-9:
            return


def gap_pairs(entries: dict[float, FrontierEntry], ratio: float) -> list[tuple[float, float, bool]]:
    """Neighbouring cycle times whose steps differ by more than ``ratio`` of the longer.

    Each as ``(Tc1, Tc2, same binding)``.
    """
    ts = sorted(entries)
    out = []
    for t1, t2 in zip(ts, ts[1:], strict=False):
        d1, d2 = entries[t1].max_D_m, entries[t2].max_D_m
        if d1 is None or d2 is None or abs(d1 - d2) <= ratio * max(d1, d2) + 1e-12:
            continue
        out.append((t1, t2, entries[t1].binding == entries[t2].binding))
    return out


def _gap_rule(walk: _Walk, ratio: float, seed: int) -> None:
    """The 30 % gap rule (module docstring, 3)."""
    done: set[float] = set()
    for t1, t2, same in gap_pairs(walk.entries, ratio):
        shorter = t1 if (walk.entries[t1].max_D_m or 0.0) < (walk.entries[t2].max_D_m or 0.0) else t2
        if same and shorter not in done:
            done.add(shorter)
            walk.again(shorter, [seed + 500, seed + 501], "gap", full=True)
    for t1, t2, same in gap_pairs(walk.entries, ratio):
        a, b = walk.entries[t1], walk.entries[t2]
        what = "searched again from both neighbours, " if same else ""
        note = (f"{a.max_D_m:.2f} m at Tc {t1:g} s ({a.binding}) vs {b.max_D_m:.2f} m at Tc {t2:g} s ({b.binding}): "
                f"{what}still more than {100 * ratio:g} % apart")  # fmt: skip
        shorter = t1 if (a.max_D_m or 0.0) < (b.max_D_m or 0.0) else t2
        walk.entries[shorter] = dataclasses.replace(walk.entries[shorter], gap=note)


def _top_speed(walk: _Walk, seed: int) -> None:
    """The top-speed search with Tc a decision variable (module docstring, 4)."""
    s = walk.search
    ok = [e for e in walk.entries.values() if e.max_D_m is not None]
    if not ok:
        return
    top = max(ok, key=lambda e: (round(e.speed_mps or 0.0, 12), e.max_D_m))
    around = walk.neighbours(top.Tc)
    lo, hi = min([top.Tc, *around]), max([top.Tc, *around])
    if hi <= lo:
        return
    problem = StepProblem(walk.gait, s.bracket.D_range_m, (lo, hi), s.limits, s.settings, s.robot)
    starts = [st for t in [top.Tc, *around] for st in point_starts(walk.entries[t], walk.entries[t].Tc)[:1]]
    hold = maximise_step(problem, starts, s.bracket.optimum, seed_of(walk.gait, top.Tc, seed, "top speed"))
    if not hold:
        return
    tc = round(hold[0].Tc, TOP_SPEED_TC_DIGITS)
    near = [t for t in walk.entries if abs(tc - t) < 5e-3]
    if near:  # the fastest cycle time is an entry's: its candidates are that entry's, confirmed there
        tc = near[0]
    cands = [(c.D, tc, c.u) for c in hold if abs(c.Tc - hold[0].Tc) < 5e-3]
    old = walk.entries.get(tc)
    point, runs = confirmed_best(s, walk.gait, tc, cands, walk.known(tc) if old is not None else ())
    best = old.max_D_m if old is not None and old.max_D_m is not None else (top.speed_mps or 0.0) * tc
    if point is None or point.D <= best + 1e-9:
        return
    cert = certify(s, walk.gait, tc, point, runs)
    new = FrontierEntry(
        walk.gait, tc, cert.max_D_m, cert.binding, cert.at_search_bound, cert.point, cert.beyond, cert.runs,
        refined=old is None, origin="top speed", active=active_limits(cert.point), n_evaluations=len(problem.seen),
        history=({"stage": "top speed", "seeds": [seed], "max_D_m": cert.max_D_m},),
    )  # fmt: skip
    walk.entries[tc] = new if old is None else merged(old, new)
