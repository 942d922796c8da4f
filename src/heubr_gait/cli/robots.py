"""``compare_robots``: what a driven toe buys every robot: its paper cases, CoT and step and speed frontier.

Writes into ``DIR`` (default ``out/robots``)::

    robots.json  robots.md  robots.png

(:mod:`heubr_gait.studies.robot_comparison`, :mod:`heubr_gait.reports.robots`). The
frontiers' cache is ``DIR/.cache/<robot>`` (``--no-cache`` to skip it). A robot part that fails (its cases,
one gait's frontier or CoT) is reported in the table and robots.json (``"failures"``) and the others go on.
Exit status: 0 done (also with failed parts); 1 the run failed for an outside reason; 2 bad command line
(an unknown robot: one line listing the known ones) or output folder; 130/143 interrupted. The output
folder follows :class:`heubr_gait.io.files.OutputFolder`'s rules; the new files are staged and moved into
place only when the run succeeds, ``robots.json`` last.
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from heubr_gait.analysis.cases import scaled_paper_cases
from heubr_gait.cli.common import (
    EXIT_OK,
    OneLineParser,
    Progress,
    add_force_split_arguments,
    add_standard_arguments,
    for_case,
    out_folder,
    run_main,
)
from heubr_gait.cli.envelope import _gaits, _values
from heubr_gait.cli.helptext import OUT_FOLDER_RULE, epilog
from heubr_gait.envelope.cost import frontier_speeds, search_ranges, speed_bound_mps
from heubr_gait.exceptions import InvalidParameter
from heubr_gait.gaits import gait_letters
from heubr_gait.inputs.validation import MAX_JOBS, check_samples_per_cycle, friction_arg, int_in_range, positive_float
from heubr_gait.io.files import OutputFolder
from heubr_gait.robots import robot, robot_names
from heubr_gait.studies.robot_comparison_settings import (
    COMMON_SPEED_MPS,
    COT_SPEEDS,
    DEFAULT_JOBS,
    FULL_TC,
    QUICK_TC,
    ComparisonSettings,
    cot_speeds,
    envelope_plan,
)

PROG = "compare_robots"
REPORTS = ("robots.json", "robots.md", "robots.png")


def _names(text: str) -> tuple[str, ...]:
    return tuple(n.strip() for n in text.split(",") if n.strip())


def build_parser() -> argparse.ArgumentParser:
    """The ``compare_robots`` command line (options, help, exit status)."""
    parser = OneLineParser(
        prog=PROG,
        description="What would an actively driven toe buy each robot, under its own actuators? For every robot: "
        "the paper's four cases through heubr-compare-gaits' code path, the cost-of-transport frontier at "
        "Froude-scaled speeds and the step and speed frontier under its own URDF's limits; writes robots.json, "
        "robots.md and robots.png.",
        epilog=epilog(
            "Exit status: 0 done (a robot part that failed is reported), 2 bad command line (an unknown robot "
            "lists the known ones).",
            "robots.md",
        ),
    )
    parser.add_argument(
        "--out",
        type=out_folder,
        default=Path("out/robots"),
        metavar="DIR",
        help=f"output folder (default out/robots); {OUT_FOLDER_RULE}",
    )
    parser.add_argument(
        "--robots",
        type=_names,
        default=robot_names(),
        metavar="LIST",
        help=f"comma list of robots among {','.join(robot_names())} (default all)",
    )
    parser.add_argument(
        "--quick",
        action="store_true",
        help=f"lighter: frontier at {','.join(f'{t:g}' for t in QUICK_TC)} s (scaled), the quick CoT search",
    )
    parser.add_argument(
        "--dt", type=positive_float, default=1e-3, metavar="S", help="sampling step of the cases [s] (default 0.001)"
    )
    parser.add_argument("--friction", type=friction_arg, default=0.8, metavar="MU", help="friction (default 0.8)")
    parser.add_argument(
        "--envelope-Tc",
        type=_values,
        metavar="VALUES",
        help="HEUBR_1's frontier cycle times [s], scaled by sqrt(k) per robot (default "
        f"{','.join(f'{t:g}' for t in FULL_TC)}; --quick {','.join(f'{t:g}' for t in QUICK_TC)})",
    )
    parser.add_argument(
        "--cot-speeds",
        type=_values,
        metavar="VALUES",
        help="HEUBR_1's cost-of-transport speeds [m/s], scaled by sqrt(k) per robot; must hold 0.25, the common "
        f"speed (default {','.join(f'{v:g}' for v in COT_SPEEDS)})",
    )
    parser.add_argument(
        "--gaits", type=_gaits, default=gait_letters(), help=f"gaits (default {','.join(gait_letters())})"
    )
    parser.add_argument(
        "--jobs", type=int_in_range(1, MAX_JOBS), metavar="N", help=f"worker processes (default {DEFAULT_JOBS})"
    )
    parser.add_argument("--no-cache", action="store_true", help="neither read nor write the frontiers' cache")
    add_force_split_arguments(parser, transition=False)
    add_standard_arguments(parser)
    return parser


def validate(args: argparse.Namespace) -> Any:
    """The run's :class:`ComparisonSettings`, every input checked before anything runs.

    Raises:
        UnknownRobot, InvalidParameter: an unknown robot, a bad ``--dt``, cycle time or speed.
    """
    # at call time: keeps studies.robot_comparison out of the start-up of compare_robots
    from heubr_gait.studies.robot_comparison import check_robot_names


    robots = check_robot_names(args.robots)  # an unknown name fails here, before --out is touched
    speeds = args.cot_speeds
    if speeds is not None and COMMON_SPEED_MPS not in speeds:
        raise InvalidParameter("--cot-speeds", ",".join(f"{v:g}" for v in speeds),
                               f"must hold the common speed {COMMON_SPEED_MPS:g} m/s", fix="add it")  # fmt: skip
    settings = ComparisonSettings.preset(
        robots, args.quick, dt=args.dt, friction=args.friction, force_split=args.force_split, gaits=args.gaits,
        envelope_Tc=None if args.envelope_Tc is None else tuple(args.envelope_Tc),
        cot_speeds=None if speeds is None else tuple(speeds),
    )  # fmt: skip
    for name in robots:
        try:  # every case with this dt: a valid case, and its samples bounded
            cases = scaled_paper_cases(robot(name), {"dt": args.dt})
        except InvalidParameter as e:
            if e.field == "dt":
                raise
            cases = []  # the robot's cases fail whatever the command line: the run reports it
        for case in cases:
            with for_case(f"{case.name} ({name})"):
                check_samples_per_cycle(case.params.Tc, args.dt, field="--dt")
        envelope_plan(name, settings)  # the frontier's cycle times, validated
        D_range, Tc_range, _ = search_ranges(robot(name), settings.cot)
        scaled = cot_speeds(name, settings)[0]
        try:
            frontier_speeds(scaled, None, speed_bound_mps(D_range, Tc_range))
        except InvalidParameter as e:
            given = ",".join(f"{v:g}" for v in settings.cot_speeds)
            bound = f"on {robot(name).title} a speed of {e.value} m/s (HEUBR_1's times sqrt(k)): {e.bound}"
            raise InvalidParameter("--cot-speeds", given, bound, fix="give slower speeds") from None
    return settings


def run(args: argparse.Namespace) -> int:
    """Validate every input, compare the robots and write the outputs into ``--out``; the exit status."""
    # at call time: keeps reports.robots out of the start-up of compare_robots
    from heubr_gait.reports.robots import write_robots_reports

    # at call time: keeps studies.robot_comparison out of the start-up of compare_robots
    from heubr_gait.studies.robot_comparison import compare_robots

    settings = validate(args)
    out: Path = args.out
    with OutputFolder(out, PROG, REPORTS) as folder:
        progress = Progress(args.quiet)
        cache = None
        if not args.no_cache:  # DIR/.cache and each robot's folder in it: real folders or absent, never links
            cache = folder.cache()
            for name in settings.robots:
                folder.cache(name)
        data = compare_robots(settings, jobs=args.jobs, cache_dir=cache, progress=progress)
        data["run"]["wall_s"] = progress.elapsed_s
        progress("robots.png")
        write_robots_reports(data, folder.stage)
        folder.publish(last="robots.json")
        run = data["run"]
        progress(f"done in {time.strftime('%M:%S', time.gmtime(run['wall_s']))} ({run['cpu_s']:.0f} s CPU, "
                 f"{run['failures']} failed parts): {out / 'robots.md'}")  # fmt: skip
    return EXIT_OK


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``compare_robots``: parse ``argv`` (``sys.argv`` if None), run; the exit status."""
    args = build_parser().parse_args(argv)
    return run_main(PROG, run, args)


if __name__ == "__main__":
    raise SystemExit(main())
