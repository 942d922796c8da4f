#!/usr/bin/env python3
"""Write a robot's planar URDF into robots/; see ``--help``. Same as the ``heubr-make-urdf`` command."""

from heubr_gait.cli.make_urdf import main

if __name__ == "__main__":
    raise SystemExit(main())
