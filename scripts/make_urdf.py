#!/usr/bin/env python3
"""Write a robot's planar URDF into the package's data/robots/ (robots/ links to it); see ``--help``."""

from heubr_gait.cli.make_urdf import main

if __name__ == "__main__":
    raise SystemExit(main())
