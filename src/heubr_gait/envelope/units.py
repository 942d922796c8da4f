"""The units of the envelope's sweeps: how they run (processes, this process, Dask) and their cache.

A unit is one deterministic task (a gait's frontier, a sensitivity run, a cost-of-transport frontier);
:class:`UnitRunner` submits units and collects their results; :class:`UnitCache` keeps each result in
``cache_dir/<kind>-<sha256>.json`` keyed by every input (the limits' hash among them), the robot's name and URDF
(:func:`robot_fingerprint`), the package's source (:func:`code_version`), its version and :data:`CACHE_SCHEMA`,
and reads it back as untrusted input (:class:`CacheReader`): bounded in size, checked in structure, and
authenticated by its seal (:mod:`heubr_gait.envelope.trust`): an entry written for another key, robot, version or
limits, or edited after it was written, is ignored with one warning line and recomputed. What the seal does not
stop (a forger who recomputes it) and which points are re-run before use: ``docs/envelope.md`` ("The cache").
"""

from __future__ import annotations

import hashlib
import json
import os
import sys
from collections.abc import Callable
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor
from concurrent.futures import wait as cwait
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from heubr_gait.envelope.trust import CACHE_SCHEMA, CacheSeal, package_version
from heubr_gait.io.files import MAX_CACHE_ENTRY_BYTES, InsidePath, write_atomic
from heubr_gait.io.jsonio import FINITE, POSITIVE, Opt, conforms, dumps_strict, loads_strict
from heubr_gait.robots import robot
from heubr_gait.robots.model import default_urdf_path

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


class _Unreadable(Exception):
    """A cache entry that is not a regular file of bounded size, or cannot be read."""


def read_entry_bytes(path: InsidePath | Path) -> bytes | None:
    """The bytes of the cache entry ``path``; None if it does not exist.

    ``path`` is reached without following a link at any level below its root (a plain ``Path``: below its
    folder).

    Raises:
        _Unreadable: a link, not a regular file (a FIFO, a device, a folder), larger than
            :data:`MAX_CACHE_ENTRY_BYTES` (checked with ``fstat`` before a byte is read), or unreadable.
    """
    entry = path if isinstance(path, InsidePath) else InsidePath(path.parent, (path.name,))
    try:
        return entry.read_bytes(MAX_CACHE_ENTRY_BYTES)
    except FileNotFoundError:
        return None
    except OSError as e:
        raise _Unreadable(str(e)) from e


class CacheReader:
    """Reads cache entries as untrusted input.

    An entry that is unreadable, not a regular file, larger than :data:`MAX_CACHE_ENTRY_BYTES`, not strict JSON
    or not of the expected structure counts as missing (it is recomputed and overwritten); so does one whose seal
    does not match (:meth:`read` with ``seal``) or whose points do not hold when run again (:meth:`reject`). The
    first such entry of a run prints one warning line on stderr, the others none.
    """

    def __init__(self) -> None:
        self.warned = False

    def reject(self, path: InsidePath | Path, reason: str) -> None:
        """Count the entry ``path`` as missing because of ``reason`` (one warning line per run at most)."""
        if not self.warned:
            self.warned = True
            print(f"warning: ignoring cache entry {str(path)!r}: {reason}; recomputing it", file=sys.stderr)

    def read(
        self, path: InsidePath | Path, key: str, schema: Any, size: int | None = None, seal: Any = None
    ) -> Any | None:
        """``data[key]`` of the cache file ``path`` if it is a list of values matching ``schema``, else None.

        With ``size`` given, the list must hold ``size`` values; with ``seal`` (a
        :class:`~heubr_gait.envelope.trust.CacheSeal`), the file must carry the seal of these values.
        """
        try:
            raw = read_entry_bytes(path)
            if raw is None:
                return None
            data = loads_strict(raw)
        except (_Unreadable, ValueError, RecursionError):
            data = None
        value: Any = data.get(key) if isinstance(data, dict) else None
        if not (conforms(value, [schema]) and (size is None or len(value) == size)):
            if not self.warned:
                self.warned = True
                print(f"warning: ignoring a damaged cache entry {str(path)!r}; recomputing it", file=sys.stderr)
            return None
        if seal is not None:
            assert isinstance(data, dict)
            problem = seal.problem(path, data, key)
            if problem is not None:
                self.reject(path, problem)
                return None
        return value


class SchedulerUnavailable(Exception):
    """The Dask scheduler cannot be reached."""


def code_version() -> str:
    """SHA-256 of the package's source (but the report writers and the CLI) and of HEUBR_1's URDF."""
    h = hashlib.sha256()
    root = Path(__file__).resolve().parent.parent
    for path in sorted(root.rglob("*.py")):
        rel = path.relative_to(root).as_posix()
        if rel.startswith("cli/") or rel in ("reports/envelope.py", "reports/envelope_cost.py"):
            continue
        h.update(rel.encode())
        h.update(path.read_bytes())
    h.update(default_urdf_path().read_bytes())
    return h.hexdigest()


def robot_fingerprint(robot_name: str) -> str:
    """SHA-256 of the robot's name and planar URDF (a unit of another robot is another unit)."""
    return hashlib.sha256(robot_name.encode() + b"\0" + robot(robot_name).urdf_path().read_bytes()).hexdigest()


def _key(kind: str, payload: dict[str, Any], version: str, robot_name: str) -> str:
    text = json.dumps(
        {"kind": kind, **payload, "code": version, "robot": robot_fingerprint(robot_name), "schema": CACHE_SCHEMA,
         "package": package_version()},
        sort_keys=True, default=str,
    )  # fmt: skip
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

    Every entry is written with its seal (:class:`~heubr_gait.envelope.trust.CacheSeal`: the key, the schema, the
    package's version and source, the robot, the limits) and read back only with it. ``cache_dir``: a folder
    (opened as named) or an :class:`~heubr_gait.io.files.InsidePath` (``DIR/.cache``); nothing below it is
    followed.
    """

    def __init__(self, cache_dir: Any, robot_name: str) -> None:
        inside = cache_dir is None or isinstance(cache_dir, InsidePath)
        self.dir: InsidePath | None = cache_dir if inside else InsidePath(Path(cache_dir))
        self.version = code_version() if self.dir is not None else ""
        self.robot_name = robot_name
        self.reader = CacheReader()
        self.seal = CacheSeal(self.version, robot_name, robot_fingerprint(robot_name)) if self.dir is not None else None
        self.limits: dict[InsidePath | Path, str | None] = {}  # each entry's limits fingerprint (its seal's)

    def lookup(
        self, kind: str, payload: dict[str, Any], schema: Any = None
    ) -> tuple[InsidePath | None, list[dict[str, Any]] | None]:
        """The unit's cache file and its entries (None: not cached, damaged, or not sealed for this unit).

        ``schema``: what each entry must hold (default :data:`ENTRY_RECORD`, a frontier entry).
        """
        if self.dir is None:
            return None, None
        path = self.dir / f"{kind}-{_key(kind, payload, self.version, self.robot_name)}.json"
        schema = ENTRY_RECORD if schema is None else schema
        return path, self.read(path, "entries", schema, limits=payload.get("limits"))

    def read(
        self, path: InsidePath | Path, field: str, schema: Any, size: int | None = None, limits: str | None = None
    ) -> list[dict[str, Any]] | None:
        """``field`` of the cache file ``path`` (its name ``<kind>-<key>.json``), structure and seal checked."""
        self.limits[path] = limits
        seal = self.seal.expecting(limits) if self.seal is not None else None
        return self.reader.read(path, field, schema, size, seal)  # type: ignore[no-any-return]

    def store(
        self, path: InsidePath | Path | None, entries: list[dict[str, Any]], field: str = "entries",
        limits: str | None = None,
    ) -> None:
        """Write a unit's entries to its cache file with their seal (atomically; None: no cache).

        ``limits``: the limits' fingerprint (default: the one the entry was looked up with).
        """
        if path is not None and self.seal is not None:
            seal = self.seal.expecting(limits if limits is not None else self.limits.get(path))
            write_atomic(path, dumps_strict(seal.sealed(path, field, entries)) + "\n")


class UnitRunner:
    """Submit units to local processes, this process (``jobs == 1``) or a Dask cluster, and collect them."""

    def __init__(self, jobs: int | None, scheduler: str | None) -> None:
        self.client: Any = None
        self.pool: Any = None
        self.inline: dict[int, Any] = {}
        self.n_inline = 0
        if scheduler is not None:
            # at call time: keeps distributed out of the start-up of compare_robots
            from distributed import Client

            try:
                self.client = Client(scheduler, timeout="10s")
            except (OSError, TimeoutError, ValueError) as e:
                raise SchedulerUnavailable(f"cannot connect to the Dask scheduler at {scheduler!r} ({e})") from e
        else:
            n = jobs or os.cpu_count() or 1
            if n > 1:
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
            # at call time: keeps distributed out of the start-up of compare_robots
            from distributed import wait

            done = wait(futures, return_when="FIRST_COMPLETED").done
        elif self.pool is not None:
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
