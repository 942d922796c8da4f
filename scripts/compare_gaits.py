#!/usr/bin/env python3
"""Reproduce the paper's gait comparison (section IV); see ``--help``. Same as the ``heubr-compare-gaits`` command."""

from heubr_gait.cli.compare import main

if __name__ == "__main__":
    raise SystemExit(main())
