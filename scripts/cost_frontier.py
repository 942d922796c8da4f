#!/usr/bin/env python3
"""The least cost of transport and the least peak knee torque of gaits A, B and C at each walking speed.

Under the envelope's limits (heubr_gait.envelope.cost): prints one table row per speed (the least CoT of
each gait, the cheapest, C against A and B in %), the least peak knee torque per speed, where each frontier
ends and why, the evaluations and the wall and CPU times. With --out DIR also writes DIR/cot.json (each
gait's cot_frontier, knee_frontier and the verdict's "cot"), DIR/cot.md and DIR/cot.png.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
import time
from collections.abc import Sequence
from pathlib import Path

from heubr_gait.cli.common import OneLineParser, Progress, add_standard_arguments, out_folder, run_main
from heubr_gait.cli.helptext import more_in_docs

PROG = "cost_frontier"
REPORTS = ("cot.json", "cot.md", "cot.png")


def _speeds(text: str) -> list[float]:
    try:
        return [float(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a comma list of speeds [m/s], e.g. 0.2,0.4") from None


def _gaits(text: str) -> list[str]:
    gaits = [g.strip() for g in text.split(",") if g.strip()]
    bad = [g for g in gaits if g not in ("A", "B", "C")]
    if bad or not gaits:
        raise argparse.ArgumentTypeError(f"{text!r}: gaits are a comma list of A, B, C")
    return list(dict.fromkeys(gaits))


def _count(text: str) -> int:
    try:
        n = int(text)
    except ValueError:
        n = -1
    if not 0 <= n <= 200:
        raise argparse.ArgumentTypeError(f"{text!r} is not a whole number from 0 to 200")
    return n


def build_parser() -> argparse.ArgumentParser:
    """The command line (``--help``)."""
    from heubr_gait.robots import robot_names

    p = OneLineParser(
        prog=PROG,
        description=__doc__,
        epilog=more_in_docs("cost_of_transport.md"),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("--quick", action="store_true", help="a lighter search (population 10, 4 generations)")
    p.add_argument("--robot", choices=robot_names(), default="heubr1", help="the robot (default heubr1)")
    p.add_argument("--gaits", type=_gaits, default=["A", "B", "C"], help="comma list (default A,B,C)")
    speeds = "comma list of speeds [m/s] (default 0.1, 0.2, ... until one has no feasible cycle)"
    p.add_argument("--speeds", type=_speeds, default=None, help=speeds)
    p.add_argument("--top-speed", type=float, default=None, help="the greatest default speed [m/s]")
    p.add_argument("--population", type=_count, default=None, help="override the population of each search (>= 5)")
    p.add_argument("--generations", type=_count, default=None, help="override the generations of each search")
    p.add_argument("--out", type=out_folder, default=None, help="also write cot.json, cot.md, cot.png here")
    add_standard_arguments(p)
    return p


def _table(frontiers: dict, verdict: dict) -> str:
    gaits = sorted(frontiers)
    lines = ["speed [m/s]  " + "  ".join(f"CoT {g:<5}" for g in gaits) + "  cheapest  C vs A    C vs B"]
    for row in verdict["per_speed"]:
        cells = "  ".join("-".ljust(9) if row["cot"][g] is None else f"{row['cot'][g]:<9.4f}" for g in gaits)
        pct = ["-".ljust(8) if row[k] is None else f"{row[k]:+7.1f}%" for k in ("C_vs_A_pct", "C_vs_B_pct")]
        lines.append(f"{row['speed_mps']:<11g}  {cells}  {row['cheapest']:<8}  {pct[0]}  {pct[1]}")
    lines.append("")
    lines.append("least peak knee torque [N m] per speed:")
    for g in gaits:
        cells = ", ".join(f"{p.speed_mps:g}: {p.peak_knee_torque_nm:.1f}" for p in frontiers[g].knee_frontier)
        lines.append(f"  {g}: {cells}")
    for g in gaits:
        f = frontiers[g]
        end = "every speed asked has a point" if f.end is None else f"ends at {f.end.speed_mps:g} m/s ({f.end.binding})"
        lines.append(f"gait {g}: {end}; {f.evaluations} evaluations")
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    """Run the frontiers, print the table, write the reports with ``--out``; the exit status."""
    from heubr_gait.envelope.cost import (
        QUICK_COST_SETTINGS,
        CostSettings,
        cost_frontier,
        cot_verdict,
        frontier_speeds,
        search_ranges,
        speed_bound_mps,
    )
    from heubr_gait.robots import robot

    bot = robot(args.robot)
    settings = QUICK_COST_SETTINGS if args.quick else CostSettings()
    if args.population is not None:
        settings = dataclasses.replace(settings, population=args.population)  # validated: >= 5
    if args.generations is not None:
        settings = dataclasses.replace(settings, generations=args.generations)
    D_range, Tc_range, _ = search_ranges(bot, settings)
    frontier_speeds(args.speeds, args.top_speed, speed_bound_mps(D_range, Tc_range))  # bad speeds fail here
    progress = Progress(args.quiet)
    wall0, cpu0 = time.perf_counter(), time.process_time()
    frontiers = {}
    for g in args.gaits:
        frontiers[g] = cost_frontier(g, bot, None, args.speeds, args.top_speed, settings, progress=progress)
    wall, cpu = time.perf_counter() - wall0, time.process_time() - cpu0
    verdict = cot_verdict(frontiers)
    print(_table(frontiers, verdict))
    what = f"{'quick' if args.quick else 'default'} settings (population {settings.population}, "
    print(f"robot {bot.name}, {what}{settings.generations} generations): wall {wall:.1f} s, CPU {cpu:.1f} s")
    if args.out is not None:
        info = {"wall_s": wall, "cpu_s": cpu, "quick": args.quick, "settings": settings.to_dict()}
        _write(args.out, frontiers, verdict, info)
    return 0


def _write(out: Path, frontiers: dict, verdict: dict, run_info: dict) -> None:
    from heubr_gait.io.files import OutputFolder, write_atomic
    from heubr_gait.reports.envelope_cost import cost_markdown, write_cost_figure

    with OutputFolder(out, PROG, REPORTS) as folder:
        write_cost_figure(frontiers, folder.stage / "cot.png")
        write_atomic(folder.stage / "cot.md", cost_markdown(frontiers, figure="cot.png"))
        data = {"gaits": {g: f.to_dict() for g, f in frontiers.items()}, "verdict": {"cot": verdict}, "run": run_info}
        write_atomic(folder.stage / "cot.json", json.dumps(data, indent=1, allow_nan=False) + "\n")
        folder.publish(last="cot.json")


def main(argv: Sequence[str] | None = None) -> int:
    """Parse ``argv`` (``sys.argv`` if None) and run; the exit status."""
    return run_main(PROG, run, build_parser().parse_args(argv))


if __name__ == "__main__":
    sys.exit(main())
