"""Gait cases: the paper's four presets, or a TOML file of cases.

A case file has one table per case, named by the case, with ``gait`` (``A``,
``B`` or ``C``) and any subset of the gait parameters; the rest take the
defaults of that gait (:func:`heubr_gait.gaits.gait_parameters`)::

    ["C_long"]      # quote names with dots; [A_D0.3] also works (dotted keys are joined back)
    gait = "C"
    D = 0.6
    Tc = 1.8

Case files are untrusted input (:mod:`heubr_gait.inputs.validation`): a case name becomes a
folder name and must follow :data:`heubr_gait.inputs.validation.CASE_NAME_RULE`; every field
is honoured exactly or refused (unknown fields, fields the gait does not use,
values that are not finite numbers); the file's size and number of cases are bounded.
"""

from __future__ import annotations

import math
import sys
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from heubr_gait.analysis.comparison import Case
from heubr_gait.exceptions import HeubrGaitError, InvalidParameter, TooMuchWork, shown
from heubr_gait.gaits import PRESETS, check_gait, gait_parameters, gaits, letters_or
from heubr_gait.gaits.parameters import GaitParameters
from heubr_gait.inputs.validation import MAX_CASES, check_case_fields, check_case_name, check_unique_names
from heubr_gait.io.reading import read_input_file
from heubr_gait.robots.params import HEUBR1

if TYPE_CHECKING:
    from heubr_gait.robots.base import Robot

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

PAPER_CASES: tuple[str, ...] = tuple(name for g in gaits() for name in g.paper_presets)
"""The paper's four cases of section IV (``A_D0.3``, ``A_D0.5``, ``B_D0.5``, ``C_D0.5``: each gait's paper presets)."""
PAPER_ORIGIN = "the paper's preset"
SCALED_ORIGIN = "HEUBR_1's preset scaled by leg length (no parameters searched for this robot)"
"""``Case.origin`` of the paper's cases and of the cases scaled to another robot."""


class CaseFileError(HeubrGaitError):
    """A case file cannot be read or has no cases."""

    def __init__(self, path: str, reason: str) -> None:
        self.path = path
        self.reason = reason
        super().__init__(f"case file {path!r}: {reason}")


def paper_cases(defaults: Mapping[str, object] | None = None) -> list[Case]:
    """The paper's four cases of section IV, with the fields ``defaults`` changed (for example ``{"dt": 0.002}``)."""
    cases = []
    for name in PAPER_CASES:
        gait, params = PRESETS[name]
        cases.append(Case(name, gait, params.replace(**(defaults or {})), role=name, origin=PAPER_ORIGIN))
    return cases


def step_words(D: float) -> str:
    """A step length as case names and claims write it: rounded to 2 decimals, ``0.32`` for 0.318 m, ``0.5``."""
    return f"{round(float(D), 2):g}"


def case_name(gait: str, D: float) -> str:
    """The name of a case of ``gait`` at step ``D`` [m]: ``A_D0.32`` (the paper's ``A_D0.5`` at D = 0.5 m)."""
    return f"{gait}_D{step_words(D)}"


LENGTH_FIELDS: tuple[str, ...] = ("D", "H", "x_h1", "x_h3", "clearance")
"""The gait parameters that scale with the leg length [m]."""


def scaled_paper_cases(robot: Robot, defaults: Mapping[str, object] | None = None) -> list[Case]:
    """The paper's four cases scaled to another robot (a :class:`heubr_gait.robots.Robot`).

    Lengths (:data:`LENGTH_FIELDS`) scale by ``k = leg / leg_HEUBR_1`` (hip-to-ankle, knee
    straight), ``Tc`` by ``sqrt(k)`` (the same Froude number), so fractions and ``dt`` stay.
    The foot keeps HEUBR_1's pitch at every knot: the bar angles of Table I are moved by the
    difference of the foot angles, ``varphi1 += alpha_heel - alpha``, ``psi1`` and ``phi1``
    ``+= alpha - alpha_ball``; ``gamma`` (the toe's own pitch) stays. A moved angle that leaves
    its restriction is clipped back inside it (:func:`restriction_clips`) and the case's ``origin``
    says which field moved and by how much. For HEUBR_1 they are the paper's cases exactly. Each case
    is named from its own step (:func:`case_name`: Talos' ``A_D0.35`` for the paper's ``A_D0.5``),
    the paper's case its :attr:`~heubr_gait.analysis.comparison.Case.role`.
    """
    cases = []
    for name in PAPER_CASES:
        gait, params = PRESETS[name]
        scaled = scaled_parameters(robot, params).replace(**(defaults or {}))
        origin = PAPER_ORIGIN if robot.name == "heubr1" else scaled_origin(restriction_clips(robot, params))
        cases.append(Case(case_name(gait, scaled.D), gait, scaled, role=name, origin=origin))
    return cases


RESTRICTION_EDGE_RAD = 0.01
"""How far inside an open angle restriction a clipped angle is put [rad] (the B/C search box's edge)."""


@dataclass(frozen=True)
class Clip:
    """A bar angle of a scaled case that left its restriction, clipped back inside it.

    Attributes:
        field: ``"varphi1"``, ``"psi1"`` or ``"phi1"``.
        shifted: the angle that keeps HEUBR_1's foot pitch [rad] (outside ``restriction``).
        value: the angle used: the nearest one :data:`RESTRICTION_EDGE_RAD` inside the restriction [rad].
        restriction: the restriction in words (``"alpha - pi/2 = -0.5797 < varphi1 < 0 rad"``).
    """

    field: str
    shifted: float
    value: float
    restriction: str

    @property
    def moved(self) -> float:
        """``value - shifted`` [rad]."""
        return self.value - self.shifted

    def words(self) -> str:
        """The clip as the report says it (every clipped angle is one gait A does not use)."""
        return (
            f"{self.field} clipped to the restriction {self.restriction}: {self.shifted:.4f} -> {self.value:.4f} rad "
            f"(moved {self.moved:+.4f} rad; gait A does not use it)"
        )


def scaled_origin(clips: Sequence[Clip]) -> str:
    """``Case.origin`` of a scaled case: :data:`SCALED_ORIGIN` and every clip in words."""
    return "; ".join([SCALED_ORIGIN, *(c.words() for c in clips)])


def _shifted_angles(params: Any, robot: Robot) -> dict[str, float]:
    """The bar angles of ``params`` moved so that ``robot``'s foot keeps HEUBR_1's pitch [rad]."""
    geometry = robot.params
    return {
        "varphi1": params.varphi1 + geometry.alpha_heel - HEUBR1.alpha,
        "psi1": params.psi1 + HEUBR1.alpha - geometry.alpha_ball,
        "phi1": params.phi1 + HEUBR1.alpha - geometry.alpha_ball,
    }


def restriction_clips(robot: Robot, params: GaitParameters) -> tuple[Clip, ...]:
    """The shifted bar angles of ``params`` on ``robot`` that leave their restriction, each clipped.

    The restrictions are :class:`~heubr_gait.gaits.parameters.GaitParameters`' (section III):
    ``alpha - pi/2 < varphi1 < 0`` (``alpha`` the heel bar's), ``-alpha_ball < phi1 < psi1 < pi/2 - alpha_ball``.
    An angle outside is set to the nearest value :data:`RESTRICTION_EDGE_RAD` inside its bound: the
    admissible foot pitch closest to HEUBR_1's. Only ``varphi1`` can leave on a robot (the other two keep
    their distance to their bounds under the shift); empty for HEUBR_1 and wherever none leaves.
    """
    if robot.name == "heubr1":
        return ()
    geometry, edge = robot.params, RESTRICTION_EDGE_RAD
    shifted = _shifted_angles(params, robot)
    a, b = geometry.alpha, geometry.alpha_ball  # the bars GaitParameters checks (alpha: the heel bar)
    bounds = {
        "varphi1": (a - math.pi / 2, 0.0, f"alpha - pi/2 = {a - math.pi / 2:.4f} < varphi1 < 0 rad"),
        "psi1": (-b, math.pi / 2 - b, f"-alpha_ball = {-b:.4f} < psi1 < pi/2 - alpha_ball = {math.pi / 2 - b:.4f} rad"),
    }
    clips = []
    for name, (lo, hi, words) in bounds.items():
        if not lo < shifted[name] < hi:
            clips.append(Clip(name, shifted[name], min(max(shifted[name], lo + edge), hi - edge), words))
    psi1 = next((c.value for c in clips if c.field == "psi1"), shifted["psi1"])
    if not -b < shifted["phi1"] < psi1:
        words = f"-alpha_ball = {-b:.4f} < phi1 < psi1 = {psi1:.4f} rad"
        clips.append(Clip("phi1", shifted["phi1"], min(max(shifted["phi1"], -b + edge), psi1 - edge), words))
    return tuple(clips)


def leg_ratio(robot: Robot) -> float:
    """``k``: the robot's hip-to-ankle leg length over HEUBR_1's (1.0 for HEUBR_1 itself)."""
    return float(robot.params.leg_length / HEUBR1.leg_length)


def scaled_parameters(robot: Robot, params: GaitParameters) -> GaitParameters:
    """HEUBR_1's gait parameters ``params`` scaled to ``robot`` as :func:`scaled_paper_cases` says.

    Lengths [m] times ``k`` (:func:`leg_ratio`), ``Tc`` and ``Th`` [s] times ``sqrt(k)``, the
    bar angles moved to the robot's foot and clipped to their restrictions (:func:`restriction_clips`);
    ``params`` itself for HEUBR_1.
    """
    if robot.name == "heubr1":
        return params
    geometry = robot.params
    k = leg_ratio(robot)
    changes: dict[str, object] = {f: getattr(params, f) * k for f in LENGTH_FIELDS}
    changes["Tc"] = params.Tc * math.sqrt(k)
    changes["alpha"] = geometry.alpha
    changes["alpha_ball"] = geometry.alpha_ball
    if params.Th is not None:
        changes["Th"] = params.Th * math.sqrt(k)
    changes.update(_shifted_angles(params, robot))
    changes.update({c.field: c.value for c in restriction_clips(robot, params)})
    return params.replace(**changes)


def _flatten_dotted(data: dict, prefix: str = "", out: dict | None = None) -> dict:
    """Undo TOML's dotted-key nesting: ``[A_D0.3]`` is read as table ``A_D0`` holding ``3``.

    Raises:
        InvalidParameter: two tables give the same case name (``[A_D0.3]`` and ``["A_D0.3"]``).
    """
    out = {} if out is None else out
    for key, value in data.items():
        name = f"{prefix}.{key}" if prefix else str(key)
        if (
            isinstance(value, dict)
            and "gait" not in value
            and value
            and all(isinstance(v, dict) for v in value.values())
        ):
            if len(name) > 64:  # longer than any valid name: stop descending (and refuse it below)
                out[name] = value
                continue
            _flatten_dotted(value, name, out)
        elif name in out:
            raise InvalidParameter("case name", name, "given twice", fix="rename one of the two cases")
        else:
            out[name] = value
    return out


def load_cases(
    path: str | Path, defaults: Mapping[str, object] | None = None, refused: Mapping[str, str] | None = None
) -> list[Case]:
    """Read a TOML case file.

    Args:
        path: the file (at most :data:`heubr_gait.inputs.validation.MAX_INPUT_FILE_BYTES` bytes, a regular file).
        defaults: fields every case takes unless it gives its own (for example the command line's ``dt``).
        refused: fields a case may not give, name -> why (see :func:`heubr_gait.inputs.validation.check_case_fields`).

    Every field of a case is honoured exactly or refused: unknown fields, fields the
    gait does not use, values that are not finite numbers are refused.

    Raises:
        CaseFileError: the file is missing, not a regular file, too large, not TOML, or has no case tables.
        InvalidParameter: a case has an unsafe or duplicate name, an unknown gait or field or a
            value out of bounds, or the file has more than :data:`heubr_gait.inputs.validation.MAX_CASES` cases
            (the message names the case).
    """
    p = Path(path)
    text = read_input_file(p, CaseFileError, syntax="toml")
    try:
        tables = _flatten_dotted(tomllib.loads(text))
    except tomllib.TOMLDecodeError as e:
        raise CaseFileError(str(p), f"not valid TOML ({e})") from e
    except RecursionError as e:
        raise CaseFileError(str(p), "tables nested too deeply") from e
    except ValueError as e:  # for example an integer of more than 4300 digits
        raise CaseFileError(str(p), f"not valid ({shown(str(e))})") from e
    if len(tables) > MAX_CASES:
        raise TooMuchWork("cases", len(tables), f"at most {MAX_CASES} cases per file", fix="split the file")
    cases = []
    for name, table in tables.items():
        check_case_name(name)
        if not isinstance(table, dict):
            raise CaseFileError(str(p), f"top-level key {shown(name)} must be a table [name] of a case")
        fields = dict(table)
        if "gait" not in fields:
            raise InvalidParameter("gait", None, f"every case needs gait = {letters_or()}", where=f"case {name}")
        gait = fields.pop("gait")
        try:
            check_gait(gait)
            check_case_fields(str(gait), fields, refused)
            params = gait_parameters(str(gait), {**(defaults or {}), **fields})
        except InvalidParameter as e:
            raise e.at(f"case {name}") from e
        cases.append(Case(name, str(gait), params))
    check_unique_names(c.name for c in cases)
    if not cases:
        raise CaseFileError(str(p), "no cases: add a table such as [my_case] with gait = 'C'")
    return cases
