#!/usr/bin/env python3
"""The step and speed envelope of gaits A, B and C under one set of joint limits; see ``--help``."""

from heubr_gait.cli.envelope import main

if __name__ == "__main__":
    raise SystemExit(main())
