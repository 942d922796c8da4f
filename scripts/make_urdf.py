#!/usr/bin/env python3
"""Write a robot's planar URDF into robots/: HEUBR_1's from heubr_gait.params, the others from their reduction."""

from __future__ import annotations

import argparse
from pathlib import Path

from heubr_gait.cli.common import EXIT_BAD_INPUT, OneLineParser, fail
from heubr_gait.exceptions import HeubrGaitError
from heubr_gait.files import write_atomic
from heubr_gait.robots import DEFAULT_ROBOT, robot, robot_names
from heubr_gait.urdf import robot_urdf_text

ROOT = Path(__file__).resolve().parents[1]


def build_parser() -> argparse.ArgumentParser:
    parser = OneLineParser(description=__doc__)
    parser.add_argument("--robot", default=DEFAULT_ROBOT, help=f"one of {', '.join(robot_names())}")
    parser.add_argument(
        "--out", type=Path, default=None, help="output URDF path (default robots/<robot>_sagittal.urdf)"
    )
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        r = robot(args.robot)
        text = robot_urdf_text(r.name)
    except HeubrGaitError as e:
        return fail("make_urdf.py", EXIT_BAD_INPUT, str(e))
    print(write_atomic(args.out or ROOT / r.urdf_relative_path, text))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
