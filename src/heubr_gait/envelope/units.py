"""The units of the envelope's sweeps: how they run (processes, this process, Dask) and their cache.

A unit is one deterministic task (a gait's frontier, a sensitivity run, a cost-of-transport frontier);
:class:`UnitRunner` submits units and collects their results; :class:`UnitCache` keeps each result in
``cache_dir/<kind>-<sha256>.json`` keyed by every input, the robot's URDF and the package's source
(:func:`code_version`), and reads it back as untrusted input (:class:`CacheReader`).
"""

from __future__ import annotations

import hashlib
import json
import os
import sys
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from heubr_gait.io.files import InsidePath
from heubr_gait.io.jsonio import FINITE, POSITIVE, Opt, conforms, dumps_strict, loads_strict

POINT_RECORD: dict[str, Any] = {
    "D": POSITIVE,
    "Tc": POSITIVE,
    "feasible": bool,
    "params": (None, {str: (None, str, FINITE)}),
    "peak_load": (None, FINITE),
    "binding": (None, str),
    "usage": {str: FINITE},
    "min_zmp_margin_m": (None, FINITE),
    "evaluations": int,
    "confirmations": int,
    "u": (None, [FINITE]),
    "detail": Opt(str),
    "violated": Opt([str]),
}
"""What a cached point (:meth:`~heubr_gait.envelope.point.PointResult.to_dict`) must hold to be used."""
ENTRY_RECORD: dict[str, Any] = {
    "Tc": POSITIVE,
    "max_D_m": (None, FINITE),
    "binding": (None, str),
    "at_search_bound": bool,
    "point": (None, POINT_RECORD),
    "beyond": (None, POINT_RECORD),
    "searches": [POINT_RECORD],
    "probes_D_m": [FINITE],
    "refined": bool,
    "reused": str,
    "reason": Opt(str),
    "origin": Opt(str),
    "restarts": Opt({str: [(None, FINITE)]}),
    "active": Opt([str]),
    "slices": Opt([{"D_m": FINITE, "holds": bool}]),
    "history": Opt([{"stage": str, "seeds": [int], "max_D_m": (None, FINITE)}]),
    "gap": Opt(str),
    "n_evaluations": Opt(int),
}
"""What a cached frontier entry (:meth:`~heubr_gait.envelope.frontier.FrontierEntry.to_dict`) must hold."""


class CacheReader:
    """Reads cache entries as untrusted input.

    An entry that is unreadable, not strict JSON or not of the
    expected structure counts as missing (it is recomputed and overwritten); the first such entry of a
    run prints one warning line on stderr, the others none.
    """

    def __init__(self) -> None:
        self.warned = False

    def read(self, path: InsidePath | Path, key: str, schema: Any, size: int | None = None) -> Any | None:
        """``data[key]`` of the cache file ``path`` if it is a list of values matching ``schema``, else None.

        With ``size`` given, the list must hold ``size`` values. ``path`` is opened without following a
        link (a link there counts as damaged).
        """
        if not path.is_file():
            return None
        try:
            data = loads_strict(path.read_text(encoding="utf-8"))
        except (OSError, ValueError, RecursionError):
            data = None
        value: Any = data.get(key) if isinstance(data, dict) else None
        if conforms(value, [schema]) and (size is None or len(value) == size):
            return value
        if not self.warned:
            self.warned = True
            print(f"warning: ignoring a damaged cache entry {str(path)!r}; recomputing it", file=sys.stderr)
        return None


class SchedulerUnavailable(Exception):
    """The Dask scheduler cannot be reached."""


def code_version() -> str:
    """SHA-256 of the package's source (but the report writers and the CLI) and of HEUBR_1's URDF."""
    from heubr_gait.robots.model import default_urdf_path

    h = hashlib.sha256()
    root = Path(__file__).resolve().parent.parent
    for path in sorted(root.rglob("*.py")):
        rel = path.relative_to(root).as_posix()
        if rel.startswith("cli/") or rel in ("envelope/report.py", "envelope/cost_report.py"):
            continue
        h.update(rel.encode())
        h.update(path.read_bytes())
    h.update(default_urdf_path().read_bytes())
    return h.hexdigest()


def robot_fingerprint(robot_name: str) -> str:
    """SHA-256 of the robot's name and planar URDF (a unit of another robot is another unit)."""
    from heubr_gait.robots import robot

    return hashlib.sha256(robot_name.encode() + b"\0" + robot(robot_name).urdf_path().read_bytes()).hexdigest()


def _key(kind: str, payload: dict[str, Any], version: str, robot_name: str) -> str:
    text = json.dumps(
        {"kind": kind, **payload, "code": version, "robot": robot_fingerprint(robot_name)}, sort_keys=True, default=str
    )
    return hashlib.sha256(text.encode()).hexdigest()


@dataclass(frozen=True)
class RunOptions:
    """How a sweep runs (none of it changes a result).

    Attributes:
        jobs: local worker processes (default the machine's cores); 1 runs in this process.
        scheduler: address of a Dask distributed scheduler; if given the units run there.
        cache_dir: folder of the cache (None: no cache).
        on_unit: called with a short label when a unit is done (progress).
    """

    jobs: int | None = None
    scheduler: str | None = None
    cache_dir: Any = None
    on_unit: Callable[[str], None] | None = None


@dataclass(frozen=True)
class Unit:
    """One unit of work: its kind, what it computes, the task and its arguments, its cache payload."""

    kind: str
    what: Any
    task: Callable[..., list[dict[str, Any]]]
    args: tuple[Any, ...]
    payload: dict[str, Any]

    @property
    def label(self) -> str:
        """How progress names it (``frontier C``, ``sensitivity ...``)."""
        if self.kind == "frontier":
            return f"frontier {self.what}"
        if self.kind == "cost":
            return f"cost of transport {self.what}"
        return f"sensitivity {self.what[0]} {self.what[1]} x {self.what[2]:g}"


class UnitCache:
    """The units' cache, ``cache_dir/<kind>-<sha256>.json`` (None: no cache), read as untrusted input.

    ``cache_dir``: a folder (opened as named) or an :class:`~heubr_gait.io.files.InsidePath` (``DIR/.cache``);
    nothing below it is followed.
    """

    def __init__(self, cache_dir: Any, robot_name: str) -> None:
        inside = cache_dir is None or isinstance(cache_dir, InsidePath)
        self.dir: InsidePath | None = cache_dir if inside else InsidePath(Path(cache_dir))
        self.version = code_version() if self.dir is not None else ""
        self.robot_name = robot_name
        self.reader = CacheReader()

    def lookup(
        self, kind: str, payload: dict[str, Any], schema: Any = None
    ) -> tuple[InsidePath | None, list[dict[str, Any]] | None]:
        """The unit's cache file and its entries (None: not cached, or damaged).

        ``schema``: what each entry must hold (default :data:`ENTRY_RECORD`, a frontier entry).
        """
        if self.dir is None:
            return None, None
        path = self.dir / f"{kind}-{_key(kind, payload, self.version, self.robot_name)}.json"
        return path, self.reader.read(path, "entries", ENTRY_RECORD if schema is None else schema)

    @staticmethod
    def store(path: InsidePath | None, entries: list[dict[str, Any]]) -> None:
        """Write a unit's entries to its cache file (atomically; None: no cache)."""
        from heubr_gait.io.files import write_atomic

        if path is not None:
            write_atomic(path, dumps_strict({"entries": entries}) + "\n")


class UnitRunner:
    """Submit units to local processes, this process (``jobs == 1``) or a Dask cluster, and collect them."""

    def __init__(self, jobs: int | None, scheduler: str | None) -> None:
        self.client: Any = None
        self.pool: Any = None
        self.inline: dict[int, Any] = {}
        self.n_inline = 0
        if scheduler is not None:
            from distributed import Client

            try:
                self.client = Client(scheduler, timeout="10s")
            except (OSError, TimeoutError, ValueError) as e:
                raise SchedulerUnavailable(f"cannot connect to the Dask scheduler at {scheduler!r} ({e})") from e
        else:
            n = jobs or os.cpu_count() or 1
            if n > 1:
                from concurrent.futures import ProcessPoolExecutor

                self.pool = ProcessPoolExecutor(max_workers=n)

    def submit(self, fn: Callable[..., Any], args: tuple[Any, ...]) -> Any:
        """Start ``fn(*args)``; a future, or a key of the inline results when ``jobs == 1``."""
        if self.client is not None:
            return self.client.submit(fn, *args, pure=False)
        if self.pool is not None:
            return self.pool.submit(fn, *args)
        key = self.n_inline  # a new key for every unit (results are popped when collected)
        self.n_inline += 1
        self.inline[key] = fn(*args)
        return key

    def next_done(self, futures: list[Any]) -> tuple[Any, Any]:
        """The earliest submitted of ``futures`` that is done, and its result (waits for one)."""
        if self.client is not None:
            from distributed import wait

            done = wait(futures, return_when="FIRST_COMPLETED").done
        elif self.pool is not None:
            from concurrent.futures import FIRST_COMPLETED
            from concurrent.futures import wait as cwait

            done = cwait(futures, return_when=FIRST_COMPLETED).done
        else:
            key = futures[0]
            return key, self.inline.pop(key)
        # a deterministic choice among the done ones: the earliest submitted
        fut = next(f for f in futures if f in done)
        return fut, fut.result()

    def close(self) -> None:
        """Close the Dask client or shut the process pool down."""
        if self.client is not None:
            self.client.close()
        if self.pool is not None:
            self.pool.shutdown()
