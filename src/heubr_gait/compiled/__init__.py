"""Compiled inner loops (numba): the per-sample work that numpy can only do as many small array calls.

Each module holds one kernel and is called by the module that owns the concept:

- :mod:`heubr_gait.compiled.split_qp`: the force split's QP, one primal-dual active set per sample
  (called by :mod:`heubr_gait.force_split`), warm-started from the previous sample's working set;
- :mod:`heubr_gait.compiled.stretch`: the split's per-sample arrays gathered from the motion's terms in one
  pass (called by :mod:`heubr_gait.dynamics`);
- :mod:`heubr_gait.compiled.planar`: sagittal forward kinematics, contact Jacobians and COM per sample
  (called by :mod:`heubr_gait.planar_kinematics`);
- :mod:`heubr_gait.compiled.ppoly`: building the C2 pieces and locating and evaluating piecewise cubics
  (called by :mod:`heubr_gait.splines`);
- :mod:`heubr_gait.compiled.check_grid`: the planner's reach and ground check, its positions evaluated and
  checked instant by instant (called by :mod:`heubr_gait.planning_check`; bit-identical to the numpy check
  where numba's ``cos``/``sin``/``hypot`` are numpy's, as on the machines tested);
- :mod:`heubr_gait.compiled.contact_timing`: each contact's time since touchdown and until lift-off
  (called by :mod:`heubr_gait.contacts`);
- :mod:`heubr_gait.compiled.linalg`: the small dense solvers the kernels share.

Why: the profile of a 1 kHz cycle (``docs/dynamics.md``) was dominated by numpy's fixed cost per call on
arrays of a few elements (a batched active set of 8 unknowns issues dozens of calls per iteration); a
loop compiled once does the same arithmetic without it. The kernels compute what the numpy code they
replaced computed, by the same algorithm (tested against Pinocchio, scipy, proxsuite and the numpy
versions' invariants in ``tests/``); results agree to rounding, not bit for bit (different summation order).

Compiled code is cached on disk (numba's ``cache=True``, beside the sources or in numba's user cache), so
only the first run on a machine pays the compilation (a few seconds).
"""
