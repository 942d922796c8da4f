#!/usr/bin/env python3
"""Draw the admissible parameter sets at the paper's stated values (the B/C presets and the robustness sample).

Deterministic (fixed seeds; see ``heubr_gait.studies.parameter_sets``). Writes
``src/heubr_gait/data/parameter_sets.json``, which ``compare_gaits.py`` reads;
``--check`` compares a fresh draw with the committed file instead, by structure and numbers within
1e-9 relative, never as text (exit 1 on a difference). ``--robot NAME`` (any named robot but ``heubr1``)
searches that robot's A, B and C under its own limits instead (``heubr_gait.studies.robot_sets``) and writes
``src/heubr_gait/data/parameter_sets_NAME.json``, which ``compare_gaits.py --robot NAME`` reads (about 30 s
per robot); a search that finds no set within every limit writes its least-violating candidate and says so
(the file's ``outcome``, and a line on stderr). ``--pitch-floor 0`` lifts the
search's least rear-foot pitch at Th (0.1 rad) to draw the sample that ``scripts/pitch_floor_table.py``
compares with (write it elsewhere with ``--out``). About 3 minutes on one core.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
from pathlib import Path

from heubr_gait.cli.common import Progress, run_main
from heubr_gait.cli.helptext import more_in_docs
from heubr_gait.exceptions import HeubrGaitError, InvalidParameter
from heubr_gait.inputs.validation import check_output_file
from heubr_gait.io.differences import JSON_REL_TOL, differences_message, json_differences
from heubr_gait.io.reading import read_input_file
from heubr_gait.reports.compare import write_atomic
from heubr_gait.studies.parameter_sets import DEFAULT_PATH, BCSearch, draw_parameter_sets, dumps


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        description=__doc__, epilog=more_in_docs("gaits.md"), formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--out", default=None, help=f"output JSON (default {DEFAULT_PATH.name}, or the robot's file)")
    parser.add_argument(
        "--robot",
        default="heubr1",
        help="the robot (default heubr1: the paper's presets and robustness sample; another: its own search)",
    )
    parser.add_argument("--check", action="store_true", help="compare with the committed file, write nothing")
    parser.add_argument("--quiet", action="store_true", help="no progress on stderr")
    parser.add_argument(
        "--pitch-floor",
        type=float,
        default=BCSearch().min_rear_pitch_at_Th,
        help="least rear-foot pitch at Th of the B/C sets [rad] (default %(default)s; 0 lifts the floor)",
    )
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    return run_main("sample_parameter_sets.py", _run, args)  # a signal: one line, exit 130 or 143


def _run(args: argparse.Namespace) -> int:
    """The work of :func:`main` on parsed arguments (its errors are one line each)."""
    try:
        search = dataclasses.replace(BCSearch(), min_rear_pitch_at_Th=args.pitch_floor)
    except HeubrGaitError as e:
        print(f"error: --pitch-floor: {e}", file=sys.stderr)
        return 2
    if args.robot != "heubr1":
        return _robot(args)
    try:
        args.out = check_output_file("--out", DEFAULT_PATH if args.out is None else args.out)
        committed = _checked_out(args.out, args.check)  # before the minutes of work
    except HeubrGaitError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    text = dumps(draw_parameter_sets(search, progress=Progress(args.quiet)))
    if args.check:
        return _check(args.out, committed, text)
    print(write_atomic(args.out, text))
    return 0


def _check(out: Path, committed: str | None, text: str) -> int:
    """``--check``: the fresh draw ``text`` against ``committed`` (the text of ``out``), by structure and numbers.

    Numbers may differ by :data:`~heubr_gait.io.differences.JSON_REL_TOL` relative: the last digits of a search
    differ between CPUs, so the committed file is never compared as text.
    """
    if committed is None:
        print(f"differs from {out}: no such file", file=sys.stderr)
        return 1
    differences = json_differences(json.loads(committed), json.loads(text), JSON_REL_TOL)
    if not differences:
        print(f"agrees with the committed file (every number within {JSON_REL_TOL:g} relative)", file=sys.stderr)
        return 0
    print(differences_message(f"differs from {out}", differences, JSON_REL_TOL), file=sys.stderr)
    return 1


def _checked_out(out: Path, check: bool, missing_ok: bool = False) -> str | None:
    """With ``--check``, the committed text of ``out`` (None if it is missing and ``missing_ok``); else None.

    Read before any work (``out`` itself is checked by :func:`check_output_file` first).

    Raises:
        HeubrGaitError: (``--check``) a file that cannot be read (a FIFO, a device, too large, not UTF-8).
    """
    if not check:
        return None
    if missing_ok and not out.exists():
        return None
    return read_input_file(out, lambda p, reason: InvalidParameter("--out", p, reason), syntax="json")


def _robot(args: argparse.Namespace) -> int:
    """``--robot NAME``: search that robot's gaits and write (or ``--check``) its file."""
    from heubr_gait.robots import robot
    from heubr_gait.studies.robot_sets import draw_robot_sets, robot_sets_path
    from heubr_gait.studies.robot_sets import dumps as robot_dumps

    try:
        r = robot(args.robot)
    except HeubrGaitError as e:
        print(f"error: --robot: {e}", file=sys.stderr)
        return 2
    try:
        out = check_output_file("--out", robot_sets_path(r.name) if args.out is None else args.out)
        committed = _checked_out(out, args.check, missing_ok=True)  # before the minutes of work
    except HeubrGaitError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    data = draw_robot_sets(r, progress=Progress(args.quiet))
    for key, outcome in data["outcome"].items():
        if not outcome["within_limits"]:
            print(
                f"{r.name} {key}: no set within every limit found; the least-violating candidate is written "
                f"(binding at 1 ms: {outcome['binding']})",
                file=sys.stderr,
            )
    text = robot_dumps(data)
    if args.check:
        return _check(out, committed, text)
    print(write_atomic(out, text))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
