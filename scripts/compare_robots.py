#!/usr/bin/env python3
"""Every robot: the scaled paper cases and the quick envelope under its own limits; see ``--help``."""

from heubr_gait.cli.robots import main

if __name__ == "__main__":
    raise SystemExit(main())
