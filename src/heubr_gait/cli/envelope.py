"""``envelope``: the step and speed envelope of gaits A, B and C under one set of joint limits.

For each gait, every (D, Tc) of a grid is searched for a cycle that is
reachable, stable with the ZMP margin and within every limit
(:mod:`heubr_gait.envelope`). Writes into ``DIR`` (default ``out/envelope``)::

    envelope.json  envelope.md  envelope.png

and keeps a per-row cache in ``DIR/.cache`` (a rerun with the same inputs and
code is instant). Rows run in parallel on this machine's cores, or on a Dask
cluster with ``--scheduler ADDRESS``; both give identical results.

Exit status: 0 done; 2 bad command line, grid or limit file; 3 the Dask
scheduler cannot be reached. The output folder is locked for the run (a second
run into it is refused, "in use", exit 2). On failure no envelope.json is left:
an old one is removed first, the inputs are validated and the sweep bounded
(:mod:`heubr_gait.inputs`) before any work, and the new files are written
atomically, envelope.json last.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from heubr_gait.cli.common import OneLineParser, add_force_split_arguments, fail, int_in_range, run_main
from heubr_gait.inputs import MAX_GRID_VALUES, MAX_JOBS, float_in_range, friction_arg

EXIT_OK, EXIT_BAD_INPUT, EXIT_NO_SCHEDULER = 0, 2, 3
PROG = "envelope"
REPORTS = ("envelope.json", "envelope.md")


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
    bad = [g for g in gaits if g not in ("A", "B", "C")]
    if bad or not gaits:
        raise argparse.ArgumentTypeError(f"{text!r}: gaits are a comma list of A, B, C")
    return gaits


def build_parser() -> argparse.ArgumentParser:
    parser = OneLineParser(
        prog=PROG,
        description="How much further and faster does the toe joint let a robot (HEUBR_1 by default) walk? "
        "For gaits A, B, C and every (D, Tc) of a grid, search the gait's free parameters for a cycle "
        "within every joint limit (the robot's URDF) and the ZMP margin; write envelope.json, envelope.md "
        "and envelope.png.",
        epilog="Exit status: 0 done, 2 bad command line, grid or limit file, 3 Dask scheduler unreachable.",
    )
    parser.add_argument(
        "--out",
        type=Path,
        default=Path("out/envelope"),
        metavar="DIR",
        help="output folder (default out/envelope); created if missing",
    )
    parser.add_argument(
        "--D",
        dest="D",
        type=_values,
        metavar="VALUES",
        help="step lengths [m] in (0, 5]: START:STOP:STEP or a comma list of at most 200 values (default 0.2:0.8:0.05)",
    )
    parser.add_argument(
        "--Tc",
        dest="Tc",
        type=_values,
        metavar="VALUES",
        help="cycle times [s] in [0.1, 10]: START:STOP:STEP or a comma list of at most 200 values "
        "(default 0.8,1,1.25,1.5,2,2.5,3); at most 1000 (gait, D, Tc) points per sweep",
    )
    parser.add_argument("--gaits", type=_gaits, default=("A", "B", "C"), help="comma list (default A,B,C)")
    parser.add_argument(
        "--robot",
        default="heubr1",
        metavar="NAME",
        help="the robot: heubr1 (default), talos or g1 (docs/robots.md); its URDF gives the limits, and for "
        "another robot than heubr1 the default grid and the H range are HEUBR_1's scaled by its leg length "
        "(D and H by k, Tc by sqrt(k); docs/envelope.md)",
    )
    parser.add_argument(
        "--quick",
        action="store_true",
        help="coarse grid (D 0.2,0.4,0.6,0.8; Tc 1,2,3; scaled for another robot) and a lighter search, for CI",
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
    parser.add_argument("--quiet", action="store_true", help="no progress bar on stderr")
    return parser


def run(args: argparse.Namespace) -> int:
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
    from heubr_gait.files import OutputFolder
    from heubr_gait.inputs import check_cache_dir, check_envelope_grid
    from heubr_gait.limits import load_limits
    from heubr_gait.robots import robot

    args.robot = robot(args.robot)  # an unknown name fails here, before --out is touched
    out: Path = args.out
    folder = OutputFolder(out, REPORTS)  # locked for the run; old reports removed even if the input is bad
    with folder:
        # Every input is validated, and the work bounded, before anything is computed.
        settings = dataclasses.replace(QUICK_SETTINGS if args.quick else SearchSettings(), force_split=args.force_split)
        box = search_box(
            args.robot, QUICK_D if args.quick else DEFAULT_D, QUICK_TC if args.quick else DEFAULT_TC, settings
        )
        args.reference_Tc = box.reference_Tc
        grid = Grid(
            args.D if args.D is not None else box.D,
            args.Tc if args.Tc is not None else box.Tc,
            args.gaits,
        )
        settings = box.settings
        check_envelope_grid(grid.D, grid.Tc, grid.gaits, settings.confirm_dt)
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
        return _sweep(args, grid, limits, settings, out)


def _sweep(args: argparse.Namespace, grid: Any, limits: Any, settings: Any, out: Path) -> int:
    from heubr_gait.envelope import envelope_markdown, run_envelope, write_figure
    from heubr_gait.files import write_atomic

    cache = None if args.no_cache else (args.cache_dir or out / ".cache")

    start = time.perf_counter()
    bar = None
    if not args.quiet:
        from tqdm import tqdm

        bar = tqdm(total=grid.n_points, unit="point", desc=PROG, file=sys.stderr, smoothing=0.1)
    try:
        envelope = run_envelope(
            grid,
            limits,
            settings,
            jobs=args.jobs,
            scheduler=args.scheduler,
            cache_dir=cache,
            on_row=bar.update if bar is not None else None,
            robot_name=args.robot.name,
            reference_Tc=args.reference_Tc,
        )
    finally:
        if bar is not None:
            bar.close()
    wall = time.perf_counter() - start
    write_figure(envelope, out / "envelope.png")
    write_atomic(out / "envelope.md", envelope_markdown(envelope, "envelope.png", wall))
    data = envelope.to_dict()
    data["model"] = args.robot.report_model()
    data["run"] = {"wall_s": wall, "scheduler": args.scheduler, "quick": bool(args.quick)}
    write_atomic(out / "envelope.json", json.dumps(data, indent=1) + "\n")
    if not args.quiet:
        for g in grid.gaits:
            best = envelope.max_speed(g)
            top = f"{best.speed_mps:.3f} m/s" if best else "none"
            print(
                f"gait {g}: {len(envelope.feasible(g))}/{len(envelope.points[g])} feasible, longest step at "
                f"Tc = {envelope.reference_Tc:g} s {envelope.max_D_at(g)}, top speed {top}",
                file=sys.stderr,
            )
        print(f"done in {wall:.0f} s: {out / 'envelope.md'}", file=sys.stderr)
    return EXIT_OK


def _run_or_no_scheduler(args: argparse.Namespace) -> int:
    from heubr_gait.envelope import SchedulerUnavailable

    try:
        return run(args)
    except SchedulerUnavailable as e:
        return fail(PROG, EXIT_NO_SCHEDULER, str(e))


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    return run_main(PROG, _run_or_no_scheduler, args)


if __name__ == "__main__":
    raise SystemExit(main())
