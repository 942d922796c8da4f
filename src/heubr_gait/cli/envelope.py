"""``heubr-envelope``: the step and speed frontier of gaits A, B and C under one set of joint limits.

For each gait and each cycle time Tc, the longest feasible step D to 1 cm (D a decision variable of the search,
the answer confirmed at 1 ms), the top speed with Tc a decision variable, and the frontier again with each
assumed limit scaled (:mod:`heubr_gait.envelope`). Writes
into ``DIR`` (default ``out/envelope``) ``envelope.json``, ``envelope.md`` and ``envelope.png``, and keeps a
cache in ``DIR/.cache`` (reused by a rerun with the same inputs and code). The units (a gait's frontier, a
sensitivity run) run in parallel on this machine's cores, or on a Dask cluster with ``--scheduler ADDRESS``;
both give identical results. ``--D VALUES`` gives the verdict at those step lengths instead (no frontier).

Exit status: 0 done; 1 the run failed for an outside reason (a killed worker process, a full disk); 2 bad
command line, grid, limit file or output folder; 3 the Dask scheduler cannot be reached; 130/143 interrupted.
The inputs are validated and the sweep bounded (:mod:`heubr_gait.inputs.validation`) before the output folder is
touched; the folder follows :class:`heubr_gait.io.files.OutputFolder`'s rules (``docs/cli.md``: locked for the
run, the new files staged and moved into place only when the run succeeds, envelope.json last).
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from heubr_gait.cli.common import (
    OneLineParser,
    add_force_split_arguments,
    add_robot_arguments,
    add_standard_arguments,
    fail,
    int_in_range,
    out_folder,
    robot_from_args,
    robot_in_folder,
    run_main,
    stderr_line,
)
from heubr_gait.cli.helptext import OUT_FOLDER_RULE, epilog
from heubr_gait.compiled import compile_kernels
from heubr_gait.exceptions import InvalidParameter
from heubr_gait.gaits import PACKAGE_LETTERS, gait_letters
from heubr_gait.inputs.validation import (
    ENVELOPE_TC_RANGE,
    FRONTIER_RESOLUTION_RANGE,
    MAX_GRID_VALUES,
    MAX_JOBS,
    check_cache_dir,
    check_envelope_grid,
    check_frontier_budget,
    check_samples_per_cycle,
    float_in_range,
    friction_arg,
)
from heubr_gait.io.files import InsidePath, OutputFolder
from heubr_gait.limits import limit_names
from heubr_gait.robots import load_limits

EXIT_OK, EXIT_BAD_INPUT, EXIT_NO_SCHEDULER = 0, 2, 3
PROG = "heubr-envelope"
REPORTS = ("envelope.json", "envelope.md", "envelope.png", "cot.png")


def _values(text: str) -> tuple[float, ...]:
    """``START:STOP:STEP`` (inclusive) or a comma list; may be empty (rejected later with the grid's error)."""
    text = text.strip()
    try:
        if ":" in text:
            parts = [float(x) for x in text.split(":")]
            if len(parts) != 3:
                raise argparse.ArgumentTypeError(f"{text!r}: a range is START:STOP:STEP")
            start, stop, step = parts
            if not (math.isfinite(step) and step > 0) or not (math.isfinite(start) and math.isfinite(stop)):
                raise argparse.ArgumentTypeError(f"{text!r}: STEP must be a finite number > 0")
            n = math.floor((stop - start) / step + 1e-9) + 1
            if n > MAX_GRID_VALUES:  # counted before any value is made: 0.2:0.8:1e-9 would be 6e8 values
                raise argparse.ArgumentTypeError(
                    f"{text!r} gives {n} values, more than the bound {MAX_GRID_VALUES}; use a larger STEP"
                )
            return tuple(round(start + i * step, 10) for i in range(max(n, 0)))
        values = tuple(float(x) for x in text.split(",") if x.strip())
        if len(values) > MAX_GRID_VALUES:
            raise argparse.ArgumentTypeError(f"{len(values)} values, more than the bound {MAX_GRID_VALUES}")
        return values
    except ValueError as e:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number, a comma list or START:STOP:STEP") from e


def _gaits(text: str) -> tuple[str, ...]:
    gaits = tuple(g.strip() for g in text.split(",") if g.strip())
    known = gait_letters()
    bad = [g for g in gaits if g not in known]
    if bad or not gaits:
        raise argparse.ArgumentTypeError(f"{text!r}: gaits are a comma list of {', '.join(known)}")
    return gaits


def build_parser() -> argparse.ArgumentParser:
    """The ``heubr-envelope`` command line (options, help, exit status)."""
    parser = OneLineParser(
        prog=PROG,
        description="How much further and faster does the toe joint let a robot (HEUBR_1 by default) walk? "
        f"For gaits {', '.join(gait_letters())} and every (D, Tc) of a grid, search the gait's free parameters for a "
        "cycle within every joint limit (the robot's URDF) and the ZMP margin; write envelope.json, envelope.md "
        "and envelope.png.",
        epilog=epilog("Exit status: 0 done, 2 bad command line, grid or limit file, 3 Dask scheduler unreachable."),
    )
    parser.add_argument(
        "--out",
        type=out_folder,
        default=Path("out/envelope"),
        metavar="DIR",
        help=f"output folder (default out/envelope); {OUT_FOLDER_RULE}",
    )
    parser.add_argument(
        "--D",
        dest="D",
        type=_values,
        metavar="VALUES",
        help="the verdict at these step lengths [m] in (0, 5] instead of the frontier (the frontier's point search "
        "at every (D, Tc)): START:STOP:STEP or a comma list of at most 200 values",
    )
    parser.add_argument(
        "--Tc",
        dest="Tc",
        type=_values,
        metavar="VALUES",
        help="cycle times [s] in [0.1, 10] of the frontier: START:STOP:STEP or a comma list of at most 200 "
        "values (default 0.6,0.8,1,1.25,1.5,2,2.5,3; --quick 0.6,1,2,3; scaled by sqrt(k) for another robot)",
    )
    parser.add_argument(
        "--resolution",
        type=float_in_range(*FRONTIER_RESOLUTION_RANGE, "m"),
        default=0.01,
        metavar="M",
        help="the frontier's resolution in D [m], 0.001 to 0.1 (default 0.01)",
    )
    parser.add_argument(
        "--sensitivity",
        metavar="LIMITS",
        help="comma list of the limits to scale ('toe_joint velocity', ..., 'zmp margin', 'friction'), 'none', "
        "or 'all' (every limit; default for HEUBR_1: toe velocity and effort, ankle position, ZMP margin; for "
        "another robot: every limit assumed for it, --quick its toe velocity and effort and the ZMP margin)",
    )
    parser.add_argument(
        "--scales",
        type=_values,
        default=(0.5, 1.5),
        metavar="VALUES",
        help="scales of each limit of the sensitivity, finite and > 0 (default 0.5,1.5)",
    )
    parser.add_argument(
        "--sensitivity-all-tc",
        action="store_true",
        help="re-run the sensitivity at every frontier Tc (default: the reference Tc and the top speed's "
        "neighbourhood)",
    )
    parser.add_argument(
        "--gaits", type=_gaits, default=gait_letters(), help=f"comma list (default {','.join(gait_letters())})"
    )
    add_robot_arguments(parser)  # its URDF gives the limits; the grid and H range scale by its leg (docs/envelope.md)
    parser.add_argument(
        "--quick",
        action="store_true",
        help="4 cycle times, a lighter search, no restarts, one continuation sweep, 4 sensitivity limits (what CI "
        "runs); with --D: the lighter search, default Tc 1,2,3 s",
    )
    parser.add_argument(
        "--no-cot",
        action="store_true",
        help="skip the cost-of-transport frontier (the least CoT and peak knee torque of each gait at every "
        "0.1 m/s up to its top speed, searched after its frontier; about a third of the default run's CPU time)",
    )
    parser.add_argument(
        "--limits",
        type=Path,
        metavar="FILE",
        help="TOML or JSON file overriding joint limits ([joints.<name>] lower, upper, velocity, "
        "effort), min_zmp_margin_m and friction; default: the URDF's limits, 10 mm, 0.8",
    )
    parser.add_argument(
        "--min-margin",
        type=float_in_range(0.0, 0.1, "m"),
        metavar="M",
        help="least ZMP margin [m], 0 to 0.1 (overrides the limit file; default 0.01)",
    )
    parser.add_argument(
        "--friction", type=friction_arg, metavar="MU", help="friction coefficient in (0, 10] (default 0.8)"
    )
    parser.add_argument(
        "--jobs",
        type=int_in_range(1, MAX_JOBS),
        metavar="N",
        help=f"local worker processes, 1 to {MAX_JOBS} (default: all cores)",
    )
    parser.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="run the rows on a Dask distributed scheduler (e.g. tcp://127.0.0.1:8786)",
    )
    parser.add_argument("--cache-dir", type=Path, metavar="DIR", help="per-row cache (default DIR/.cache)")
    parser.add_argument("--no-cache", action="store_true", help="neither read nor write the cache")
    add_force_split_arguments(parser, transition=False)
    add_standard_arguments(parser, "no progress on stderr")
    return parser


def run(args: argparse.Namespace) -> int:
    """Validate every input, sweep the frontiers and write the outputs into ``--out``; the exit status."""
    # at call time: keeps envelope out of the start-up of heubr-envelope
    from heubr_gait.envelope import (
        DEFAULT_D,
        DEFAULT_TC,
        QUICK_D,
        QUICK_SETTINGS,
        QUICK_TC,
        Grid,
        SearchSettings,
        search_box,
    )

    args.robot = robot_from_args(args)  # an unknown name or a bad --urdf fails here, before --out is touched
    if not args.robot.has_committed_urdf and args.scheduler is not None:  # Dask workers know robots by name only
        raise InvalidParameter("--scheduler", args.scheduler, "takes the package's robots only", fix="drop --urdf")
    added = [g for g in args.gaits if g not in PACKAGE_LETTERS]
    if added and args.scheduler is not None:  # Dask workers import the package afresh: its own gaits only
        raise InvalidParameter(
            "--gaits", ",".join(added), "a gait registered in this process only: Dask workers know the package's "
            f"gaits ({', '.join(PACKAGE_LETTERS)})", fix="drop --scheduler (local processes are forked with it)"
        )
    args.robot = robot_in_folder(args.robot)  # --urdf, a toe split: registered for the forked workers
    out: Path = args.out
    # Every input is validated, and the work bounded, before the output folder is touched.
    settings = dataclasses.replace(QUICK_SETTINGS if args.quick else SearchSettings(), force_split=args.force_split)
    limits = load_limits(args.limits, robot=args.robot)
    changes = {}
    if args.min_margin is not None:
        changes["min_zmp_margin_m"] = args.min_margin
    if args.friction is not None:
        changes["friction"] = args.friction
    if changes:
        limits = limits.replace(**changes)
    if args.cache_dir is not None:
        check_cache_dir(args.cache_dir)
    names = (*REPORTS, *([] if args.robot.has_committed_urdf else [args.robot.urdf_file]))
    if args.D is None:
        planned = _frontier_plan(args, settings)
        with OutputFolder(out, PROG, names) as folder:
            robot_in_folder(args.robot, folder.stage)  # a planar URDF not committed goes beside the reports
            return _frontier(args, limits, planned, folder)
    box = search_box(args.robot, QUICK_D if args.quick else DEFAULT_D, QUICK_TC if args.quick else DEFAULT_TC, settings)
    args.reference_Tc = box.reference_Tc
    grid = Grid(args.D, args.Tc if args.Tc is not None else box.Tc, args.gaits)
    settings = box.settings
    check_envelope_grid(grid.D, grid.Tc, grid.gaits, settings.confirm_dt)
    with OutputFolder(out, PROG, names) as folder:
        robot_in_folder(args.robot, folder.stage)
        return _points(args, grid, limits, settings, folder)


def _sensitivity_limits(args: argparse.Namespace) -> tuple[str, ...]:
    # at call time: keeps envelope out of the start-up of heubr-envelope
    from heubr_gait.envelope import default_sensitivity

    text = args.sensitivity
    if text is None:
        return default_sensitivity(args.robot, args.quick)
    text = text.strip()
    if text == "none":
        return ()
    if text == "all":
        return limit_names()
    names = tuple(x.strip() for x in text.split(",") if x.strip())
    for name in names:
        if name not in limit_names():
            raise InvalidParameter("--sensitivity", name, f"must be among {list(limit_names())}, 'all' or 'none'")
    return names


def _frontier_plan(args: argparse.Namespace, settings: Any) -> tuple[Any, Any, Any]:
    """The frontier's plan, search settings and bracket, validated and bounded (before any work)."""
    # at call time: keeps envelope out of the start-up of heubr-envelope
    from heubr_gait.envelope import (
        DEFAULT_FRONTIER_TC,
        QUICK_BRACKET,
        QUICK_FRONTIER_TC,
        BracketSettings,
        FrontierPlan,
        search_box,
    )

    box = search_box(args.robot, (), QUICK_FRONTIER_TC if args.quick else DEFAULT_FRONTIER_TC, settings)
    settings = box.settings
    tcs = args.Tc if args.Tc is not None else box.Tc
    for x in tcs:
        if not ENVELOPE_TC_RANGE[0] <= x <= ENVELOPE_TC_RANGE[1]:
            raise InvalidParameter(
                "--Tc", x, f"{ENVELOPE_TC_RANGE[0]:g} <= Tc <= {ENVELOPE_TC_RANGE[1]:g} s", fix="drop it from --Tc"
            )
        check_samples_per_cycle(x, settings.confirm_dt, field="confirm_dt")
    plan = FrontierPlan(
        tuple(tcs),
        args.gaits,
        _sensitivity_limits(args),
        tuple(args.scales),
        bool(args.sensitivity_all_tc),
        box.reference_Tc,
        None if args.no_cot else _cost_settings(args),
    )
    bracket = (QUICK_BRACKET if args.quick else BracketSettings()).scaled(box.scale_k)
    bracket = dataclasses.replace(bracket, resolution_m=args.resolution)
    # the worst case: every frontier entry (the grid's, the top speed's, the archived cycle times inside the
    # grid) and every sensitivity entry at its own bound, given to the check as entries x their mean bound
    per_gait = len(plan.Tc) + 1 + _archived_extra(args.robot.name, plan)
    sens = len(plan.variants) * min(per_gait, per_gait if plan.sensitivity_all_tc else 4)
    point = 3 + settings.population * (2 * settings.generations + 1)
    total = per_gait * bracket.entry_evaluations(point) + sens * bracket.entry_evaluations(point, sensitivity=True)
    check_frontier_budget(
        len(plan.Tc), len(plan.gaits), len(plan.variants), 1, math.ceil(total / (per_gait + sens)), 1,
        None if plan.sensitivity_all_tc else 4,  # sensitivity_tcs: the reference and the top speed's 3
    )  # fmt: skip
    return plan, settings, bracket


def _archived_extra(robot_name: str, plan: Any) -> int:
    """The most archived cycle times of one gait inside the plan's range that are not the plan's: extra entries."""
    # at call time: keeps envelope out of the start-up of heubr-envelope
    from heubr_gait.envelope import load_archive

    # at call time: keeps envelope.archive out of the start-up of heubr-envelope
    from heubr_gait.envelope.archive import points_for

    archive, lo, hi = load_archive(), plan.Tc[0], plan.Tc[-1]
    extra = [
        {p.Tc_s for p in points_for(archive, robot_name, g) if lo <= p.Tc_s <= hi} - set(plan.Tc) for g in plan.gaits
    ]
    return max((len(x) for x in extra), default=0)


def _cost_settings(args: argparse.Namespace) -> Any:
    """The cost-of-transport search as for HEUBR_1 (the cost frontier scales it to the robot itself)."""
    # at call time: keeps envelope out of the start-up of heubr-envelope
    from heubr_gait.envelope import SearchSettings

    # at call time: keeps envelope.cost out of the start-up of heubr-envelope
    from heubr_gait.envelope.cost import (
        QUICK_COST_SETTINGS,
        CostSettings,
    )

    base = QUICK_COST_SETTINGS if args.quick else CostSettings()
    return dataclasses.replace(base, search=dataclasses.replace(SearchSettings(), force_split=args.force_split))


def _cache(args: argparse.Namespace, folder: Any) -> Any:
    """The cache: ``--cache-dir`` (opened as named), else ``DIR/.cache`` (refused if it is a link or a file).

    Nothing below either is followed (:class:`heubr_gait.io.files.InsidePath`); None with ``--no-cache``.
    """
    if args.no_cache:
        return None
    return InsidePath(args.cache_dir) if args.cache_dir is not None else folder.cache()


def _frontier(args: argparse.Namespace, limits: Any, planned: tuple[Any, Any, Any], folder: Any) -> int:
    # at call time: keeps envelope out of the start-up of heubr-envelope
    from heubr_gait.envelope import (
        FrontierSearch,
        RunOptions,
        run_frontier,
    )

    # at call time: keeps reports.envelope out of the start-up of heubr-envelope
    from heubr_gait.reports.envelope import write_reports

    plan, settings, bracket = planned
    out = folder.path
    cache = _cache(args, folder)
    start = time.perf_counter()

    def line(message: str) -> None:
        if not args.quiet:
            stderr_line(f"{PROG}: {message} ({time.perf_counter() - start:.0f} s)")

    say = None if args.quiet else line

    compile_kernels(line)  # the cold-start line and one per kernel, when the cache lacks any
    env = run_frontier(
        plan,
        FrontierSearch(limits, settings, bracket, args.robot.name),
        RunOptions(jobs=args.jobs, scheduler=args.scheduler, cache_dir=cache, on_unit=say),
    )
    wall = time.perf_counter() - start
    extra = {"model": args.robot.report_model(), "run": {"wall_s": wall, "scheduler": args.scheduler,
             "quick": bool(args.quick)}}  # fmt: skip
    write_reports(env, folder.stage, extra, wall)
    folder.publish(last="envelope.json")
    if not args.quiet:
        for g, f in env.gaits.items():
            top = f.top_speed()
            stderr_line(
                f"gait {g}: longest step at Tc = {env.reference_Tc:g} s {f.max_D_at(env.reference_Tc)}, top speed "
                + (f"{top.speed_mps:.3f} m/s ({top.max_D_m} m, {top.Tc:g} s)" if top else "none")
            )
        stderr_line(f"done in {wall:.0f} s: {out / 'envelope.md'}")
    return EXIT_OK


def _points(args: argparse.Namespace, grid: Any, limits: Any, settings: Any, folder: Any) -> int:
    # at call time: keeps envelope out of the start-up of heubr-envelope
    from heubr_gait.envelope import (
        FrontierSearch,
        RunOptions,
        run_points,
    )

    # at call time: keeps reports.envelope out of the start-up of heubr-envelope
    from heubr_gait.reports.envelope import write_reports

    out = folder.path
    cache = _cache(args, folder)
    start = time.perf_counter()
    bar = None
    if not args.quiet:
        # at call time: keeps tqdm out of the start-up of heubr-envelope
        from tqdm import tqdm

        bar = tqdm(total=grid.n_points, unit="point", desc=PROG, file=sys.stderr, smoothing=0.1)
    try:
        on_row = (lambda _label: bar.update(len(grid.D))) if bar is not None else None
        options = RunOptions(jobs=args.jobs, scheduler=args.scheduler, cache_dir=cache, on_unit=on_row)
        envelope = run_points(grid, FrontierSearch(limits, settings, robot_name=args.robot.name), options,
                              args.reference_Tc)  # fmt: skip
    finally:
        if bar is not None:
            bar.close()
    wall = time.perf_counter() - start
    extra = {"model": args.robot.report_model(), "run": {"wall_s": wall, "scheduler": args.scheduler,
             "quick": bool(args.quick)}}  # fmt: skip
    write_reports(envelope, folder.stage, extra, wall)
    folder.publish(last="envelope.json")
    if not args.quiet:
        for g in grid.gaits:
            best = envelope.max_speed(g)
            top = f"{best.speed_mps:.3f} m/s" if best else "none"
            stderr_line(
                f"gait {g}: {len(envelope.feasible(g))}/{len(envelope.points[g])} feasible, longest step at "
                f"Tc = {envelope.reference_Tc:g} s {envelope.max_D_at(g)}, top speed {top}"
            )
        stderr_line(f"done in {wall:.0f} s: {out / 'envelope.md'}")
    return EXIT_OK


def _run_or_no_scheduler(args: argparse.Namespace) -> int:
    # at call time: keeps envelope out of the start-up of heubr-envelope
    from heubr_gait.envelope import SchedulerUnavailable

    try:
        return run(args)
    except SchedulerUnavailable as e:
        return fail(PROG, EXIT_NO_SCHEDULER, str(e))


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``heubr-envelope``: parse ``argv`` (``sys.argv`` if None), run; the exit status."""
    args = build_parser().parse_args(argv)
    return run_main(PROG, _run_or_no_scheduler, args)


if __name__ == "__main__":
    raise SystemExit(main())
