"""Sensitivity of the frontier to the limits we assumed.

HEUBR_1's limits are our assumptions (``docs/model.md``), and so are the toe's of every reduced robot, the
least ZMP margin and the friction coefficient. :func:`sensitivity_frontier` re-runs a gait's frontier with one
limit scaled (:func:`heubr_gait.analysis.limits.scaled_limits`: both joints of a kind, the range about its
middle) at the cycle times of :func:`sensitivity_tcs`, starting from the base frontier. An entry is searched
again only when the scaled limit can change it (``reused`` says why not, ``reason`` why):

- a **tighter** limit: if the base frontier point still holds at 1 ms, the entry is unchanged (exact: the
  feasible set only shrinks); else the bracket is searched again downwards, capped at the base entry's step
  beyond;
- a **looser** limit: the entry is searched again upwards when the scaled limit is among those the best
  candidate one resolution beyond violates, and unchanged otherwise (a pruning heuristic, ``docs/envelope.md``).

The re-searched brackets run without the monotonicity probe (its failures are counted on the base frontier).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence

import numpy as np

from heubr_gait.analysis.limits import is_tighter, limit_group, scaled_limits
from heubr_gait.envelope.evaluation import evaluate
from heubr_gait.envelope.frontier import EntryStart, FrontierEntry, FrontierSearch, frontier_entry
from heubr_gait.envelope.point import PointResult
from heubr_gait.envelope.space import SearchSpace

DEFAULT_SCALES: tuple[float, ...] = (0.5, 1.5)
"""The scales of each assumed limit."""


def sensitivity_tcs(base: Sequence[FrontierEntry], reference_Tc: float, full: bool = False) -> list[float]:
    """The cycle times [s] the sensitivity re-runs for one gait.

    Every base entry's if ``full``, else the reference cycle time, the base's top-speed entry and its two
    neighbours in Tc.
    """
    ts = sorted(e.Tc for e in base)
    if full or not ts:
        return ts
    ok = [e for e in base if e.max_D_m is not None]
    keep = {min(ts, key=lambda t: abs(t - reference_Tc))}
    if ok:
        top = max(ok, key=lambda e: (round(e.speed_mps or 0.0, 12), e.max_D_m))
        i = ts.index(top.Tc)
        keep |= {ts[j] for j in (i - 1, i, i + 1) if 0 <= j < len(ts)}
    return sorted(keep)


def sensitivity_frontier(
    search: FrontierSearch, gait: str, base: Sequence[FrontierEntry], Tcs: Sequence[float], limit: str, scale: float
) -> list[FrontierEntry]:
    """The frontier of ``gait`` at ``Tcs`` [s] with ``limit`` of ``search.limits`` scaled by ``scale``.

    How an entry is reused or searched again: the module docstring.
    """
    robot, settings = search.robot, search.settings
    scaled = scaled_limits(search.limits, limit, scale)
    group = set(limit_group(limit))
    tighter = is_tighter(limit, scale)
    bracket = dataclasses.replace(search.bracket, probe_m=0.0, refine_rounds=0)
    rescaled = dataclasses.replace(search, limits=scaled, bracket=bracket)
    out = []
    for e in base:
        if not any(abs(e.Tc - t) < 1e-9 for t in Tcs):
            continue
        warm = (tuple(e.point.u),) if e.point is not None and e.point.u is not None else ()
        start = e.max_D_m if e.max_D_m is not None else bracket.D_range_m[0]
        if tighter:
            if e.point is None or e.point.u is None:
                out.append(_reused(e, "nothing feasible under the base limits; a tighter limit frees nothing"))
                continue
            space = SearchSpace(gait, e.point.D, e.Tc, settings, robot)
            ev = evaluate(
                gait, space.params(np.asarray(e.point.u)), scaled, settings.confirm_dt, robot, settings.force_split
            )
            if ev.feasible:
                out.append(_reused(e, "the base frontier point holds the tighter limit at 1 ms", ev.check))
                continue
            why = f"the base frontier point fails the tighter limit at 1 ms ({ev.binding})"
            entry = frontier_entry(
                rescaled, gait, e.Tc, EntryStart(start, warm, e, known_infeasible=e.beyond, refined=e.refined)
            )
            out.append(dataclasses.replace(entry, reason=why))
        else:
            stop = e.beyond if e.beyond is not None else (e.searches[-1] if e.point is None and e.searches else None)
            if e.at_search_bound or stop is None or not group & set(stop.violated):
                out.append(_reused(e, "the looser limit is not what the best candidate beyond the frontier violates"))
                continue
            where = "one resolution beyond the frontier" if e.point is not None else "at the bottom of the range"
            hit = ", ".join(sorted(group & set(stop.violated)))
            why = f"the best candidate {where} violates the looser limit ({hit})"
            entry = frontier_entry(
                rescaled, gait, e.Tc, EntryStart(start, warm, e, known_feasible=e.point, refined=e.refined)
            )
            out.append(dataclasses.replace(entry, reason=why))
    return out


def _reused(e: FrontierEntry, why: str, check: object = None) -> FrontierEntry:
    point = e.point
    if point is not None and check is not None:
        from dataclasses import replace

        point = replace(
            point,
            peak_load=check.peak_load,  # type: ignore[attr-defined]
            usage=dict(check.worst(4)),  # type: ignore[attr-defined]
            min_zmp_margin_m=check.min_zmp_margin_m,  # type: ignore[attr-defined]
        )
    assert point is None or isinstance(point, PointResult)
    return FrontierEntry(e.gait, e.Tc, e.max_D_m, e.binding, e.at_search_bound, point, e.beyond, (), (), e.refined, why)
