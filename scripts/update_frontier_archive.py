#!/usr/bin/env python3
"""Add a frontier run's confirmed points to the archive, or check the archive (``--check``).

    PYTHONPATH=src python scripts/update_frontier_archive.py --from out/envelope   # add the run's points
    PYTHONPATH=src python scripts/update_frontier_archive.py --from-cost out/cot/cot.json  # a CoT run's fastest
    PYTHONPATH=src python scripts/update_frontier_archive.py --check              # confirm every point at 1 ms

A run's frontier points (each entry's ``params`` at its ``max_D_m``) are added when the run used the robot's
URDF limits as they are (10 mm ZMP margin, friction 0.8; another ``--limits`` is refused) and no archived point
of the same robot and gait at the same cycle time is as long. ``--from-cost FILE`` adds each gait's fastest
point of a cost-of-transport run (``cot.json`` of ``scripts/cost_frontier.py``, or an ``envelope.json`` with
its ``cot_frontier``), confirmed again at 1 ms against the robot's URDF limits. ``--check`` runs every archived
point through ``run_case`` at 1 ms against its robot's URDF limits and exits 1 (one line per failing point) if
one fails; with ``--from``, also if the run has a confirmed point the archive lacks. Exit 2: bad command line or file.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from heubr_gait.analysis.comparison import Case, run_case
from heubr_gait.analysis.limits import check_case_result, limits_from_urdf
from heubr_gait.cli.helptext import more_in_docs
from heubr_gait.envelope.archive import (
    ArchivedPoint,
    ArchiveError,
    archive_text,
    default_archive_path,
    load_archive,
)
from heubr_gait.exceptions import HeubrGaitError
from heubr_gait.planning.gait_params import GaitParameters
from heubr_gait.robots import robot

MAX_RUN_BYTES = 200_000_000
"""A run's envelope.json is refused beyond this size."""


def confirmed(p: ArchivedPoint) -> tuple[bool, str]:
    """The point run through ``run_case`` at 1 ms against its robot's URDF limits: (holds, binding limit)."""
    r = robot(p.robot)
    limits = limits_from_urdf(robot=r)
    result = run_case(Case(f"{p.gait}_archived", p.gait, p.params.replace(dt=1e-3)), dt=1e-3,
                      friction=limits.friction, robot=r)  # fmt: skip
    check = check_case_result(result, limits)
    return check.feasible, check.binding or ""


def read_run(path: Path) -> dict:
    """The JSON object of a run's file ``path`` (bounded in size; anything else is an ``ArchiveError``)."""
    try:
        if path.stat().st_size > MAX_RUN_BYTES:
            raise ArchiveError(str(path), f"larger than {MAX_RUN_BYTES} bytes")
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, RecursionError) as e:
        raise ArchiveError(str(path), f"cannot be read ({e})") from e
    if not isinstance(data, dict):
        raise ArchiveError(str(path), "is not a JSON object (an envelope.json or cot.json)")
    return data


def run_points(folder: Path) -> list[ArchivedPoint]:
    """The confirmed frontier points of the run in ``folder`` (its ``envelope.json``)."""
    path = folder / "envelope.json"
    data = read_run(path)
    name = data["robot"]
    default = limits_from_urdf(robot=robot(name))
    if data["limits"]["min_zmp_margin_m"] != default.min_zmp_margin_m or data["limits"]["friction"] != default.friction:
        raise ArchiveError(str(path), "the run's ZMP margin or friction are not the URDF defaults; not archived")
    for joint, lim in default.joints.items():
        given = data["limits"]["joints"][joint]
        if (given["lower"], given["upper"], given["velocity"], given["effort"]) != (
            lim.lower_rad,
            lim.upper_rad,
            lim.velocity_radps,
            lim.effort_nm,
        ):
            raise ArchiveError(str(path), f"the run's limits of {joint} are not the URDF's; not archived")
    out = []
    for gait, g in data["gaits"].items():
        for entry in g["frontier"]:
            if entry["max_D_m"] is not None and entry["params"] is not None:
                params = GaitParameters(**entry["params"])
                out.append(ArchivedPoint(gait, entry["max_D_m"], entry["Tc"], params, name))
    return out


def cost_points(path: Path, robot_name: str = "heubr1") -> list[ArchivedPoint]:
    """Each gait's fastest cost-of-transport point of the run file ``path`` (its step and cycle time)."""
    data = read_run(path)
    name = data.get("robot", robot_name)
    out = []
    for gait, g in data["gaits"].items():
        points = g.get("cot_frontier") or []
        if points:
            fastest = max(points, key=lambda p: p["speed_mps"])
            params = GaitParameters(**fastest["params"])
            out.append(ArchivedPoint(gait, params.D, params.Tc, params, name))
    return out


def missing(archive: list[ArchivedPoint], new: list[ArchivedPoint]) -> list[ArchivedPoint]:
    """The new points no archived point of the same robot, gait and cycle time is as long as."""
    return [
        p for p in new
        if not any(a.robot == p.robot and a.gait == p.gait and abs(a.Tc_s - p.Tc_s) < 1e-9 and a.D_m >= p.D_m - 1e-9
                   for a in archive)
    ]  # fmt: skip


def main(argv: list[str] | None = None) -> int:
    """Parse, add or check; the exit status."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0], epilog=more_in_docs("envelope.md"))
    parser.add_argument("--from", dest="run", type=Path, metavar="DIR", help="a heubr-envelope output folder")
    parser.add_argument(
        "--from-cost", dest="cost", type=Path, metavar="FILE",
        help="a cost-of-transport run (cot.json, or envelope.json): each gait's fastest point",
    )  # fmt: skip
    parser.add_argument("--robot", default="heubr1", help="the robot of a cot.json (default heubr1)")
    parser.add_argument("--check", action="store_true", help="confirm every archived point at 1 ms; write nothing")
    parser.add_argument("--archive", type=Path, default=None, help="the archive file (default: the committed one)")
    args = parser.parse_args(argv)
    path = args.archive or default_archive_path()
    try:
        robot(args.robot)  # a known robot name, or one line and exit 2
        archive = list(load_archive(path))
        new = missing(archive, run_points(args.run)) if args.run is not None else []
        if args.cost is not None:
            new += missing(archive + new, cost_points(args.cost, args.robot))
    except (HeubrGaitError, KeyError, TypeError, ValueError) as e:
        print(f"update_frontier_archive: error: {e}", file=sys.stderr)
        return 2
    if args.check:
        bad = 0
        for p in archive:
            ok, binding = confirmed(p)
            if not ok:
                bad += 1
                print(f"{p.robot} {p.gait} D {p.D_m:g} m Tc {p.Tc_s:g} s: infeasible at 1 ms ({binding})")
        for p in new:
            print(f"{p.robot} {p.gait} D {p.D_m:g} m Tc {p.Tc_s:g} s: confirmed in the run, not archived")
        print(f"{len(archive)} archived points, {bad} infeasible, {len(new)} of the run missing")
        return 1 if bad or new else 0
    if args.run is None and args.cost is None:
        parser.error("give --from DIR or --from-cost FILE (a run to add) or --check")
    kept = [p for p in new if confirmed(p)[0]]
    path.write_text(archive_text(archive + kept), encoding="utf-8")
    print(f"added {len(kept)} points ({len(new) - len(kept)} not confirmed again) to {path}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
