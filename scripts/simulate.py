#!/usr/bin/env python3
"""Drive physics with the planned torques (strict replay and MuJoCo walk); see ``--help``."""

from heubr_gait.cli.simulate import main

if __name__ == "__main__":
    raise SystemExit(main())
