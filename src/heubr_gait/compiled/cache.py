"""Where numba caches the compiled kernels, chosen before any kernel is defined, so that no folder breaks a run.

numba caches a function in the first writable folder of: ``NUMBA_CACHE_DIR``, the ``__pycache__`` beside its
source, the user's cache folder (``$XDG_CACHE_HOME/numba`` or ``~/.cache/numba`` on Linux); with none of
them writable, ``@njit(cache=True)`` raises at import ("no locator available"). :data:`CACHE` follows the
same order and adds two fallbacks: a private folder in the temporary directory (owned by the user, mode
0700), else compilation without a cache; either says so in one line on stderr, once per process tree.
"""

from __future__ import annotations

import os
import stat
import sys
import tempfile
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numba
from numba.core import config
from numba.misc.appdirs import AppDirs

_NOTED = "HEUBR_GAIT_NUMBA_CACHE_NOTED"
"""Set in the environment once the fallback is announced, so that worker processes do not repeat it."""


@dataclass(frozen=True)
class CachePlan:
    """Where the compiled kernels are cached.

    Attributes:
        folder: the folder numba writes to (``None``: the kernels are compiled without a cache).
        kind: ``"NUMBA_CACHE_DIR"``, ``"beside the sources"``, ``"user cache"``, ``"temporary folder"`` or
            ``"none"``.
        warning: the one line to print when the plan is a fallback, else ``None``.
    """

    folder: Path | None
    kind: str
    warning: str | None = None


def writable(folder: Path) -> bool:
    """Whether ``folder`` exists or can be created, and a file can be written in it (numba's own test)."""
    try:
        folder.mkdir(parents=True, exist_ok=True)
        tempfile.TemporaryFile(dir=folder).close()
    except OSError:
        return False
    return True


def _private(folder: Path) -> bool:
    """Whether ``folder`` is a real folder of this user that no one else can write (numba's cache is code)."""
    try:
        folder.mkdir(mode=0o700, exist_ok=True)
        st = os.lstat(folder)
    except OSError:
        return False
    if not stat.S_ISDIR(st.st_mode) or st.st_mode & (stat.S_IWGRP | stat.S_IWOTH):
        return False
    return not hasattr(os, "getuid") or st.st_uid == os.getuid()


def private_temp_folder(name: str) -> Path | None:
    """A folder ``<temp>/<name>-<uid>`` of this user only (mode 0700), made if missing; None if it cannot be."""
    temp_root = Path(tempfile.gettempdir())
    uid = os.getuid() if hasattr(os, "getuid") else os.getpid()
    folder = temp_root / f"{name}-{uid}"
    return folder if writable(temp_root) and _private(folder) and writable(folder) else None


def choose(env_folder: str, beside_sources: Path, user_cache: Path, temp_root: Path) -> CachePlan:
    """The cache plan for numba's folders (``env_folder`` is ``NUMBA_CACHE_DIR``, ``""`` if unset).

    Args:
        env_folder: the user's ``NUMBA_CACHE_DIR`` (``""``: not set).
        beside_sources: the ``__pycache__`` folder of the kernels' sources.
        user_cache: numba's folder in the user's cache (``~/.cache/numba``).
        temp_root: the temporary directory the private fallback folder is made in.
    """
    if env_folder and writable(Path(env_folder)):
        return CachePlan(Path(env_folder), "NUMBA_CACHE_DIR")
    if writable(beside_sources):
        return CachePlan(beside_sources, "beside the sources")
    if writable(user_cache):
        return CachePlan(user_cache, "user cache")
    tried = f"{env_folder}, " if env_folder else ""
    tried += f"{beside_sources} and {user_cache}"
    uid = os.getuid() if hasattr(os, "getuid") else os.getpid()
    temp = temp_root / f"heubr_gait-numba-{uid}"
    if writable(temp_root) and _private(temp) and writable(temp):
        return CachePlan(
            temp,
            "temporary folder",
            f"heubr_gait: cannot write numba's cache in {tried}; caching the compiled kernels in {temp} "
            "(set NUMBA_CACHE_DIR to choose a folder)",
        )
    return CachePlan(
        None,
        "none",
        f"heubr_gait: cannot write numba's cache in {tried} nor in {temp_root}; compiling the kernels "
        "without a cache, in every run (set NUMBA_CACHE_DIR to a writable folder)",
    )


def _configure() -> CachePlan:
    plan = choose(
        os.environ.get("NUMBA_CACHE_DIR", ""),
        Path(__file__).resolve().parent / "__pycache__",
        Path(AppDirs(appname="numba", appauthor=False).user_cache_dir),
        Path(tempfile.gettempdir()),
    )
    if plan.kind == "temporary folder":
        os.environ["NUMBA_CACHE_DIR"] = str(plan.folder)  # also for worker processes
        setattr(config, "CACHE_DIR", str(plan.folder))  # noqa: B010 (numba reads it when a kernel is defined)
    if plan.warning is not None and not os.environ.get(_NOTED):
        os.environ[_NOTED] = "1"
        print(plan.warning, file=sys.stderr)
    return plan


CACHE: CachePlan = _configure()
"""This process's cache plan, chosen when :mod:`heubr_gait.compiled` is first imported."""


def njit(**options: Any) -> Callable[[Callable[..., Any]], Any]:
    """``numba.njit(**options)``, with ``cache=True`` only where :data:`CACHE` has a folder."""
    options["cache"] = bool(options.get("cache")) and CACHE.folder is not None
    return numba.njit(**options)  # type: ignore[no-any-return]
