"""The kernels a run uses, compiled before it starts: a progress line per kernel, the largest in a second process.

numba compiles a kernel at its first call, which on a machine's first run hides 20-40 s of compilation inside
the first case with nothing on the screen. :func:`compile_kernels` compiles the kernels of :data:`KERNELS`
that the cache does not hold yet, one by one, with their signatures, saying ``compiling kernel k of n: name
(what)`` for each and ``still compiling name, N s`` every :data:`HEARTBEAT_S` seconds while one takes long.
With two cores or more, the kernels of :data:`SECOND_PROCESS` (the force split, about half of the
compilation) are compiled at the same time by a second Python process (:data:`_CHILD`, which imports the
kernels' modules only) into the same cache, then loaded from it. A run calls the kernels with exactly these
signatures (tested), so it compiles nothing more.
"""

from __future__ import annotations

import importlib
import os
import pickle
import subprocess
import sys
import tempfile
import threading
import time
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from numba.core import types as nt

from heubr_gait.compiled import cache as _cache  # its CACHE read at each call (a test may replace it)

HEARTBEAT_S = 5.0
"""Seconds between two ``still compiling`` lines while one kernel compiles [s] (a line at least every 10 s)."""

_F, _I, _B = nt.float64, nt.int64, nt.boolean


def _a(dtype: Any, ndim: int, readonly: bool = False) -> Any:
    """A C-contiguous array type of numba (``readonly``: a read-only numpy array, typed apart by numba)."""
    return nt.Array(dtype, ndim, "C", readonly=readonly)


@dataclass(frozen=True)
class Kernel:
    """A compiled kernel of a run: ``heubr_gait.compiled.<module>.<name>``, what it does, its signatures."""

    module: str
    name: str
    what: str
    signatures: tuple[tuple[Any, ...], ...]

    @property
    def label(self) -> str:
        """``module.name``."""
        return f"{self.module}.{self.name}"

    def dispatcher(self) -> Any:
        """The numba dispatcher (imports its module)."""
        return getattr(importlib.import_module(f"heubr_gait.compiled.{self.module}"), self.name)


_PLANAR = (_a(_I, 1), _a(_F, 2), _a(_I, 1), _a(_I, 1), _a(_F, 2), _a(_B, 2), _a(_F, 1), _a(_F, 2), _I, _a(_F, 4))
KERNELS: tuple[Kernel, ...] = (
    Kernel("ppoly", "c2_spline", "the planner's splines", ((_a(_F, 2), _a(_F, 2), _B, *(4 * (_a(_F, 1),))),)),
    Kernel("ppoly", "ppoly_values", "spline values", ((_a(_F, 2), _a(_F, 3), _a(_F, 2), _B),)),
    Kernel(
        "plan_eval",
        "evaluate_plan",
        "the planned joint state",
        ((_a(_F, 3), _a(_F, 4), _a(_I, 1), _a(_F, 2), _a(_F, 1), _a(_F, 2)),),
    ),
    Kernel("plan_eval", "stance_heel", "the stance heel", ((_a(_F, 2), _a(_F, 2), _a(_F, 1), _a(_F, 1)),)),
    Kernel("plan_eval", "swing_heel_to_tip_z", "the swing foot", ((_a(_F, 2), _a(_F, 2), _a(_F, 1)),)),
    Kernel(
        "check_grid",
        "check_grid",
        "the planner's reach and ground check",
        ((_a(_F, 3), _a(_F, 4), _a(_I, 1), _a(_F, 2), _a(_F, 1), _a(_F, 1), _F, _F, _a(_F, 2)),),
    ),
    Kernel(
        "contact_timing",
        "contacts_in_modes",
        "the contacts of each mode",
        ((_a(_F, 1), _a(_F, 2, True), _a(_F, 2, True), _a(_B, 3, True), _a(_I, 1, True)),),
    ),
    Kernel(
        "contact_timing",
        "contact_timing_at",
        "the contacts' timing",
        ((_a(_F, 1, True), _a(_F, 2, True), _a(_F, 2, True), _a(_I, 1, True), _F, _F),),
    ),
    Kernel("planar", "planar_points", "sagittal kinematics", ((_a(_F, 2, True), *_PLANAR),)),
    Kernel(
        "stretch",
        "gather_stretch",
        "the force split's per-sample arrays",
        ((_a(_F, 4), _a(_F, 2), _a(_I, 1), _a(_I, 2), _a(_I, 1)),),
    ),
    Kernel("stretch", "gather_points", "the contact points", ((_a(_F, 2), _a(_I, 1), _a(_I, 2)),)),
    Kernel(
        "stretch",
        "points_on_ground",
        "the points on the ground",
        ((_a(_B, 2, True), _a(_I, 1), _I),),
    ),
    Kernel("stretch", "scatter_forces", "the contact forces", ((_a(_F, 3), _a(_I, 1), _a(_I, 2), _a(_F, 2)),)),
    Kernel("stretch", "joint_torques", "the joint torques", ((_a(_F, 2), _a(_F, 4), _a(_F, 3), _I),)),
    Kernel(
        "split_qp",
        "split_qp",
        "the force split",
        ((_a(_F, 3), _a(_F, 2), _a(_F, 3), *(4 * (_a(_F, 2),)), _F, _F, _F, _F, _I, _B),),
    ),
)
"""Every kernel a planning + inverse dynamics run calls, in the order it first calls them."""

SECOND_PROCESS = frozenset({"split_qp.split_qp"})
"""The kernels compiled in a second process where the machine has two cores or more: the force split, about
half of the compilation (``scripts/measure_startup.py``; the others take as long together)."""


def is_cached(kernel: Kernel) -> bool:
    """Whether numba's cache holds ``kernel`` compiled from its current source."""
    try:
        return bool(kernel.dispatcher()._cache._cache_file._load_index())
    except (AttributeError, OSError, EOFError, ValueError, pickle.UnpicklingError):  # no cache, or a broken index
        return False


def to_compile(kernels: Sequence[Kernel] = KERNELS) -> list[Kernel]:
    """The kernels of ``kernels`` this run compiles: all without a cache, else those it does not hold."""
    return list(kernels) if _cache.CACHE.folder is None else [k for k in kernels if not is_cached(k)]


def compile_one(kernel: Kernel) -> None:
    """Compile (or load from the cache) every signature of ``kernel``."""
    dispatcher = kernel.dispatcher()
    for signature in kernel.signatures:
        dispatcher.compile(signature)


@contextmanager
def heartbeat(say: Callable[[str], None], what: str, every_s: float = HEARTBEAT_S) -> Iterator[None]:
    """Say ``still <what>, N s`` every ``every_s`` seconds [s] until the block ends (a daemon thread)."""
    stop = threading.Event()
    start = time.perf_counter()

    def beat() -> None:
        while not stop.wait(every_s):
            say(f"still {what}, {time.perf_counter() - start:.0f} s")

    thread = threading.Thread(target=beat, name="heubr_gait-heartbeat", daemon=True)
    thread.start()
    try:
        yield
    finally:
        stop.set()
        thread.join()


_CHILD = (
    "import sys, types\n"
    "package = types.ModuleType('heubr_gait')\n"  # the kernels only, not the library's imports (pinocchio, ...)
    "package.__path__ = [sys.argv[1]]\n"
    "sys.modules['heubr_gait'] = package\n"
    "from heubr_gait.compiled.warmup import main\n"
    "raise SystemExit(main(sys.argv[2:]))\n"
)
"""The second process: this package's ``compiled`` modules (from its folder, ``argv[1]``), and :func:`main`."""


def _second_process(kernels: Sequence[Kernel]) -> tuple[subprocess.Popen, Any] | None:
    """The second process started on the same cache (the environment carries its folder), its stderr in a file."""
    if not kernels or _cache.CACHE.folder is None or (os.cpu_count() or 1) < 2:
        return None
    package = str(Path(__file__).resolve().parents[1])
    errors = tempfile.TemporaryFile(mode="w+")
    try:
        proc = subprocess.Popen(
            [sys.executable, "-c", _CHILD, package, *(k.label for k in kernels)],
            stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=errors,
        )  # fmt: skip
    except OSError:
        errors.close()
        return None
    return proc, errors


def compile_kernels(say: Callable[[str], None], kernels: Sequence[Kernel] = KERNELS, parallel: bool = True) -> int:
    """Compile the kernels of ``kernels`` the cache lacks, with a line per kernel; returns how many.

    Args:
        say: prints one progress line (a no-op for a quiet run).
        kernels: the kernels the run calls.
        parallel: compile those of :data:`SECOND_PROCESS` in a second process (two cores or more).
    """
    todo = to_compile(kernels)
    if not todo:
        return 0
    apart = [k for k in todo if k.label in SECOND_PROCESS] if parallel else []
    started = _second_process(apart)
    if started is None:
        apart = []
    here = [k for k in todo if k not in apart]
    n = len(todo)
    try:
        for i, kernel in enumerate(apart, 1):
            say(f"compiling kernel {i} of {n} in a second process: {kernel.label} ({kernel.what})")
        for i, kernel in enumerate(here, len(apart) + 1):
            say(f"compiling kernel {i} of {n}: {kernel.label} ({kernel.what})")
            with heartbeat(say, f"compiling {kernel.label}"):
                compile_one(kernel)
        if started is not None:
            with heartbeat(say, f"waiting for the second process compiling {', '.join(k.label for k in apart)}"):
                code = started[0].wait()
    except BaseException:  # an interrupted run (a signal, Ctrl-C) ends its second process too
        if started is not None and started[0].poll() is None:
            started[0].terminate()
            started[0].wait()
        raise
    if started is not None:
        errors = started[1]
        errors.seek(0)
        reason = " ".join(errors.read().split()[-30:])
        errors.close()
        if code != 0:
            say(f"the second process failed (exit {code}: {reason or 'no message'}); compiling here instead")
        for kernel in apart:  # loaded from the cache it wrote, else compiled here
            with heartbeat(say, f"compiling {kernel.label}"):
                compile_one(kernel)
    say(f"compiled {n} kernels; later runs load them from the cache")
    return n


def main(labels: Sequence[str]) -> int:
    """Compile the kernels named ``module.name`` (the second process of :func:`compile_kernels`)."""
    by_label = {k.label: k for k in KERNELS}
    unknown = [label for label in labels if label not in by_label]
    if unknown:
        print(f"heubr_gait.compiled.warmup: error: unknown kernel {unknown[0]!r}", file=sys.stderr)
        return 2
    for label in labels:
        compile_one(by_label[label])
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
