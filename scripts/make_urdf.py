#!/usr/bin/env python3
"""Write a robot's planar URDF into robots/: HEUBR_1's from heubr_gait.params, the others from their reduction."""

from __future__ import annotations

import argparse
from pathlib import Path

from heubr_gait.cli.common import EXIT_BAD_INPUT, OneLineParser, add_robot_arguments, fail, robot_from_args
from heubr_gait.exceptions import HeubrGaitError, InvalidParameter
from heubr_gait.files import write_atomic

ROOT = Path(__file__).resolve().parents[1]


def build_parser() -> argparse.ArgumentParser:
    parser = OneLineParser(description=__doc__)
    add_robot_arguments(parser)
    parser.add_argument(
        "--out",
        type=Path,
        default=None,
        help="output URDF path (default robots/<robot>_sagittal.urdf; required with a toe option, which "
        "makes a URDF other than the committed one)",
    )
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        r = robot_from_args(args)
        if not r.has_committed_urdf and args.out is None:
            raise InvalidParameter(
                "--out",
                None,
                "a toe split other than the default would overwrite the committed URDF",
                fix="give --out FILE",
            )
        text = r.urdf_text()
    except HeubrGaitError as e:
        return fail("make_urdf.py", EXIT_BAD_INPUT, str(e))
    print(write_atomic(args.out or ROOT / r.urdf_relative_path, text))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
