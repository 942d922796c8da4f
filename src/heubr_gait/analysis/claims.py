"""The paper's comparisons (abstract, section IV, conclusion) as structured, checkable claims.

Windows: ``"double_support"``, the samples of ``[0, Td)``, the phase the paper analyses (the headline);
``"cycle"``, the whole cycle ``[0, Tc)``; ``"rear_stance"``, the samples where the rear (right) foot is on
the ground; ``"divergence"`` (B vs C), from the first sample where the two gaits' rear-foot contact modes
differ (the rear heel-off) to the rear lift-off. A claim compares a figure of two cases, the peak or the RMS
of |angle| [rad], |velocity| [rad/s] or |torque| [N m] of a joint kind, or a support area [m s] or width [m],
by its relative difference ``(subject - reference) / reference``, sized by :func:`size_class` (a tie within
:data:`TIE_TOLERANCE`, "much" from :data:`MUCH_THRESHOLD`); or asks for the same angles, a smoother rear
ankle or stability. A rear-leg claim over a window that holds the rear leg's swing is not applicable
(``holds`` None); a verdict that follows from the setup names its reason in ``by_construction``.
The definitions in full: ``docs/comparison.md``.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from heubr_gait.analysis.cases import PAPER_CASES, step_words
from heubr_gait.analysis.comparison import JOINT_SLICE, CaseResult
from heubr_gait.exceptions import HeubrGaitError
from heubr_gait.gaits import PAPER_COMPARISON, Gait
from heubr_gait.gaits import gait as gait_named
from heubr_gait.inputs.validation import ENVELOPE_D_RANGE, ENVELOPE_TC_RANGE
from heubr_gait.io.reading import read_input_file
from heubr_gait.planning.contacts import modes_at
from heubr_gait.robots.params import JOINT_NAMES

WINDOWS: tuple[str, str] = ("double_support", "cycle")
"""The windows of every case's claims: the headline (double support) first."""
REAR_WINDOWS: tuple[str, str] = ("rear_stance", "divergence")
"""The further windows of the B vs C claims: the rear leg's stance, and where the two motions differ."""
SAME_TOLERANCE = 0.20
""""Much same": every compared peak within 20 % of the reference's."""
TIE_TOLERANCE = 0.01
"""A relative difference of at most 1 % is a tie: "smaller" and "larger" then do not hold (the two gaits often
share a peak exactly, e.g. B and C before the rear heel lifts, where their motions are the same)."""
MUCH_THRESHOLD = 0.10
"""A relative difference of at least 10 % is "much"; between the tie and this it is "marginal". A claim that
says "much smaller" or "much larger" holds only at size "much"."""
UNITS = {"angle": "rad", "velocity": "rad/s", "torque": "N m", "support_area": "m s", "support_width": "m"}
_WORDS = {"angle": "joint angle", "velocity": "angular velocity", "torque": "torque"}
_KINDS = ("ankle", "knee", "hip")
_PEAK_CHECKS = (
    ("angle", "ankle"), ("angle", "knee"), ("velocity", "ankle"), ("velocity", "knee"), ("torque", "knee"),
    ("torque", "ankle"), ("angle", "hip"), ("velocity", "hip"), ("torque", "hip"),
)  # fmt: skip
_SWING_REASON = "the rear leg swings after Td; a rear-leg claim is evaluated over its stance (window rear_stance)"


@dataclass(frozen=True)
class Claim:
    """One of the paper's comparisons, evaluated with our numbers (the ``claims[]`` entry of report.json).

    Attributes:
        claim: the comparison in words.
        holds: True, False, ``"ambiguous"`` (smoothness measures that disagree), or None (not applicable).
        evidence: the numbers, in words.
        subject: the case the claim is about.
        reference: the case it is compared with (None for stability).
        joint: ``"ankle"``, ``"knee"``, ``"hip"``, ``"rear_knee"``, ``"rear_ankle"`` or ``"all"``.
        quantity: ``angle``, ``velocity``, ``torque``, ``smoothness``, ``stability``, ``same_angles``,
            ``support_area``, ``support_width``, ``step`` or ``speed``.
        expected: ``"smaller"``, ``"larger"``, ``"same"`` or ``"stable"``.
        window: ``"double_support"``, ``"cycle"``, ``"rear_stance"`` or ``"divergence"``.
        relative_difference: ``(subject - reference) / reference`` of the compared figure (None for stability).
        robustness: ``{"sets": N, "holds_fraction": f}`` over admissible parameter sets, or None.
        measures: per-measure (smoothness) or per-joint (same angles) figures, or None.
        by_force_distribution: ``{method: {"holds": ..., "relative_difference": ...}}`` under every force
            split (:mod:`heubr_gait.dynamics.distributions`), or None.
        statistic: ``"peak"`` (max over the window) or ``"rms"`` (root mean square over the window).
        size: :func:`size_class` of ``relative_difference`` (``"much"``, ``"marginal"``, ``"tie"``), or None
            when there is none; the same thresholds for every quantity.
        expected_size: ``"much"`` where the paper says "much smaller/larger" (then only that size holds).
        by_construction: why the verdict follows from the setup, or None.
        applicable: False where the window makes no sense for the claim (then ``holds`` is None).
    """

    claim: str
    holds: bool | str | None
    evidence: str
    subject: str
    reference: str | None
    joint: str
    quantity: str
    expected: str
    window: str
    relative_difference: float | None
    robustness: dict[str, Any] | None = None
    measures: dict[str, Any] | None = None
    by_force_distribution: dict[str, Any] | None = None
    statistic: str = "peak"
    size: str | None = None
    expected_size: str | None = None
    by_construction: str | None = None
    applicable: bool = True

    @property
    def key(self) -> tuple[str, str | None, str, str, str, str]:
        """What identifies the comparison across parameter sets."""
        return (self.subject, self.reference, self.joint, self.quantity, self.window, self.statistic)

    def with_robustness(self, sets: int, holds_fraction: float) -> Claim:
        """A copy with its robustness attached."""
        return replace(self, robustness={"sets": int(sets), "holds_fraction": float(holds_fraction)})

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form (None fields kept, so every claim has the same keys)."""
        return asdict(self)


def size_class(rel: float) -> str:
    """``"tie"`` (|rel| <= :data:`TIE_TOLERANCE`), ``"marginal"`` (below :data:`MUCH_THRESHOLD`) or ``"much"``."""
    a = abs(rel)
    return "tie" if a <= TIE_TOLERANCE else ("marginal" if a < MUCH_THRESHOLD else "much")


def verdict(rel: float, expected: str, expected_size: str | None = None) -> bool:
    """Whether a relative difference ``rel`` holds as ``"smaller"``/``"larger"`` (and "much", if asked)."""
    size = size_class(rel)
    right_way = rel < 0 if expected == "smaller" else rel > 0
    return bool(right_way and size != "tie" and (expected_size != "much" or size == "much"))


def rear_modes(result: CaseResult) -> np.ndarray:
    """(N,) str: the rear (right) foot's contact mode at each sample (:func:`heubr_gait.planning.contacts.modes_at`)."""
    return np.asarray(modes_at(result.case.gait, result.case.params, result.cycle.t)["right"])


def divergence_mask(subject: CaseResult, reference: CaseResult) -> np.ndarray | None:
    """(N,) bool: from the first sample where the rear-foot modes differ to the subject's rear lift-off.

    None when the two cases are not sampled alike (then the window makes no sense); all False when their
    rear-foot modes never differ.
    """
    if len(subject.cycle.t) != len(reference.cycle.t) or not np.array_equal(subject.cycle.t, reference.cycle.t):
        return None
    ms, mr = rear_modes(subject), rear_modes(reference)
    mask = np.zeros(len(ms), dtype=bool)
    differ = np.flatnonzero(ms != mr)
    if differ.size:
        k0 = int(differ[0])
        swing = np.flatnonzero(ms[k0:] == "swing")
        mask[k0 : k0 + int(swing[0]) if swing.size else len(ms)] = True
    return mask


def window_mask(result: CaseResult, window: str, other: CaseResult | None = None) -> np.ndarray:
    """(N,) bool: the samples of ``window`` (``"divergence"`` needs the ``other`` case it is against)."""
    if window == "double_support":
        return np.asarray(result.cycle.phase) == "DS"
    if window == "cycle":
        return np.ones(len(result.cycle.t), dtype=bool)
    if window == "rear_stance":
        return rear_modes(result) != "swing"
    if window == "divergence" and other is not None:
        mask = divergence_mask(result, other)
        if mask is not None:
            return mask
        raise ValueError("the divergence window needs two cases sampled alike")
    raise ValueError(f"unknown window {window!r} (or 'divergence' without the other case); "
                     f"valid: {[*WINDOWS, *REAR_WINDOWS]}")  # fmt: skip


def _series(result: CaseResult, quantity: str, joint: str) -> np.ndarray:
    i = JOINT_NAMES.index(joint)
    if quantity == "angle":
        return result.cycle.q[:, JOINT_SLICE][:, i]
    if quantity == "velocity":
        return result.cycle.v[:, JOINT_SLICE][:, i]
    return result.dynamics.tau[:, i]


def joints_of(kind: str) -> tuple[str, ...]:
    """URDF joints of a claim's joint field: ``knee`` both legs, ``rear_knee`` the right leg."""
    if kind.startswith("rear_"):
        return (f"right_{kind[5:]}_joint",)
    return (f"left_{kind}_joint", f"right_{kind}_joint")


def peak(result: CaseResult, quantity: str, kind: str, window: str) -> float:
    """Peak |quantity| of the joints of ``kind`` over ``window`` [rad, rad/s or N m]."""
    return max(_joint_peak(result, quantity, j, window) for j in joints_of(kind))


def figure_of(result: CaseResult, quantity: str, kind: str, mask: np.ndarray, statistic: str) -> tuple[float, float]:
    """(figure, t [s]): the peak |quantity| (and when) or the largest RMS over the joints of ``kind`` in ``mask``.

    The time is NaN for the RMS.
    """
    best, at = -1.0, math.nan
    t = result.cycle.t[mask]
    for j in joints_of(kind):
        x = np.abs(_series(result, quantity, j)[mask])
        if statistic == "peak":
            k = int(np.argmax(x))
            value, when = float(x[k]), float(t[k])
        else:
            value, when = float(np.sqrt(np.mean(x**2))), math.nan
        if value > best:
            best, at = value, when
    return best, at


def roughness_measures(result: CaseResult, joint: str, window: str, mask: np.ndarray | None = None) -> dict[str, float]:
    """Roughness of a joint's angular velocity over ``window`` (or the samples of ``mask``); smaller is smoother.

    ``total_variation`` ``sum |v[k+1] - v[k]|`` [rad/s]; ``peak_acceleration``
    ``max |a|`` [rad/s^2]; ``largest_step`` ``max |v[k+1] - v[k]|`` [rad/s] (one
    sample); ``integrated_squared_jerk`` ``sum j^2 dt`` with ``j = (a[k+1] - a[k]) / dt``
    [rad^2/s^5] (a jump of the acceleration counts as ``(jump)^2 / dt``, so this
    measure depends on the sampling step).
    """
    mask = window_mask(result, window) if mask is None else mask
    i = 3 + JOINT_NAMES.index(joint)
    v, a = result.cycle.v[mask, i], result.cycle.a[mask, i]
    dt = float(result.cycle.t[1] - result.cycle.t[0])
    dv = np.abs(np.diff(v))
    jerk = np.diff(a) / dt
    return {
        "total_variation": float(dv.sum()),
        "peak_acceleration": float(np.max(np.abs(a))),
        "largest_step": float(dv.max()),
        "integrated_squared_jerk": float(np.sum(jerk**2) * dt),
    }


def _rel(subject: float, reference: float) -> float:
    return (subject - reference) / reference if reference != 0 else math.copysign(math.inf, subject - reference)


def _not_applicable(text: str, subject: str, reference: str, joint: str, quantity: str, expected: str,
                    window: str, reason: str, statistic: str = "peak") -> Claim:  # fmt: skip
    return Claim(text, None, f"not applicable: {reason}", subject, reference, joint, quantity, expected, window,
                 None, statistic=statistic, applicable=False)  # fmt: skip


def _flat_footed(g: Gait) -> bool:
    """Both feet stay flat in double support (gait A): neither the front heel nor the rear heel turns."""
    return not g.heel_strike and not g.rear_rolls


def _differ_in_toe_only(a: Gait, b: Gait) -> bool:
    """The same heel strike and heel off, the toe locked in one and driven in the other (B and C).

    Their motions agree until they diverge (:func:`_divergence_start`).
    """
    return a.front_modes == b.front_modes and a.rear_rolls and b.rear_rolls and a.toe_locked != b.toe_locked


def _limit_reason(
    subject: CaseResult, reference: CaseResult, quantity: str, kind: str, mask_r: np.ndarray
) -> str | None:
    """Why a gait-A reference's figure follows from the setup: it leaves a limit the subject's search keeps."""
    if not _flat_footed(gait_named(reference.case.gait)) or _flat_footed(gait_named(subject.case.gait)):
        return None
    if quantity not in _WORDS:
        return None
    for j in joints_of(kind):
        lim = reference.robot.joint_limits[j]
        x = _series(reference, quantity, j)[mask_r]
        if quantity == "angle":
            lo, hi = float(x.min()), float(x.max())
            if lo < lim.lower_rad or hi > lim.upper_rad:
                value = lo if lo < lim.lower_rad else hi
                return (f"A leaves the {kind} range B and C must keep: {reference.case.name} reaches {value:+.3f} rad "
                        f"at `{j}`, beyond the robot's [{lim.lower_rad:+.3g}, {lim.upper_rad:+.3g}] rad that the "
                        f"search of B and C holds to")  # fmt: skip
        else:
            bound = lim.velocity_radps if quantity == "velocity" else lim.effort_nm
            value = float(np.max(np.abs(x)))
            if value > bound:
                return (f"A leaves the {kind} {quantity} limit B and C must keep: {reference.case.name} reaches "
                        f"{value:.3f} {UNITS[quantity]} at `{j}`, beyond {bound:g}")  # fmt: skip
    return None


def _divergence_start(subject: CaseResult, reference: CaseResult) -> float | None:
    mask = divergence_mask(subject, reference)
    if mask is None or not mask.any():
        return None
    return float(subject.cycle.t[int(np.argmax(mask))])


def _tie_reason(t_s: float, t_r: float, t0: float | None) -> str | None:
    """Why a B vs C peak follows from the setup: both peaks fall before the two motions diverge."""
    if t0 is None or math.isnan(t_s) or not (t_s < t0 and t_r < t0):
        return None
    return (f"both peaks fall before the gaits diverge at t = {t0:.3f} s (the rear heel-off; until then B and C "
            f"move identically): at t = {t_s:.3f} s and {t_r:.3f} s, tie by construction")  # fmt: skip


def _peak_claim(
    subject: CaseResult, reference: CaseResult, quantity: str, kind: str, expected: str, window: str, text: str,
    statistic: str = "peak", expected_size: str | None = None,
) -> Claim:  # fmt: skip
    ms = window_mask(subject, window, reference)
    mr = window_mask(reference, window, subject)
    (s, t_s), (r, t_r) = (
        figure_of(subject, quantity, kind, ms, statistic),
        figure_of(reference, quantity, kind, mr, statistic),
    )
    rel = _rel(s, r)
    unit = UNITS[quantity]
    at = "" if statistic == "rms" else f" (at t = {t_s:.3f} s vs {t_r:.3f} s)"
    evidence = (
        f"{statistic} |{quantity}| {kind} over {_window_words(subject, window, ms)}: {subject.case.name} {s:.4g} "
        f"{unit} vs {reference.case.name} {r:.4g} {unit} ({100 * rel:+.1f} %, {size_class(rel)}){at}"
    )
    reason = _limit_reason(subject, reference, quantity, kind, mr)
    # a tie by construction only where the peaks do tie: the motions agree before the divergence, but a force
    # split that reads the contact timing (smooth) may give different torques there, and then it is no tie
    if (reason is None and _differ_in_toe_only(gait_named(subject.case.gait), gait_named(reference.case.gait))
            and statistic == "peak" and size_class(rel) == "tie"):
        reason = _tie_reason(t_s, t_r, _divergence_start(subject, reference))
    return Claim(
        text, verdict(rel, expected, expected_size), evidence, subject.case.name, reference.case.name, kind,
        quantity, expected, window, float(rel), statistic=statistic, size=size_class(rel),
        expected_size=expected_size, by_construction=reason,
    )  # fmt: skip


def _window_words(result: CaseResult, window: str, mask: np.ndarray) -> str:
    t = result.cycle.t[mask]
    span = f" [{t[0]:.3f}, {t[-1] + (result.cycle.t[1] - result.cycle.t[0]):.3f}) s" if t.size else " (no samples)"
    return window.replace("_", " ") + span


def _joint_peak(result: CaseResult, quantity: str, joint: str, window: str) -> float:
    return float(np.max(np.abs(_series(result, quantity, joint)[window_mask(result, window)])))


def _same_angles(c: CaseResult, b: CaseResult, window: str) -> Claim:
    """Every joint's peak |angle| (the toe too) of C within :data:`SAME_TOLERANCE` of B's."""
    mc, mb = window_mask(c, window, b), window_mask(b, window, c)
    peaks = {j: (float(np.max(np.abs(_series(c, "angle", j)[mc]))), float(np.max(np.abs(_series(b, "angle", j)[mb]))))
             for j in JOINT_NAMES}  # fmt: skip
    measures: dict[str, Any] = {}
    for j, (pc, pb) in peaks.items():
        rel = _rel(pc, pb) if pb != 0 else None
        measures[j] = {"subject": pc, "reference": pb, "relative_difference": rel}
    moved = [j for j, m in measures.items() if m["relative_difference"] is None and m["subject"] > 0.0]
    rels = {j: m["relative_difference"] for j, m in measures.items() if m["relative_difference"] is not None}
    worst = max(rels, key=lambda j: abs(rels[j]))
    holds = not moved and all(abs(x) <= SAME_TOLERANCE for x in rels.values())
    if np.array_equal(c.cycle.t[mc], b.cycle.t[mb]):  # sampled alike: the pointwise difference
        diffs = {j: float(np.max(np.abs(_series(c, "angle", j)[mc] - _series(b, "angle", j)[mb]))) for j in JOINT_NAMES}
        jd = max(diffs, key=lambda j: diffs[j])
        pointwise = f"; largest pointwise difference {diffs[jd]:.3f} rad at `{jd}`"
    else:
        pointwise = ""
    toe = "".join(f"; `{j}`: {c.case.name} {measures[j]['subject']:.3f} rad where {b.case.name} keeps 0 (locked)"
                  for j in moved)  # fmt: skip
    evidence = (
        f"peak |angle| over {_window_words(c, window, mc)}, every joint: largest relative difference "
        f"{100 * rels[worst]:+.1f} % at `{worst}` (tolerance {100 * SAME_TOLERANCE:.0f} %){toe}{pointwise}"
    )
    text = "the angle of every joint (the toe too) is much the same in gait C and B"
    # the size is that of the relative difference the claim reports (the largest finite one), as for every claim;
    # a joint that moves where the reference keeps it at 0 (the locked toe) fails the claim by itself (moved_joints)
    return Claim(text, bool(holds), evidence, c.case.name, b.case.name, "all", "same_angles", "same", window,
                 float(rels[worst]), measures=measures, size=size_class(rels[worst]))  # fmt: skip


def moved_joints(claim: Claim | Mapping[str, Any]) -> list[str]:
    """The joints of a same-angles claim (a Claim or its dict) that move where the reference keeps them at 0.

    Their relative difference has no finite value (the reference's peak is 0), so the claim's
    ``relative_difference`` and ``size`` leave them out; any of them makes the claim fail.
    """
    measures = (claim.get("measures") if isinstance(claim, Mapping) else claim.measures) or {}
    return [j for j, m in measures.items() if m.get("relative_difference") is None and m.get("subject", 0.0) > 0.0]


def _smoothness(c: CaseResult, b: CaseResult, window: str) -> Claim:
    mask_c, mask_b = window_mask(c, window, b), window_mask(b, window, c)
    mc = roughness_measures(c, "right_ankle_joint", window, mask_c)
    mb = roughness_measures(b, "right_ankle_joint", window, mask_b)
    measures = {k: {"subject": mc[k], "reference": mb[k], "relative_difference": _rel(mc[k], mb[k])} for k in mc}
    smaller = [measures[k]["relative_difference"] < -TIE_TOLERANCE for k in mc]
    holds: bool | str = True if all(smaller) else (False if not any(smaller) else "ambiguous")
    parts = ", ".join(f"{k.replace('_', ' ')} {100 * m['relative_difference']:+.1f} %" for k, m in measures.items())
    evidence = f"rear ankle angular velocity over {_window_words(c, window, mask_c)}, C vs B: {parts}"
    text = "the change of the rear ankle's angular velocity is smoother in gait C than B"
    rel = float(measures["integrated_squared_jerk"]["relative_difference"])
    return Claim(text, holds, evidence, c.case.name, b.case.name, "rear_ankle", "smoothness", "smaller", window,
                 rel, measures=measures, size=size_class(rel))  # fmt: skip


def _stability(result: CaseResult, window: str) -> Claim:
    mask = window_mask(result, window)
    margin = result.dynamics.margin_m[mask]
    valid = result.dynamics.valid[mask]
    holds = bool(np.all(valid) and np.all(margin >= 0.0))
    least = float(np.min(margin))
    evidence = (
        f"least ZMP margin over {window.replace('_', ' ')} {1000 * least:.1f} mm, "
        f"{int(np.count_nonzero(~valid))} samples without a valid force split"
    )
    text = f"{result.case.name} (gait {result.case.gait}) is ZMP-stable"
    return Claim(text, holds, evidence, result.case.name, None, "all", "stability", "stable", window, None)


def support_width(result: CaseResult) -> np.ndarray:
    """(N,) the support interval's width ``support_max_x - support_min_x`` at each sample [m]."""
    return np.asarray(result.dynamics.support_max_x - result.dynamics.support_min_x)


def support_figure(result: CaseResult, quantity: str, mask: np.ndarray) -> float:
    """``support_area``: the x-t area ``sum(width) dt`` over ``mask`` [m s]; ``support_width``: the mean width [m]."""
    w = support_width(result)[mask]
    if quantity == "support_area":
        return float(np.sum(w) * float(result.cycle.t[1] - result.cycle.t[0]))
    return float(np.mean(w))


def _support_claim(subject: CaseResult, reference: CaseResult, quantity: str, window: str, text: str) -> Claim:
    """Fig. 4: the subject's support lies inside the reference's (its area or mean width smaller)."""
    ms, mr = window_mask(subject, window, reference), window_mask(reference, window, subject)
    s, r = support_figure(subject, quantity, ms), support_figure(reference, quantity, mr)
    rel = _rel(s, r)
    detail, inside = "", ""
    if np.array_equal(subject.cycle.t[ms], reference.cycle.t[mr]):  # sampled alike: compare sample by sample
        ds, dr = subject.dynamics, reference.dynamics
        within = (ds.support_min_x[ms] >= dr.support_min_x[mr] - 1e-12) & (
            ds.support_max_x[ms] <= dr.support_max_x[mr] + 1e-12
        )
        inside = f"; inside the reference's interval at {100 * within.mean():.1f} % of the samples"
        ws, wr = support_width(subject)[ms], support_width(reference)[mr]
        differ = np.flatnonzero(np.abs(ws - wr) > 1e-9)
        if differ.size:
            t = subject.cycle.t[ms][differ]
            detail = (
                f"; where the widths differ, [{t[0]:.3f}, {t[-1]:.3f}] s, mean width {subject.case.name} "
                f"{np.mean(ws[differ]):.3f} m vs {reference.case.name} {np.mean(wr[differ]):.3f} m"
            )
    what = "x-t area" if quantity == "support_area" else "mean width"
    evidence = (
        f"support {what} over {_window_words(subject, window, ms)}: {subject.case.name} {s:.4g} {UNITS[quantity]} vs "
        f"{reference.case.name} {r:.4g} {UNITS[quantity]} ({100 * rel:+.1f} %, {size_class(rel)}){inside}{detail}"
    )
    return Claim(text, verdict(rel, "smaller"), evidence, subject.case.name, reference.case.name, "all", quantity,
                 "smaller", window, float(rel), size=size_class(rel))  # fmt: skip


def _case_claims(results: Mapping[str, CaseResult], window: str) -> list[Claim]:
    """Stability, A at 0.5 vs 0.3 m and C vs A over ``window`` (``"double_support"`` or ``"cycle"``).

    ``results`` by the paper's case each stands for; a claim's text gives the steps of the cases it compares.
    """
    claims = [_stability(results[n], window) for n in PAPER_CASES if n in results]
    pairs = (
        ("A_D0.5", "A_D0.3", "larger", "gait A at D = {ds} m needs a much larger {q} at the {k} than at D = {dr} m"),
        ("C_D0.5", "A_D0.5", "smaller", "gait C needs a much smaller {q} at the {k} than gait A at D = {dr} m"),
    )
    for subject, reference, expected, template in pairs:
        if subject in results and reference in results:
            steps = {"ds": _step(results[subject]), "dr": _step(results[reference])}
            for quantity, kind in _PEAK_CHECKS:
                text = template.format(q=_WORDS[quantity], k=kind, **steps)
                claims.append(_peak_claim(results[subject], results[reference], quantity, kind, expected, window,
                                          text, expected_size="much"))  # fmt: skip
    return claims


_REAR = (
    ("velocity", "rear_knee", "the rear supporting leg's knee angular velocity is smaller in gait C than B"),
    ("torque", "rear_ankle", "the rear supporting leg's ankle torque is smaller in gait C than B"),
)
_AREA_TEXT = {
    ("C_D0.5", "B_D0.5"): "Fig. 4: gait C's double-support area lies inside gait B's (a smaller x-t area)",
    ("B_D0.5", "A_D0.5"): "Fig. 4: gait B's double-support area lies inside gait A's at the same step",
}


def _b_vs_c_claims(c: CaseResult, b: CaseResult, window: str) -> list[Claim]:
    """The B vs C claims over ``window``; the rear-leg ones are not applicable over the whole cycle."""
    claims = [] if window == "rear_stance" else [_same_angles(c, b, window)]
    for quantity, kind, text in _REAR:
        for statistic in ("peak", "rms") if window == "divergence" else ("peak",):
            if window == "cycle":
                claims.append(_not_applicable(text, c.case.name, b.case.name, kind, quantity, "smaller", window,
                                              _SWING_REASON, statistic))  # fmt: skip
            else:
                claims.append(_peak_claim(c, b, quantity, kind, "smaller", window, text, statistic))
    if window == "cycle":
        text = "the change of the rear ankle's angular velocity is smoother in gait C than B"
        claims.append(_not_applicable(text, c.case.name, b.case.name, "rear_ankle", "smoothness", "smaller", window,
                                      _SWING_REASON))  # fmt: skip
    else:
        claims.append(_smoothness(c, b, window))
    if window == "divergence":
        text = "Fig. 4: where B and C differ, gait C's support interval lies inside gait B's (narrower)"
        claims.append(_support_claim(c, b, "support_width", window, text))
    return claims


def _support_area_claims(results: Mapping[str, CaseResult], window: str) -> list[Claim]:
    claims = []
    for (subject, reference), text in _AREA_TEXT.items():
        if subject in results and reference in results:
            if window == "double_support":
                claims.append(_support_claim(results[subject], results[reference], "support_area", window, text))
            else:
                reason = "the support area of Fig. 4 is the double-support x-t area (areas 2 and 3)"
                names = results[subject].case.name, results[reference].case.name
                claims.append(_not_applicable(text, *names, "all", "support_area", "smaller", window,
                                              reason))  # fmt: skip
    return claims


def _step(result: CaseResult) -> str:
    """The case's step as its claims write it (``0.32`` for 0.318 m)."""
    return step_words(result.case.params.D)


def evaluate_claims(results: Mapping[str, CaseResult]) -> list[Claim]:
    """Every comparison of the paper that the cases present allow, window by window (double support first).

    The cases are found by the paper's case each stands for (``Case.paper_case``: its role, else its name):
    ``A_D0.3``, ``A_D0.5``, ``B_D0.5``, ``C_D0.5``; the claims name the cases by their own names. Double
    support and the whole cycle carry every claim; the rear stance and the divergence window (B vs C) the
    rear-leg ones.
    """
    by_role: dict[str, CaseResult] = {}
    for r in results.values():
        by_role.setdefault(r.case.paper_case, r)
    results = by_role
    claims: list[Claim] = []
    pair = "C_D0.5" in results and "B_D0.5" in results
    for window in WINDOWS:
        claims += _case_claims(results, window)
        if pair:
            claims += _b_vs_c_claims(results["C_D0.5"], results["B_D0.5"], window)
        claims += _support_area_claims(results, window)
    if pair:
        c, b = results["C_D0.5"], results["B_D0.5"]
        claims += _b_vs_c_claims(c, b, "rear_stance")
        diverge = divergence_mask(c, b)
        if diverge is not None and diverge.any():
            claims += _b_vs_c_claims(c, b, "divergence")
    return claims


def attach_robustness(claims: Sequence[Claim], per_set: Sequence[Sequence[Claim]]) -> list[Claim]:
    """``claims`` with ``robustness`` = the fraction of parameter sets (``per_set``) in which each holds (is True)."""
    out = []
    for claim in claims:
        outcomes = [c.holds is True for claims_i in per_set for c in claims_i if c.key == claim.key and c.applicable]
        usable = outcomes and claim.applicable
        out.append(claim.with_robustness(len(outcomes), sum(outcomes) / len(outcomes)) if usable else claim)
    return out


def attach_force_split_verdicts(claims: Sequence[Claim], verdicts: Mapping[str, Sequence[Claim]]) -> list[Claim]:
    """``claims`` with ``by_force_distribution``: each claim's verdict and figure under every force split."""
    out = []
    for claim in claims:
        by = {}
        for method, others in verdicts.items():
            match = next((c for c in others if c.key == claim.key), None)
            if match is not None:
                by[method] = {"holds": match.holds, "relative_difference": match.relative_difference}
        out.append(replace(claim, by_force_distribution=by))
    return out


def depends_on_force_split(claim: Claim | Mapping[str, Any]) -> bool:
    """True if the claim's verdict differs between the force splits it was evaluated under (a Claim or its dict)."""
    by = (claim.get("by_force_distribution") if isinstance(claim, Mapping) else claim.by_force_distribution) or {}
    return len({str(v["holds"]) for v in by.values()}) > 1


def headline_count(claims: Sequence[Claim], window: str = "double_support") -> tuple[int, int]:
    """(how many hold, how many there are) among the applicable claims of ``window``."""
    mine = [c for c in claims if c.window == window and c.applicable]
    return sum(c.holds is True for c in mine), len(mine)


def headline(claims: Sequence[Claim], window: str = "double_support") -> dict[str, Any]:
    """report.json's ``"headline"``: the counts of ``window`` (:func:`headline_count`) and their kinds.

    ``by_construction``: applicable claims whose verdict follows from the setup; ``holds_on_merit``: the
    held ones that do not; ``not_applicable``: the window's claims without a verdict.
    """
    held, total = headline_count(claims, window)
    mine = [c for c in claims if c.window == window]
    built = [c for c in mine if c.applicable and c.by_construction]
    return {
        "window": window,
        "holds": held,
        "claims": total,
        "by_construction": len(built),
        "holds_by_construction": sum(c.holds is True for c in built),
        "holds_on_merit": held - sum(c.holds is True for c in built),
        "not_applicable": sum(not c.applicable for c in mine),
    }


class EnvelopeFileError(HeubrGaitError):
    """An envelope result (``envelope.json``) cannot be read or lacks the fields the claims need."""

    def __init__(self, path: str, reason: str) -> None:
        self.path = path
        self.reason = reason
        super().__init__(f"envelope file {path!r}: {reason}; give the envelope.json that heubr-envelope wrote")


def load_envelope_gaits(path: str | Path) -> dict[str, dict[str, float | None]]:
    """Per gait ``{"max_D_at_Tc2_m", "max_speed_mps"}`` from an ``envelope.json``.

    Each number is null (no feasible point) or within what an envelope can find: ``0 < max_D_at_Tc2_m <= 5`` m
    (:data:`heubr_gait.inputs.validation.ENVELOPE_D_RANGE`), ``0 < max_speed_mps <= 50`` m/s (the longest step over the
    shortest cycle time, :data:`heubr_gait.inputs.validation.ENVELOPE_TC_RANGE`).

    Raises:
        EnvelopeFileError: missing, not JSON, without ``gaits.A/B/C`` and those two numbers, or a number
            out of those bounds.
    """
    upper = {"max_D_at_Tc2_m": ENVELOPE_D_RANGE[1], "max_speed_mps": ENVELOPE_D_RANGE[1] / ENVELOPE_TC_RANGE[0]}

    p = Path(path)
    text = read_input_file(p, EnvelopeFileError, syntax="json")
    try:
        data = json.loads(text)
    except (json.JSONDecodeError, RecursionError) as e:
        raise EnvelopeFileError(str(p), f"cannot be read as JSON ({e})") from e
    gaits = data.get("gaits") if isinstance(data, dict) else None
    if not isinstance(gaits, dict):
        raise EnvelopeFileError(str(p), "no 'gaits' table")
    out: dict[str, dict[str, float | None]] = {}
    for g in PAPER_COMPARISON.letters:
        entry = gaits.get(g)
        if not isinstance(entry, dict):
            raise EnvelopeFileError(str(p), f"no gait {g!r} under 'gaits'")
        values: dict[str, float | None] = {}
        for key in ("max_D_at_Tc2_m", "max_speed_mps"):
            v = entry.get(key)
            try:
                x = None if v is None or isinstance(v, bool) or not isinstance(v, (int, float)) else float(v)
            except OverflowError:  # an integer of hundreds of digits
                x = None
            if v is not None and (x is None or not math.isfinite(x)):
                raise EnvelopeFileError(str(p), f"gaits.{g}.{key} = {str(v)[:40]} is not a finite number or null")
            if x is not None and not 0 < x <= upper[key]:
                bound = f"0 < {key} <= {upper[key]:g}"
                raise EnvelopeFileError(str(p), f"gaits.{g}.{key} = {x!r} is out of bounds: {bound}")
            values[key] = x
        out[g] = values
    return out


def envelope_claims(gaits: Mapping[str, Mapping[str, float | None]], source: str) -> list[Claim]:
    """The claim "larger walking step and quicker walking speed" (C against A and B) from an envelope result.

    Step: the longest feasible step at the paper's ``Tc = 2 s``; speed: the
    highest feasible speed; both under one set of joint limits for every gait
    (``docs/envelope.md``). A gait with no feasible point gives no claim.
    """
    claims = []
    c = PAPER_COMPARISON.subject
    for other in PAPER_COMPARISON.references:
        for quantity, key, unit, text in (
            ("step", "max_D_at_Tc2_m", "m", "gait {c} realises a larger walking step than gait {o} (Tc = 2 s)"),
            ("speed", "max_speed_mps", "m/s", "gait {c} realises a quicker walking speed than gait {o}"),
        ):
            s, r = gaits[c][key], gaits[other][key]
            if s is None or r is None:
                continue
            rel = _rel(s, r)
            evidence = f"envelope ({source}): {c} {s:.3g} {unit} vs {other} {r:.3g} {unit} ({100 * rel:+.1f} %)"
            holds = bool(rel > TIE_TOLERANCE)
            claims.append(
                Claim(
                    text.format(c=c, o=other),
                    holds,
                    evidence,
                    f"gait {c}",
                    f"gait {other}",
                    "all",
                    quantity,
                    "larger",
                    "cycle",
                    float(rel),
                    size=size_class(rel),
                )  # fmt: skip
            )
    return claims
