"""The paper's comparisons of section IV as structured, checkable claims.

Every comparison is evaluated over two windows: ``"double_support"``, the samples of ``[0, Td)``, the
phase the paper analyses (the headline), and ``"cycle"``, the whole cycle ``[0, Tc)``, where the swing
leg of single support counts too. A claim compares peak |angle| [rad], |velocity| [rad/s] or |torque|
[N m] of a joint kind between two cases by their relative difference ``(subject - reference) /
reference`` (a tie within :data:`TIE_TOLERANCE`), or asks for the same angles (within
:data:`SAME_TOLERANCE`), a smoother rear ankle (four roughness measures, :func:`roughness_measures`;
``"ambiguous"`` when they disagree) or stability (the ZMP inside the support with a valid force split
at every sample; the figure is the least margin [m]). The definitions in full: ``docs/comparison.md``.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from heubr_gait.analysis.comparison import JOINT_SLICE, CaseResult
from heubr_gait.exceptions import HeubrGaitError
from heubr_gait.robots.params import JOINT_NAMES

WINDOWS: tuple[str, str] = ("double_support", "cycle")
"""Claim windows: the headline (double support) first."""
SAME_TOLERANCE = 0.20
""""Much same": every compared peak within 20 % of the reference's."""
TIE_TOLERANCE = 0.01
"""A relative difference below 1 % is a tie: "smaller" and "larger" then do not hold (the two gaits often share
a peak exactly, e.g. B and C before the rear heel lifts, where their motions are the same)."""
UNITS = {"angle": "rad", "velocity": "rad/s", "torque": "N m"}
_WORDS = {"angle": "joint angle", "velocity": "angular velocity", "torque": "torque"}
_SAME_JOINTS = tuple(j for j in JOINT_NAMES if "toe" not in j)
_PEAK_CHECKS = (("angle", "ankle"), ("angle", "knee"), ("velocity", "ankle"), ("velocity", "knee"), ("torque", "knee"))


@dataclass(frozen=True)
class Claim:
    """One of the paper's comparisons, evaluated with our numbers (the ``claims[]`` entry of report.json).

    Attributes:
        claim: the comparison in words.
        holds: True, False, or ``"ambiguous"`` (smoothness measures that disagree).
        evidence: the numbers, in words.
        subject: the case the claim is about.
        reference: the case it is compared with (None for stability).
        joint: ``"ankle"``, ``"knee"``, ``"rear_knee"``, ``"rear_ankle"`` or ``"all"``.
        quantity: ``angle``, ``velocity``, ``torque``, ``smoothness``, ``stability``,
            ``same_angles``, ``step`` or ``speed``.
        expected: ``"smaller"``, ``"larger"``, ``"same"`` or ``"stable"``.
        window: ``"double_support"`` or ``"cycle"``.
        relative_difference: ``(subject - reference) / reference`` of the compared figure (None for stability).
        robustness: ``{"sets": N, "holds_fraction": f}`` over admissible parameter sets, or None.
        measures: per-measure figures (smoothness), or None.
        by_force_distribution: ``{method: {"holds": ..., "relative_difference": ...}}`` under every force
            split (:mod:`heubr_gait.dynamics.distributions`), or None.
    """

    claim: str
    holds: bool | str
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

    @property
    def key(self) -> tuple[str, str | None, str, str, str]:
        """What identifies the comparison across parameter sets."""
        return (self.subject, self.reference, self.joint, self.quantity, self.window)

    def with_robustness(self, sets: int, holds_fraction: float) -> Claim:
        """A copy with its robustness attached."""
        return replace(self, robustness={"sets": int(sets), "holds_fraction": float(holds_fraction)})

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form (None fields kept, so every claim has the same keys)."""
        return asdict(self)


def window_mask(result: CaseResult, window: str) -> np.ndarray:
    """(N,) bool: the samples of ``window`` (``"double_support"`` or ``"cycle"``)."""
    if window == "double_support":
        return np.asarray(result.cycle.phase) == "DS"
    if window == "cycle":
        return np.ones(len(result.cycle.t), dtype=bool)
    raise ValueError(f"unknown window {window!r}; valid: {list(WINDOWS)}")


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


def roughness_measures(result: CaseResult, joint: str, window: str) -> dict[str, float]:
    """Roughness of a joint's angular velocity over ``window``; smaller is smoother.

    ``total_variation`` ``sum |v[k+1] - v[k]|`` [rad/s]; ``peak_acceleration``
    ``max |a|`` [rad/s^2]; ``largest_step`` ``max |v[k+1] - v[k]|`` [rad/s] (one
    sample); ``integrated_squared_jerk`` ``sum j^2 dt`` with ``j = (a[k+1] - a[k]) / dt``
    [rad^2/s^5] (a jump of the acceleration counts as ``(jump)^2 / dt``, so this
    measure depends on the sampling step).
    """
    mask = window_mask(result, window)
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


def _peak_claim(
    subject: CaseResult, reference: CaseResult, quantity: str, kind: str, expected: str, window: str, text: str
) -> Claim:
    s, r = peak(subject, quantity, kind, window), peak(reference, quantity, kind, window)
    rel = _rel(s, r)
    holds = rel < -TIE_TOLERANCE if expected == "smaller" else rel > TIE_TOLERANCE
    unit = UNITS[quantity]
    evidence = (
        f"peak |{quantity}| {kind} over {window.replace('_', ' ')}: {subject.case.name} {s:.4g} {unit} vs "
        f"{reference.case.name} {r:.4g} {unit} ({100 * rel:+.1f} %)"
    )
    return Claim(
        text,
        bool(holds),
        evidence,
        subject.case.name,
        reference.case.name,
        kind,
        quantity,
        expected,
        window,
        float(rel),
    )


def _joint_peak(result: CaseResult, quantity: str, joint: str, window: str) -> float:
    return float(np.max(np.abs(_series(result, quantity, joint)[window_mask(result, window)])))


def _same_angles(c: CaseResult, b: CaseResult, window: str) -> Claim:
    rels = {j: _rel(_joint_peak(c, "angle", j, window), _joint_peak(b, "angle", j, window)) for j in _SAME_JOINTS}
    worst = max(rels, key=lambda j: abs(rels[j]))
    mc, mb = window_mask(c, window), window_mask(b, window)
    if len(c.cycle.t) == len(b.cycle.t):
        diffs = {
            j: float(np.max(np.abs(_series(c, "angle", j)[mc] - _series(b, "angle", j)[mb]))) for j in _SAME_JOINTS
        }
        jd = max(diffs, key=lambda j: diffs[j])
        pointwise = f"; largest pointwise difference {diffs[jd]:.3f} rad at `{jd}`"
    else:
        pointwise = ""
    holds = all(abs(x) <= SAME_TOLERANCE for x in rels.values())
    evidence = (
        f"peak |angle| over {window.replace('_', ' ')}, hip/knee/ankle joints: largest relative difference "
        f"{100 * rels[worst]:+.1f} % at `{worst}` (tolerance {100 * SAME_TOLERANCE:.0f} %){pointwise}"
    )
    text = "the angle of every joint is much the same in gait C and B"
    return Claim(
        text, bool(holds), evidence, c.case.name, b.case.name, "all", "same_angles", "same", window, float(rels[worst])
    )


def _smoothness(c: CaseResult, b: CaseResult, window: str) -> Claim:
    mc, mb = roughness_measures(c, "right_ankle_joint", window), roughness_measures(b, "right_ankle_joint", window)
    measures = {k: {"subject": mc[k], "reference": mb[k], "relative_difference": _rel(mc[k], mb[k])} for k in mc}
    smaller = [measures[k]["relative_difference"] < -TIE_TOLERANCE for k in mc]
    holds: bool | str = True if all(smaller) else (False if not any(smaller) else "ambiguous")
    parts = ", ".join(f"{k.replace('_', ' ')} {100 * m['relative_difference']:+.1f} %" for k, m in measures.items())
    evidence = f"rear ankle angular velocity over {window.replace('_', ' ')}, C vs B: {parts}"
    text = "the change of the rear ankle's angular velocity is smoother in gait C than B"
    return Claim(
        text,
        holds,
        evidence,
        c.case.name,
        b.case.name,
        "rear_ankle",
        "smoothness",
        "smaller",
        window,
        float(measures["integrated_squared_jerk"]["relative_difference"]),
        measures=measures,
    )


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


def evaluate_claims(results: Mapping[str, CaseResult]) -> list[Claim]:
    """Every comparison of section IV that the cases present allow, in both windows (double support first).

    The cases are found by name: ``A_D0.3``, ``A_D0.5``, ``B_D0.5``, ``C_D0.5``.
    """
    claims: list[Claim] = []
    for window in WINDOWS:
        for name in ("A_D0.3", "A_D0.5", "B_D0.5", "C_D0.5"):
            if name in results:
                claims.append(_stability(results[name], window))
        pairs = (
            ("A_D0.5", "A_D0.3", "larger", "gait A at D = 0.5 m needs a larger {q} at the {k} than at D = 0.3 m"),
            ("C_D0.5", "A_D0.5", "smaller", "gait C needs a smaller {q} at the {k} than gait A at D = 0.5 m"),
        )
        for subject, reference, expected, template in pairs:
            if subject in results and reference in results:
                for quantity, kind in _PEAK_CHECKS:
                    text = template.format(q=_WORDS[quantity], k=kind)
                    claims.append(
                        _peak_claim(results[subject], results[reference], quantity, kind, expected, window, text)
                    )
        if "B_D0.5" in results and "C_D0.5" in results:
            b, c = results["B_D0.5"], results["C_D0.5"]
            claims.append(_same_angles(c, b, window))
            claims.append(
                _peak_claim(
                    c,
                    b,
                    "velocity",
                    "rear_knee",
                    "smaller",
                    window,
                    "the rear supporting leg's knee angular velocity is smaller in gait C than B",
                )
            )
            claims.append(
                _peak_claim(
                    c,
                    b,
                    "torque",
                    "rear_ankle",
                    "smaller",
                    window,
                    "the rear supporting leg's ankle torque is smaller in gait C than B",
                )
            )
            claims.append(_smoothness(c, b, window))
    return claims


def attach_robustness(claims: Sequence[Claim], per_set: Sequence[Sequence[Claim]]) -> list[Claim]:
    """``claims`` with ``robustness`` = the fraction of parameter sets (``per_set``) in which each holds (is True)."""
    out = []
    for claim in claims:
        outcomes = [c.holds is True for claims_i in per_set for c in claims_i if c.key == claim.key]
        out.append(claim.with_robustness(len(outcomes), sum(outcomes) / len(outcomes)) if outcomes else claim)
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
    """(how many hold, how many there are) among the claims of ``window``."""
    mine = [c for c in claims if c.window == window]
    return sum(c.holds is True for c in mine), len(mine)


class EnvelopeFileError(HeubrGaitError):
    """An envelope result (``envelope.json``) cannot be read or lacks the fields the claims need."""

    def __init__(self, path: str, reason: str) -> None:
        self.path = path
        self.reason = reason
        super().__init__(f"envelope file {path!r}: {reason}; give the envelope.json that scripts/envelope.py wrote")


def load_envelope_gaits(path: str | Path) -> dict[str, dict[str, float | None]]:
    """Per gait ``{"max_D_at_Tc2_m", "max_speed_mps"}`` from an ``envelope.json``.

    Each number is null (no feasible point) or within what an envelope can find: ``0 < max_D_at_Tc2_m <= 5`` m
    (:data:`heubr_gait.io.inputs.ENVELOPE_D_RANGE`), ``0 < max_speed_mps <= 50`` m/s (the longest step over the
    shortest cycle time, :data:`heubr_gait.io.inputs.ENVELOPE_TC_RANGE`).

    Raises:
        EnvelopeFileError: missing, not JSON, without ``gaits.A/B/C`` and those two numbers, or a number
            out of those bounds.
    """
    from heubr_gait.io.inputs import ENVELOPE_D_RANGE, ENVELOPE_TC_RANGE, read_input_file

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
    for g in ("A", "B", "C"):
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
    for other in ("A", "B"):
        for quantity, key, unit, text in (
            ("step", "max_D_at_Tc2_m", "m", "gait C realises a larger walking step than gait {o} (Tc = 2 s)"),
            ("speed", "max_speed_mps", "m/s", "gait C realises a quicker walking speed than gait {o}"),
        ):
            s, r = gaits["C"][key], gaits[other][key]
            if s is None or r is None:
                continue
            rel = _rel(s, r)
            evidence = f"envelope ({source}): C {s:.3g} {unit} vs {other} {r:.3g} {unit} ({100 * rel:+.1f} %)"
            holds = bool(rel > TIE_TOLERANCE)
            claims.append(
                Claim(
                    text.format(o=other),
                    holds,
                    evidence,
                    "gait C",
                    f"gait {other}",
                    "all",
                    quantity,
                    "larger",
                    "cycle",
                    float(rel),
                )  # fmt: skip
            )
    return claims
