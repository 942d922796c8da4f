"""Compiled inner loops (numba): the per-sample work that numpy can only do as many small array calls.

Each module holds one kernel and is called by the module that owns the concept:

- :mod:`~heubr_gait.compiled.split_qp`: the force split's warm-started active set per sample
  (:mod:`heubr_gait.dynamics.force_split`); ``stretch``: its per-sample arrays (:mod:`heubr_gait.dynamics.inverse`);
- :mod:`~heubr_gait.compiled.planar`: sagittal kinematics, contact Jacobians, COM (:mod:`heubr_gait.robots`);
- :mod:`~heubr_gait.compiled.ppoly`: piecewise cubics built and evaluated (:mod:`heubr_gait.planning.splines`);
- ``plan_eval``, ``check_grid``: the planned joint state and contact points, and the reach and ground check, on
  the shared foot and leg helpers of ``foot`` and ``leg_ik``; ``contact_timing``: each contact's time since
  touchdown and until lift-off (:mod:`heubr_gait.planning`); ``linalg``: the small dense solvers.

Kernels are cached on disk (:data:`heubr_gait.compiled.cache.CACHE`): only a machine's first run compiles them.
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
