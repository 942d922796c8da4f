"""Sensitivity of the frontier to the limits we assumed.

HEUBR_1's limits are our assumptions (``docs/model.md``), and so are the toe's of every reduced robot, the
least ZMP margin and the friction coefficient. :func:`sensitivity_frontier` re-runs a gait's frontier with one
limit scaled (:func:`heubr_gait.limits.scaled_limits`: both joints of a kind, the range about its
middle) at the cycle times of :func:`sensitivity_tcs`, starting from the base frontier. An entry is searched
again only when the scaled limit can change it (``reused`` says why not, ``reason`` why):

- a **tighter** limit: if the base frontier point still holds at 1 ms, the entry is unchanged (exact: the
  feasible set only shrinks); else the entry is searched again with D at most the base step, and the base
  entry's step beyond taken as infeasible (a tighter limit cannot raise the frontier);
- a **looser** limit: the entry is searched again, the base point a known feasible candidate, when the scaled
  limit is active at the base frontier point (usage at least ``ACTIVE_USAGE`` at 1 ms) or among those the best
  candidate one resolution beyond violates, and unchanged otherwise (a pruning heuristic, ``docs/envelope.md``).

The re-searches have no restarts and no continuation sweeps.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from dataclasses import replace

import numpy as np

from heubr_gait.envelope.continuation import point_starts
from heubr_gait.envelope.evaluation import evaluate
from heubr_gait.envelope.frontier import FrontierEntry, FrontierSearch, known_point, search_and_certify
from heubr_gait.envelope.point import PointResult
from heubr_gait.envelope.space import SearchSpace
from heubr_gait.limits import is_tighter, limit_group, scaled_limits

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

    How an entry is reused or searched again: the module docstring. A re-search is one seed's entry search
    (the lighter ``again`` effort) from the base point and its neighbours' points.
    """
    robot, settings = search.robot, search.settings
    scaled = scaled_limits(search.limits, limit, scale)
    group = set(limit_group(limit))
    tighter = is_tighter(limit, scale)
    rescaled = dataclasses.replace(search, limits=scaled)
    ordered = sorted(base, key=lambda e: e.Tc)
    out = []
    for i, e in enumerate(ordered):
        if not any(abs(e.Tc - t) < 1e-9 for t in Tcs):
            continue
        around = [ordered[j] for j in (i - 1, i + 1) if 0 <= j < len(ordered)]
        starts = [s for n in [e, *around] for s in point_starts(n, e.Tc)]
        seeds = [search.bracket.seed + 900]
        if tighter:
            if e.point is None or e.point.u is None:
                out.append(_reused(e, "nothing feasible under the base limits; a tighter limit frees nothing"))
                continue
            space = SearchSpace(gait, e.point.D, e.Tc, settings, robot)
            params = e.point.params if e.point.params is not None else space.params(np.asarray(e.point.u))
            ev = evaluate(gait, params, scaled, settings.confirm_dt, robot, settings.force_split)
            if ev.feasible:
                out.append(_reused(e, "the base frontier point holds the tighter limit at 1 ms", ev.check))
                continue
            why = f"the base frontier point fails the tighter limit at 1 ms ({ev.binding})"
            entry = search_and_certify(
                rescaled, gait, e.Tc, starts, seeds, search.bracket.again, known_beyond=e.beyond,
                D_top=e.max_D_m, stage="sensitivity",
            )  # fmt: skip
        else:
            stop = set(e.active) | (set(e.beyond.violated) if e.beyond is not None else set())
            if e.point is None and e.beyond is not None:
                stop |= {e.beyond.binding or ""}
            if e.at_search_bound or not group & stop:
                out.append(_reused(e, "the looser limit is neither active at the frontier point nor what the best "
                                      "candidate beyond it violates"))  # fmt: skip
                continue
            hit = ", ".join(sorted(group & stop))
            why = f"the looser limit is active at the frontier point or violated beyond it ({hit})"
            known = [known_point(gait, e.Tc, e.point.D, e.point.u, e.point.params)] if e.point and e.point.u else []
            entry = search_and_certify(
                rescaled, gait, e.Tc, starts, seeds, search.bracket.again, known, stage="sensitivity"
            )
        out.append(dataclasses.replace(entry, reason=why, refined=e.refined, origin=e.origin))
    return out


def _reused(e: FrontierEntry, why: str, check: object = None) -> FrontierEntry:
    point = e.point
    if point is not None and check is not None:
        point = replace(
            point,
            peak_load=check.peak_load,  # type: ignore[attr-defined]
            usage=dict(check.worst(4)),  # type: ignore[attr-defined]
            min_zmp_margin_m=check.min_zmp_margin_m,  # type: ignore[attr-defined]
        )
    assert point is None or isinstance(point, PointResult)
    return dataclasses.replace(e, point=point, searches=(), probes=(), reused=why, reason="", restarts={}, slices=(),
                               history=(), gap="", n_evaluations=0)  # fmt: skip
