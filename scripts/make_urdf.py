#!/usr/bin/env python3
"""Write robots/heubr1_sagittal.urdf from heubr_gait.params (the one source of truth)."""

from __future__ import annotations

import argparse
from pathlib import Path

from heubr_gait.urdf import URDF_RELATIVE_PATH, write_urdf

ROOT = Path(__file__).resolve().parents[1]


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--out", type=Path, default=ROOT / URDF_RELATIVE_PATH, help="output URDF path")
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    print(write_urdf(args.out))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
