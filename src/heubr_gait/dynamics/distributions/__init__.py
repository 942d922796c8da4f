"""Force distributions: how the ground reaction is split between the contact points on the ground.

One module per method, one interface (:class:`ForceDistribution`: a name, a
description, the split of a :class:`Stretch` of samples), one QP
(:mod:`heubr_gait.dynamics.force_split`):

- ``"min-torque"`` (:class:`MinTorque`): the driving torques' least sum of
  squares; a contact carries load until the instant it lifts off, so torques
  jump at contact events;
- ``"smooth"`` (:class:`SmoothTransfer`): the same QP with each normal force
  bounded by a ramp over a transition time, so load moves off a contact before
  it lifts and onto a new one after it lands.
"""

from __future__ import annotations

from typing import Any

from heubr_gait.dynamics.distributions.base import ForceDistribution, Stretch
from heubr_gait.dynamics.distributions.min_torque import MinTorque
from heubr_gait.dynamics.distributions.smooth import DEFAULT_TRANSITION_S, SmoothTransfer
from heubr_gait.exceptions import InvalidParameter

FORCE_DISTRIBUTIONS: dict[str, type[ForceDistribution]] = {"min-torque": MinTorque, "smooth": SmoothTransfer}
"""Every method by its name."""
DEFAULT_FORCE_DISTRIBUTION = "smooth"
"""The default method (``docs/dynamics.md`` says why)."""


def force_distribution(name: str | ForceDistribution = DEFAULT_FORCE_DISTRIBUTION, **options: Any) -> ForceDistribution:
    """The method ``name`` (options such as ``transition_s`` go to its constructor); an instance passes through.

    Raises:
        InvalidParameter: an unknown name (the message lists the known ones) or a bad option.
    """
    if isinstance(name, ForceDistribution):
        return name
    if not isinstance(name, str) or name not in FORCE_DISTRIBUTIONS:
        raise InvalidParameter("force_split", name, f"must be one of {sorted(FORCE_DISTRIBUTIONS)}")
    try:
        return FORCE_DISTRIBUTIONS[name](**options)
    except TypeError as e:
        raise InvalidParameter("force_split options", sorted(options), f"{name} takes none of these ({e})") from e


__all__ = [
    "DEFAULT_FORCE_DISTRIBUTION",
    "DEFAULT_TRANSITION_S",
    "FORCE_DISTRIBUTIONS",
    "ForceDistribution",
    "MinTorque",
    "SmoothTransfer",
    "Stretch",
    "force_distribution",
]
