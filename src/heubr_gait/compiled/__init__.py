"""Compiled inner loops (numba): the per-sample work that numpy can only do as many small array calls.

Each module holds one kernel and is called by the module that owns the concept:

- :mod:`~heubr_gait.compiled.split_qp`: the force split's warm-started active set per sample
  (:mod:`heubr_gait.dynamics.force_split`); ``stretch``: its per-sample arrays (:mod:`heubr_gait.dynamics.inverse`);
- :mod:`~heubr_gait.compiled.planar`: sagittal kinematics, contact Jacobians, COM (:mod:`heubr_gait.robots`);
- :mod:`~heubr_gait.compiled.ppoly`: piecewise cubics built and evaluated (:mod:`heubr_gait.planning.splines`);
- ``plan_eval``, ``check_grid``: the planned joint state and contact points, and the reach and ground check, on
  the shared foot and leg helpers of ``foot`` and ``leg_ik``; ``contact_timing``: each contact's time since
  touchdown and until lift-off (:mod:`heubr_gait.planning`); ``linalg``: the small dense solvers.

Kernels are cached on disk (:data:`heubr_gait.compiled.cache.CACHE`): only a machine's first run compiles them,
before its work and with a line per kernel (:func:`heubr_gait.compiled.warmup.compile_kernels`).
"""

from __future__ import annotations

from collections.abc import Callable

from heubr_gait.compiled.cache import CACHE, CachePlan, njit

__all__ = ["CACHE", "CachePlan", "cold_start_message", "compile_kernels", "njit"]

COLD_START_S = 15
"""The compilation time :func:`cold_start_message` announces [s] (``docs/performance.md`` has measured ones)."""


def cold_start_message() -> str | None:
    """One line saying that this run compiles the kernels first, or ``None`` when they are all cached."""
    # at call time: keeps compiled.warmup out of the start-up of import heubr_gait
    from heubr_gait.compiled.warmup import to_compile

    if CACHE.folder is None:
        return f"compiling numerical kernels, about {COLD_START_S} s (no writable cache: every run compiles them)"
    if not to_compile():
        return None
    return f"compiling numerical kernels once, about {COLD_START_S} s; later runs reuse them"


def compile_kernels(say: Callable[[str], None]) -> int:
    """Compile the kernels a run uses that the cache lacks, a line per kernel (:mod:`heubr_gait.compiled.warmup`).

    When any is missing, the first line is :func:`cold_start_message`; with all cached nothing is said. Returns
    how many were compiled.
    """
    # at call time: keeps compiled.warmup out of the start-up of import heubr_gait
    from heubr_gait.compiled.warmup import compile_kernels as compile_all

    note = cold_start_message()
    if note is None:
        return 0
    say(note)
    return compile_all(say)
