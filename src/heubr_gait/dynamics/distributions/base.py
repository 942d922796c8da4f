"""The interface every force distribution implements, and the split they share.

A *stretch* is a run of samples with the same contact points on the ground;
a force distribution splits each of its samples' ground reaction between
those points. Every method solves the same QP (:mod:`heubr_gait.dynamics.force_split`:
the driving torques' sum of squares, the base rows exact, ``f_z >= 0``, the
friction cone); a method differs only in the upper bounds it puts on the
normal forces (:meth:`ForceDistribution.normal_force_bounds`).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass

import numpy as np

from heubr_gait.dynamics.force_split import (
    QPSolver,
    batched_kkt,
    batched_qp,
    outside_every_cone,
    range_space_qp,
    split_forces,
)


@dataclass(frozen=True)
class Stretch:
    """Samples with the same number ``n`` of contact points on the ground, as the split QP needs them.

    The points may differ from sample to sample: each sample's columns are its own points, in CONTACT_NAMES
    order.

    Attributes:
        base_jacobian_t: (K, 3, 2n) base rows of sum J_c^T (n contacts on the ground).
        base_rhs: (K, 3) base rows of ``M a + h`` [N, N, N m].
        joint_jacobian_t: (K, n_driving, 2n) driving joints' rows of sum J_c^T.
        joint_rhs: (K, n_driving) driving joints' rows of ``M a + h`` [N m].
        friction: Coulomb coefficient.
        since_on: (K, n) time since each contact touched down [s] (inf: long ago).
        until_off: (K, n) time until each contact lifts off [s] (inf: not soon).
        weight_n: the robot's weight ``m g`` [N].
    """

    base_jacobian_t: np.ndarray
    base_rhs: np.ndarray
    joint_jacobian_t: np.ndarray
    joint_rhs: np.ndarray
    friction: float
    since_on: np.ndarray
    until_off: np.ndarray
    weight_n: float

    @property
    def n_samples(self) -> int:
        """K."""
        return int(self.base_rhs.shape[0])


class ForceDistribution(ABC):
    """A way to split the ground reaction: a name, a description for reports, and the split of a stretch."""

    name: str = ""
    needs_contact_timing: bool = False
    """True if :meth:`normal_force_bounds` reads ``since_on`` / ``until_off``."""

    @property
    @abstractmethod
    def description(self) -> str:
        """What the method does, in one line (reports name it)."""

    @abstractmethod
    def normal_force_bounds(self, stretch: Stretch) -> np.ndarray | None:
        """(K, n) upper bounds of the normal forces [N], or None for no bound."""

    def normal_force_weights(self, stretch: Stretch) -> np.ndarray | None:
        """(K, n) extra relative weights on the normal forces' squares in the cost, or None (the default)."""
        return None

    def split(self, stretch: Stretch) -> tuple[np.ndarray, np.ndarray]:
        """(K, 2n) forces [N] (x, z per contact) and (K,) True where the split satisfies every constraint.

        The batched range-space active set (:func:`~heubr_gait.dynamics.force_split.range_space_qp`) solves almost
        every sample; what it leaves (a singular system, no convergence) goes to the full KKT systems
        (:func:`~heubr_gait.dynamics.force_split.batched_kkt`,
        :func:`~heubr_gait.dynamics.force_split.batched_qp`), and what
        those leave one by one to proxsuite, which decides whether a valid split exists. A sample whose base
        wrench lies outside every combination of the friction cones
        (:func:`~heubr_gait.dynamics.force_split.outside_every_cone`,
        a certificate) skips the KKT fallbacks, which cannot solve it. A sample without a split is flagged,
        never forced.
        """
        s = stretch
        A, b, Jd, bd, mu = s.base_jacobian_t, s.base_rhs, s.joint_jacobian_t, s.joint_rhs, s.friction
        bounds = self.normal_force_bounds(s)
        weights = self.normal_force_weights(s)
        f, ok = range_space_qp(A, b, Jd, bd, mu, bounds, weights)
        redo = np.flatnonzero(~ok)
        hopeless = np.zeros(len(ok), dtype=bool)  # proven to have no split: straight to split_forces' answer
        if redo.size:
            hopeless[redo] = outside_every_cone(A[redo], b[redo], mu)
            redo = redo[~hopeless[redo]]
        if redo.size:  # rare: the full KKT systems (LU), then proxsuite
            f[redo], ok[redo] = batched_kkt(
                A[redo],
                b[redo],
                Jd[redo],
                bd[redo],
                mu,
                None if bounds is None else bounds[redo],
                None if weights is None else weights[redo],
            )
            again = redo[~ok[redo]]
            if again.size:
                f[again], ok[again] = batched_qp(
                    A[again],
                    b[again],
                    Jd[again],
                    bd[again],
                    mu,
                    initial_forces=f[again],
                    fz_max=None if bounds is None else bounds[again],
                    fz_weight=None if weights is None else weights[again],
                )
        solver = QPSolver()
        for i in np.flatnonzero(~ok):
            one = split_forces(
                A[i],
                b[i],
                Jd[i],
                bd[i],
                mu,
                solver,
                None if bounds is None else bounds[i],
                None if weights is None else weights[i],
                no_split=bool(hopeless[i]),
            )
            f[i] = one.forces.reshape(-1)
            ok[i] = one.valid
        return f, ok
