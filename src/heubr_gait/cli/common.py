"""Pieces shared by the command-line tools: argument types, exit codes, progress lines."""

from __future__ import annotations

import argparse
import math
import shutil
import sys
import time
from collections.abc import Callable
from pathlib import Path

EXIT_OK, EXIT_BAD_INPUT, EXIT_CANNOT_WALK = 0, 2, 3


def _finite_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError as e:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from e
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"{text!r} must be finite")
    return value


def positive_float(text: str) -> float:
    """argparse type: a finite number > 0."""
    value = _finite_float(text)
    if not value > 0:
        raise argparse.ArgumentTypeError(f"{text!r} must be a finite number > 0")
    return value


def nonnegative_float(text: str) -> float:
    """argparse type: a finite number >= 0."""
    value = _finite_float(text)
    if not value >= 0:
        raise argparse.ArgumentTypeError(f"{text!r} must be a finite number >= 0")
    return value


class Progress:
    """Progress lines on stderr, ``[elapsed s] message``; silent when ``quiet``."""

    def __init__(self, quiet: bool) -> None:
        self.quiet = quiet
        self.start = time.perf_counter()

    def __call__(self, message: str) -> None:
        if not self.quiet:
            print(f"[{self.elapsed_s:6.1f} s] {message}", file=sys.stderr, flush=True)

    @property
    def elapsed_s(self) -> float:
        """Seconds since the start [s]."""
        return time.perf_counter() - self.start


def fail(prog: str, code: int, message: str) -> int:
    """Print the error as one line on stderr (whitespace runs collapsed) and return the exit code."""
    print(f"{prog}: error: {' '.join(message.split())}", file=sys.stderr)
    return code


def publish_staged(stage: Path, out: Path, last: str) -> None:
    """Move every item of the staging folder ``stage`` into ``out``, replacing old ones, ``last`` at the end.

    Outputs are built in a staging folder so that a failed run leaves nothing
    that looks complete; the file named ``last`` (the report) appears only once
    everything else is in place.
    """
    for item in sorted(stage.iterdir(), key=lambda p: p.name == last):
        target = out / item.name
        if target.is_dir():
            shutil.rmtree(target)
        shutil.move(str(item), str(target))


def int_in_range(lower: int, upper: int | None = None) -> Callable[[str], int]:
    """argparse type factory: an integer in ``[lower, upper]`` (no upper bound if None)."""

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError as e:
            raise argparse.ArgumentTypeError(f"{text!r} is not an integer") from e
        if value < lower or (upper is not None and value > upper):
            bound = f"in [{lower}, {upper}]" if upper is not None else f">= {lower}"
            raise argparse.ArgumentTypeError(f"{text!r} must be {bound}")
        return value

    return parse
