"""``compare_robots``: every robot, the scaled paper cases and the ``--quick`` envelope under its own limits.

Writes into ``DIR`` (default ``out/robots``)::

    robots.json  robots.md  robots.png

(:mod:`heubr_gait.analysis.robot_comparison`). The envelopes' (the ``--quick``
frontier's) cache is ``DIR/.cache/<robot>`` (``--no-cache`` to skip it). Exit status: 0 done; 1 the
run failed for an outside reason; 2 bad command line (an unknown robot: one
line listing the known ones) or output folder; 130/143 interrupted. The output
folder follows :class:`heubr_gait.io.files.OutputFolder`'s rules; the new files
are staged and moved into place only when the run succeeds, ``robots.json`` last.
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Sequence
from pathlib import Path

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
from heubr_gait.io.inputs import MAX_JOBS, friction_arg, int_in_range, positive_float

PROG = "compare_robots"
REPORTS = ("robots.json", "robots.md", "robots.png")


def _names(text: str) -> tuple[str, ...]:
    return tuple(n.strip() for n in text.split(",") if n.strip())


def build_parser() -> argparse.ArgumentParser:
    """The ``compare_robots`` command line (options, help, exit status)."""
    from heubr_gait.robots import robot_names

    DEFAULT_ROBOTS = ("heubr1", "talos", "g1")  # the automatically reduced ones do not all walk the scaled cases

    parser = OneLineParser(
        prog=PROG,
        description="What would an actively driven toe buy each robot, under its own actuators? For every robot "
        "(HEUBR_1, Talos, G1): the paper's four cases scaled to its leg through heubr-compare-gaits' code path, and "
        "the --quick step and speed frontier under its own URDF's limits; writes robots.json, robots.md and "
        "robots.png.",
        epilog="Exit status: 0 done, 2 bad command line (an unknown robot lists the known ones).",
    )
    parser.add_argument(
        "--out",
        type=out_folder,
        default=Path("out/robots"),
        metavar="DIR",
        help="output folder (default out/robots); created if missing; a folder holding other files is refused "
        "(docs/outputs.md)",
    )
    parser.add_argument(
        "--robots",
        type=_names,
        default=DEFAULT_ROBOTS,
        metavar="LIST",
        help=f"comma list of robots among {','.join(robot_names())} (default {','.join(DEFAULT_ROBOTS)})",
    )
    parser.add_argument(
        "--dt", type=positive_float, default=1e-3, metavar="S", help="sampling step of the cases [s] (default 0.001)"
    )
    parser.add_argument("--friction", type=friction_arg, default=0.8, metavar="MU", help="friction (default 0.8)")
    parser.add_argument(
        "--envelope-Tc",
        type=_values,
        metavar="VALUES",
        help="HEUBR_1's frontier cycle times [s], scaled by sqrt(k) per robot (default --quick's 0.6,1,2,3)",
    )
    parser.add_argument("--gaits", type=_gaits, default=("A", "B", "C"), help="envelope gaits (default A,B,C)")
    parser.add_argument(
        "--jobs", type=int_in_range(1, MAX_JOBS), metavar="N", help="local worker processes (default: all cores)"
    )
    parser.add_argument("--no-cache", action="store_true", help="neither read nor write the envelopes' cache")
    add_force_split_arguments(parser, transition=False)
    add_standard_arguments(parser)
    return parser


def run(args: argparse.Namespace) -> int:
    """Validate every input, compare the robots and write the outputs into ``--out``; the exit status."""
    from heubr_gait.analysis.cases import scaled_paper_cases
    from heubr_gait.analysis.robot_comparison import (
        ComparisonSettings,
        check_robot_names,
        compare_robots,
        envelope_plan,
        write_robots_reports,
    )
    from heubr_gait.envelope import QUICK_FRONTIER_TC
    from heubr_gait.io.files import OutputFolder
    from heubr_gait.io.inputs import check_samples_per_cycle
    from heubr_gait.robots import robot

    robots = check_robot_names(args.robots)  # an unknown name fails here, before --out is touched
    settings = ComparisonSettings(
        robots=robots,
        dt=args.dt,
        friction=args.friction,
        force_split=args.force_split,
        envelope_Tc=tuple(args.envelope_Tc or QUICK_FRONTIER_TC),
        gaits=args.gaits,
    )
    for name in robots:  # every case with this dt: a valid case, and its samples bounded
        for case in scaled_paper_cases(robot(name), {"dt": args.dt}):
            with for_case(f"{case.name} ({name})"):
                check_samples_per_cycle(case.params.Tc, args.dt, field="--dt")
        envelope_plan(name, settings)  # the envelope's cycle times, validated
    out: Path = args.out
    with OutputFolder(out, PROG, REPORTS) as folder:
        progress = Progress(args.quiet)
        data = compare_robots(settings, jobs=args.jobs, cache_dir=None if args.no_cache else out / ".cache",
                              progress=progress)  # fmt: skip
        wall = progress.elapsed_s
        data["run"] = {"wall_s": wall}
        progress("robots.png")
        write_robots_reports(data, folder.stage, wall)
        folder.publish(last="robots.json")
        progress(f"done in {time.strftime('%M:%S', time.gmtime(wall))}: {out / 'robots.md'}")
    return EXIT_OK


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``compare_robots``: parse ``argv`` (``sys.argv`` if None), run; the exit status."""
    args = build_parser().parse_args(argv)
    return run_main(PROG, run, args)


if __name__ == "__main__":
    raise SystemExit(main())
