"""Where the repository is: ``ROOT`` (the folder holding pyproject.toml, src/, tests/, docs/, scripts/)."""

from __future__ import annotations

from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
"""The repository's root folder (this file is tests/support/paths.py)."""
