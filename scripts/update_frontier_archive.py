#!/usr/bin/env python3
"""Add a frontier run's confirmed points to the archive, or check the archive (``--check``).

    PYTHONPATH=src python scripts/update_frontier_archive.py --from out/envelope   # add the run's points
    PYTHONPATH=src python scripts/update_frontier_archive.py --from-cost out/cot/cot.json  # a CoT run's fastest
    PYTHONPATH=src python scripts/update_frontier_archive.py --check              # confirm every point at 1 ms

A run's frontier points (each entry's ``params``) are added when the run used the robot's URDF limits as they are
(10 mm ZMP margin, friction 0.8; another ``--limits`` is refused), the entry's ``max_D_m`` and ``Tc`` are its
``params``' step and cycle time, the params hold again at 1 ms against the robot's URDF limits, and no archived
point of the same robot and gait at the same cycle time is as long. What is archived is the point re-run: its step
and cycle time are the params', never a number the run's file claims. ``--from-cost FILE`` adds each gait's fastest
point of a cost-of-transport run (``cot.json`` of ``scripts/cost_frontier.py``, or an ``envelope.json`` with its
``cot_frontier``), confirmed the same way. The run's file is untrusted input: a FIFO, a device or an oversized file
is refused before it is read, a non-finite number, a malformed entry, an unknown gait or robot, or params that
cannot be planned end the run with one line and exit 2, the archive untouched. The new archive is validated whole
(strict JSON, every record valid) before it replaces the old one atomically.

``--check`` runs every archived point through ``run_case`` at 1 ms against its robot's URDF limits and exits 1 (one
line per failing point) if one fails; with ``--from``, also if the run has a confirmed point the archive lacks.
Exit 2: bad command line or file.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path
from typing import Any

from heubr_gait.analysis.comparison import Case, check_case_result, run_case
from heubr_gait.cli.common import run_main
from heubr_gait.cli.helptext import more_in_docs
from heubr_gait.envelope.archive import (
    ArchivedPoint,
    default_archive_path,
    load_archive,
    read_bounded_text,
    write_archive,
)
from heubr_gait.exceptions import HeubrGaitError, shown
from heubr_gait.gaits import gait_letters
from heubr_gait.gaits.parameters import GaitParameters
from heubr_gait.io.jsonio import loads_strict
from heubr_gait.robots import robot

MAX_RUN_BYTES = 200_000_000
"""A run's envelope.json or cot.json is refused beyond this size [bytes] (checked before it is read)."""
SAME = 1e-9
"""A claimed step [m] or cycle time [s] this close to its params' is theirs."""
CONFIRM_DT = 1e-3
"""The time step of every confirmation [s]."""


class RunFileError(HeubrGaitError):
    """A run's file (``envelope.json``, ``cot.json``) that cannot be read or is not what the script adds from."""

    def __init__(self, path: str, reason: str) -> None:
        self.path, self.reason = path, reason
        super().__init__(f"run file {path!r}: {reason}; give a heubr-envelope output folder or a cot.json as written")


class Unplannable(HeubrGaitError):
    """A point's params cannot be planned or run (the run's file is not what it says)."""


def confirmed(p: ArchivedPoint) -> tuple[bool, str]:
    """The point run through ``run_case`` at 1 ms against its robot's URDF limits: (holds, binding limit).

    Raises:
        Unplannable: its params cannot be planned or analysed.
    """
    r = robot(p.robot)
    limits = r.limits
    try:
        result = run_case(Case(f"{p.gait}_archived", p.gait, p.params.replace(dt=CONFIRM_DT)), dt=CONFIRM_DT,
                          friction=limits.friction, robot=r)  # fmt: skip
        check = check_case_result(result, limits)
    except (HeubrGaitError, ValueError, ArithmeticError) as e:
        where = f"{p.robot} {p.gait} D {p.D_m:g} m Tc {p.Tc_s:g} s"
        raise Unplannable(f"{where}: its params cannot be planned ({e}); not archived") from e
    return check.feasible, check.binding or ""


def read_run(path: Path) -> dict[str, Any]:
    """The JSON object of the run file ``path`` (regular, bounded in size, strict JSON); else ``RunFileError``."""
    text = read_bounded_text(path, MAX_RUN_BYTES, RunFileError)
    try:
        data = loads_strict(text)
    except (ValueError, RecursionError) as e:
        raise RunFileError(str(path), f"is not strict JSON ({str(e)[:120]})") from e
    if not isinstance(data, dict):
        raise RunFileError(str(path), "is not a JSON object (an envelope.json or cot.json)")
    return data


def _robot_name(data: dict[str, Any], path: Path, default: str | None = None) -> str:
    """The run's robot: a known robot's name (:class:`~heubr_gait.exceptions.UnknownRobot` otherwise)."""
    name = data.get("robot", default)
    if not isinstance(name, str):
        raise RunFileError(str(path), f"its robot {shown(name)} is not a robot's name")
    robot(name)
    return name


def _gaits(data: dict[str, Any], path: Path) -> dict[str, dict[str, Any]]:
    """The run's ``gaits``: an object of gait letters to objects."""
    gaits = data.get("gaits")
    if not isinstance(gaits, dict):
        raise RunFileError(str(path), f"its 'gaits' is {type(gaits).__name__}, not an object of gait letters")
    for gait, g in gaits.items():
        if gait not in gait_letters():
            raise RunFileError(str(path), f"gait {shown(gait)} is not one of {list(gait_letters())}")
        if not isinstance(g, dict):
            raise RunFileError(str(path), f"gait {gait}: not an object")
    return gaits


def _finite(x: object) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)


def _point(path: Path, where: str, name: str, gait: str, params: object, claims: dict[str, object]) -> ArchivedPoint:
    """The point of ``params`` (its own step and cycle time), checked against what the entry ``claims``."""
    if not isinstance(params, dict):
        raise RunFileError(str(path), f"{where}: params is {type(params).__name__}, not an object")
    for field, value in claims.items():
        if not _finite(value):
            raise RunFileError(str(path), f"{where}: {field} is {shown(value)}, not a finite number; not archived")
    for field, value in params.items():
        if value is not None and not isinstance(value, str) and not _finite(value):
            raise RunFileError(str(path), f"{where}: params {field} is {shown(value)}, not a finite number")
    try:
        p = GaitParameters(**params)
    except (TypeError, ValueError, HeubrGaitError) as e:
        raise RunFileError(str(path), f"{where}: params are not valid gait parameters ({str(e)[:160]})") from e
    own = {"max_D_m": p.D, "D_m": p.D, "Tc": p.Tc, "Tc_s": p.Tc, "speed_mps": p.D / p.Tc}
    for field, value in claims.items():
        assert isinstance(value, (int, float))
        if abs(value - own[field]) > SAME:
            raise RunFileError(str(path), f"{where} claims {field} {value:g} but its params give {own[field]:g} "
                                          f"(D {p.D:g} m, Tc {p.Tc:g} s); not archived")  # fmt: skip
    return ArchivedPoint(gait, p.D, p.Tc, p.replace(dt=CONFIRM_DT), name)


def _limits_are_the_urdfs(data: dict[str, Any], path: Path, name: str) -> None:
    """Refuse a run whose limits are not its robot's URDF limits (10 mm, 0.8)."""
    default = robot(name).limits
    given = data.get("limits")
    try:
        assert isinstance(given, dict)
        same = given["min_zmp_margin_m"] == default.min_zmp_margin_m and given["friction"] == default.friction
        joints = given["joints"]
        assert isinstance(joints, dict)
    except (AssertionError, KeyError, TypeError) as e:
        raise RunFileError(str(path), "its 'limits' is not a limits record of heubr-envelope") from e
    if not same:
        raise RunFileError(str(path), "the run's ZMP margin or friction are not the URDF defaults; not archived")
    for joint, lim in default.joints.items():
        g = joints.get(joint)
        want = (lim.lower_rad, lim.upper_rad, lim.velocity_radps, lim.effort_nm)
        if not isinstance(g, dict) or tuple(g.get(k) for k in ("lower", "upper", "velocity", "effort")) != want:
            raise RunFileError(str(path), f"the run's limits of {joint} are not the URDF's; not archived")


def run_points(folder: Path) -> list[ArchivedPoint]:
    """The frontier points of the run in ``folder`` (its ``envelope.json``), each the point of its params."""
    path = folder / "envelope.json"
    data = read_run(path)
    name = _robot_name(data, path)
    _limits_are_the_urdfs(data, path, name)
    out = []
    for gait, g in _gaits(data, path).items():
        frontier = g.get("frontier")
        if not isinstance(frontier, list):
            raise RunFileError(str(path), f"gait {gait}: 'frontier' is not a list of entries")
        for i, entry in enumerate(frontier):
            if not isinstance(entry, dict):
                raise RunFileError(str(path), f"gait {gait} frontier entry {i}: not an object")
            if entry.get("max_D_m") is None or entry.get("params") is None:
                continue
            claims = {"max_D_m": entry.get("max_D_m"), "Tc": entry.get("Tc")}
            out.append(_point(path, f"gait {gait} frontier entry {i}", name, gait, entry["params"], claims))
    return out


def cost_points(path: Path, robot_name: str = "heubr1") -> list[ArchivedPoint]:
    """Each gait's fastest cost-of-transport point of the run file ``path`` (its params' step and cycle time)."""
    data = read_run(path)
    name = _robot_name(data, path, robot_name)
    out = []
    for gait, g in _gaits(data, path).items():
        points = g.get("cot_frontier") or []
        if not isinstance(points, list) or not all(isinstance(p, dict) for p in points):
            raise RunFileError(str(path), f"gait {gait}: 'cot_frontier' is not a list of points")
        if not points:
            continue
        for i, p in enumerate(points):
            if not _finite(p.get("speed_mps")):
                where = f"gait {gait} cot_frontier point {i}"
                raise RunFileError(str(path), f"{where}: speed_mps is {shown(p.get('speed_mps'))}, not a finite number")
        k, fastest = max(enumerate(points), key=lambda kp: kp[1]["speed_mps"])
        where = f"gait {gait} cot_frontier point {k}"
        claims = {k: fastest[k] for k in ("speed_mps", "D_m", "Tc_s") if k in fastest}
        out.append(_point(path, where, name, gait, fastest.get("params"), claims))
    return out


def missing(archive: list[ArchivedPoint], new: list[ArchivedPoint]) -> list[ArchivedPoint]:
    """The new points no archived point of the same robot, gait and cycle time is as long as."""
    return [
        p for p in new
        if not any(a.robot == p.robot and a.gait == p.gait and abs(a.Tc_s - p.Tc_s) < 1e-9 and a.D_m >= p.D_m - 1e-9
                   for a in archive)
    ]  # fmt: skip


def _fail(message: object) -> int:
    """One line on stderr; exit status 2."""
    text = " ".join(str(message).split())
    print(f"update_frontier_archive: error: {text}", file=sys.stderr)
    return 2


def main(argv: list[str] | None = None) -> int:
    """Parse, add or check; the exit status."""
    parser = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0], epilog=more_in_docs("envelope.md"))
    parser.add_argument("--from", dest="run", type=Path, metavar="DIR", help="a heubr-envelope output folder")
    parser.add_argument(
        "--from-cost", dest="cost", type=Path, metavar="FILE",
        help="a cost-of-transport run (cot.json, or envelope.json): each gait's fastest point",
    )  # fmt: skip
    parser.add_argument("--robot", default="heubr1", help="the robot of a cot.json (default heubr1)")
    parser.add_argument("--check", action="store_true", help="confirm every archived point at 1 ms; write nothing")
    parser.add_argument("--archive", type=Path, default=None, help="the archive file (default: the committed one)")
    args = parser.parse_args(argv)
    if not args.check and args.run is None and args.cost is None:
        parser.error("give --from DIR or --from-cost FILE (a run to add) or --check")
    return run_main("update_frontier_archive.py", _run, args)  # a signal: one line, exit 130 or 143


def _run(args: argparse.Namespace) -> int:
    """Add the run's confirmed points to the archive, or check it; the exit status."""
    path = args.archive or default_archive_path()
    try:
        robot(args.robot)  # a known robot name, or one line and exit 2
        archive = list(load_archive(path))
        new = missing(archive, run_points(args.run)) if args.run is not None else []
        if args.cost is not None:
            new += missing(archive + new, cost_points(args.cost, args.robot))
        if args.check:
            return _check(archive, new)
        kept = [p for p in new if confirmed(p)[0]]
        write_archive(path, archive + kept)
    except HeubrGaitError as e:
        return _fail(e)
    except (KeyError, TypeError, ValueError, AttributeError, RecursionError) as e:  # a shape not foreseen above
        return _fail(f"malformed input ({type(e).__name__}: {shown(str(e))}); nothing written")
    print(f"added {len(kept)} points ({len(new) - len(kept)} not confirmed again) to {path}")
    return 0


def _check(archive: list[ArchivedPoint], new: list[ArchivedPoint]) -> int:
    """``--check``: every archived point confirmed again; the run's confirmed points the archive lacks."""
    bad = 0
    for p in archive:
        try:
            ok, binding = confirmed(p)
        except Unplannable as e:
            ok, binding = False, str(e)
        if not ok:
            bad += 1
            print(f"{p.robot} {p.gait} D {p.D_m:g} m Tc {p.Tc_s:g} s: infeasible at 1 ms ({binding})")
    lacking = [p for p in new if confirmed(p)[0]]
    for p in lacking:
        print(f"{p.robot} {p.gait} D {p.D_m:g} m Tc {p.Tc_s:g} s: confirmed in the run, not archived")
    print(f"{len(archive)} archived points, {bad} infeasible, {len(lacking)} of the run missing")
    return 1 if bad or lacking else 0


if __name__ == "__main__":
    raise SystemExit(main())
