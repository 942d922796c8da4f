"""Compiled inner loops (numba): the per-sample work that numpy can only do as many small array calls.

Each module holds one kernel and is called by the module that owns the concept:

- :mod:`heubr_gait.compiled.split_qp`: the force split's QP, one primal-dual active set per sample
  (called by :mod:`heubr_gait.dynamics.force_split`), warm-started from the previous sample's working set;
- :mod:`heubr_gait.compiled.stretch`: the split's per-sample arrays gathered from the motion's terms in one
  pass (called by :mod:`heubr_gait.dynamics.inverse`);
- :mod:`heubr_gait.compiled.planar`: sagittal forward kinematics, contact Jacobians and COM per sample
  (called by :mod:`heubr_gait.robots.planar_kinematics`);
- :mod:`heubr_gait.compiled.ppoly`: building the C2 pieces and locating and evaluating piecewise cubics
  (called by :mod:`heubr_gait.planning.splines`);
- :mod:`heubr_gait.compiled.plan_eval`: the planned cycle's joint state and contact points, and the feet at
  lift-off and mid-swing that the swing starts from (called by :mod:`heubr_gait.planning.batch`);
- :mod:`heubr_gait.compiled.check_grid`: the planner's reach and ground check, its positions evaluated and
  checked instant by instant (called by :mod:`heubr_gait.planning.check`);
- :mod:`heubr_gait.compiled.foot` and :mod:`~heubr_gait.compiled.leg_ik`: the feet's and the legs' geometry
  both planner kernels inline;
- :mod:`heubr_gait.compiled.contact_timing`: each contact's time since touchdown and until lift-off
  (called by :mod:`heubr_gait.planning.contacts`);
- :mod:`heubr_gait.compiled.linalg`: the small dense solvers the kernels share.

Why: the profile of a 1 kHz cycle (``docs/dynamics.md``) was dominated by numpy's fixed cost per call on
arrays of a few elements (a batched active set of 8 unknowns issues dozens of calls per iteration); a
loop compiled once does the same arithmetic without it. The kernels compute what the numpy code they
replaced computed, by the same algorithm (tested against Pinocchio, scipy, proxsuite and the numpy
versions' invariants in ``tests/``); results agree to rounding, not bit for bit (different summation order).

Compiled code is cached on disk (numba's ``cache=True`` through :func:`heubr_gait.compiled.cache.njit`, in
the folder :data:`heubr_gait.compiled.cache.CACHE` chose, which falls back to a temporary folder or to no
cache rather than fail), so only the first run on a machine pays the compilation
(:func:`cold_start_message` says so).
"""

from __future__ import annotations

import pickle
from typing import Any

from heubr_gait.compiled.cache import CACHE, CachePlan, njit

__all__ = ["CACHE", "CachePlan", "cold_start_message", "njit"]

COLD_START_S = 25
"""The compilation time :func:`cold_start_message` announces [s] (``docs/performance.md`` has measured ones)."""


def _every_run_kernels() -> tuple[Any, ...]:
    """The kernels every planning + dynamics run compiles first."""
    from heubr_gait.compiled.check_grid import check_grid
    from heubr_gait.compiled.plan_eval import evaluate_plan, stance_heel, swing_heel_to_tip_z
    from heubr_gait.compiled.planar import planar_points
    from heubr_gait.compiled.ppoly import c2_spline, ppoly_values
    from heubr_gait.compiled.split_qp import split_qp
    from heubr_gait.compiled.stretch import gather_stretch

    return (
        check_grid,
        evaluate_plan,
        stance_heel,
        swing_heel_to_tip_z,
        planar_points,
        c2_spline,
        ppoly_values,
        split_qp,
        gather_stretch,
    )


def _is_cached(kernel: Any) -> bool:
    """Whether numba's cache holds a compiled version of ``kernel`` for its current source."""
    try:
        return bool(kernel._cache._cache_file._load_index())
    except (AttributeError, OSError, EOFError, ValueError, pickle.UnpicklingError):  # no cache, or a broken index
        return False


def cold_start_message() -> str | None:
    """One line saying that this run compiles the kernels first, or ``None`` when they are all cached."""
    if CACHE.folder is None:
        return f"compiling numerical kernels, about {COLD_START_S} s (no writable cache: every run compiles them)"
    if all(_is_cached(k) for k in _every_run_kernels()):
        return None
    return f"compiling numerical kernels once, about {COLD_START_S} s; later runs reuse them"
