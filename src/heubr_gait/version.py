"""The package's version, on the ground floor: the installed distribution's, else pyproject's.

Read once, when the package loads; ``heubr_gait.__version__``, ``--version`` and the envelope cache's seal
all take it from here.
"""

from __future__ import annotations

from importlib.metadata import PackageNotFoundError
from importlib.metadata import version as _distribution_version

FALLBACK_VERSION = "0.1.0"
"""The version when the package is run from a source tree without being installed (pyproject's)."""

try:
    __version__: str = _distribution_version("heubr_gait")
except PackageNotFoundError:  # pragma: no cover - run from a source tree that is not installed
    __version__ = FALLBACK_VERSION
