"""What makes a cached result usable: its seal (who wrote it, for what) and a re-run of the points that decide.

Two defences, for two threats (``docs/envelope.md``, "The cache: what is trusted"):

- **the seal** (:class:`CacheSeal`) catches accidents: every cache entry is written with a header naming its
  unit's kind and key, :data:`CACHE_SCHEMA`, the package's version and source hash,
  the robot's name and URDF hash and the limits' hash, and an HMAC-SHA256 tag of the header and the entries under
  a key derived from the schema, the version, the source and the robot. An entry copied under another unit's
  name (another robot's, another grid's), written by another version, or edited by hand is refused. The tag's
  key is derived from public inputs: anyone with the source can recompute it, so the seal is no defence against
  a deliberate forger;
- **the re-run** (:func:`recheck_point`): the points that decide the envelope's answers (every frontier
  entry's point: the longest step at each cycle time, hence the longest step at the reference cycle time and
  the top speed; a sensitivity run's entries that decide its answers, :func:`deciding`, under its scaled
  limit; each ``--D`` row's longest feasible step) are run again through
  :func:`heubr_gait.envelope.evaluation.evaluate` at ``confirm_dt`` against the run's limits before a cached
  unit is used (about 20 ms each for HEUBR_1). A forged or swapped entry whose claimed best point does not hold
  is refused. What the re-run cannot see: a feasible point edited to read infeasible, or a step lowered (it
  can only lower an answer, and the seal is what catches it), and the cost-of-transport entries, which are
  sealed but not re-run.
"""

from __future__ import annotations

import dataclasses
import hashlib
import hmac
import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from heubr_gait.envelope.evaluation import evaluate
from heubr_gait.exceptions import HeubrGaitError, shown
from heubr_gait.gaits.parameters import GaitParameters
from heubr_gait.io.jsonio import dumps_strict, loads_strict
from heubr_gait.version import __version__

if TYPE_CHECKING:
    from heubr_gait.envelope.space import SearchSettings
    from heubr_gait.io.files import InsidePath
    from heubr_gait.limits import Limits
    from heubr_gait.robots.base import Robot

SAME = 1e-9
"""Two steps [m] or cycle times [s] closer than this are the same."""
ORDER = ("robot", "robot_sha256", "limits_sha256", "schema", "package", "code_sha256", "kind", "key")
"""The seal's fields, in the order they are compared (the first that differs is named)."""


CACHE_SCHEMA = 2
"""The cache's format: it enters every key and every seal (an entry of another format is another key)."""


def package_version() -> str:
    """The installed package's version (``heubr_gait.__version__``)."""
    return __version__


@dataclass(frozen=True)
class CacheSeal:
    """The seal of the cache entries of one run: what wrote them (package, source, robot) and for which limits.

    Attributes:
        code: the package source's hash (:func:`~heubr_gait.envelope.units.code_version`).
        robot: the robot's name.
        robot_sha256: its fingerprint (:func:`~heubr_gait.envelope.units.robot_fingerprint`).
        limits: the limits' fingerprint of the entry at hand (None: the unit's key has none).
    """

    code: str
    robot: str
    robot_sha256: str
    limits: str | None = None

    def expecting(self, limits: str | None) -> CacheSeal:
        """The seal of an entry computed under the limits of fingerprint ``limits``."""
        return dataclasses.replace(self, limits=limits)

    def header(self, path: InsidePath | Path) -> dict[str, Any]:
        """What the entry ``path`` (``<kind>-<key>.json``) must say about itself."""
        kind, _, key = Path(path.name).stem.partition("-")
        return {
            "schema": CACHE_SCHEMA, "package": package_version(), "code_sha256": self.code, "kind": kind, "key": key,
            "robot": self.robot, "robot_sha256": self.robot_sha256, "limits_sha256": self.limits,
        }  # fmt: skip

    def tag(self, header: dict[str, Any], field: str, entries: Any) -> str:
        """HMAC-SHA256 of the header and the entries (as read back) under the key of the writer."""
        secret = hashlib.sha256(
            json.dumps([header["schema"], header["package"], header["code_sha256"], header["robot_sha256"]]).encode()
        ).digest()
        message = dumps_strict({"header": header, "field": field, "entries": entries}, sort_keys=True)
        return hmac.new(secret, message.encode(), hashlib.sha256).hexdigest()

    def sealed(self, path: InsidePath | Path, field: str, entries: Any) -> dict[str, Any]:
        """The file's content: ``{"seal": header and tag, field: entries}``."""
        clean = loads_strict(dumps_strict(entries))  # as it will be read back (NaN as null, tuples as lists)
        header = self.header(path)
        return {"seal": {**header, "tag": self.tag(header, field, clean)}, field: clean}

    def problem(self, path: InsidePath | Path, data: dict[str, Any], field: str) -> str | None:
        """None if ``data`` (the parsed file ``path``) carries this run's seal of its ``field``, else why not."""
        seal = data.get("seal")
        if not isinstance(seal, dict):
            return "it carries no seal (not written by this version of heubr_gait)"
        expected = self.header(path)
        for name in ORDER:  # the robot and the limits first: a mix-up of robots is named as one
            want = expected[name]
            if seal.get(name) != want:
                return f"its seal's {name} is {shown(seal.get(name))}, not this run's {shown(want)}"
        tag = seal.get("tag")
        if not isinstance(tag, str) or not hmac.compare_digest(tag, self.tag(expected, field, data[field])):
            return "its content does not match its seal (edited after it was written)"
        return None


def recheck_point(
    robot: Robot,
    gait: str,
    point: Any,
    D: float,
    Tc: float,
    limits: Limits,
    settings: SearchSettings,
) -> str | None:
    """None if the cached ``point`` (a point record) is feasible at step ``D`` [m], cycle time ``Tc`` [s], else why not.

    Its record must say feasible, at ``(D, Tc)``, with parameters of that step and cycle time, and those
    parameters run again at ``settings.confirm_dt`` against ``limits`` must hold every limit.
    """
    where = f"gait {gait} D {D:g} m at Tc {Tc:g} s"
    if not isinstance(point, dict) or not point.get("feasible") or not isinstance(point.get("params"), dict):
        return f"its point {where} has no feasible parameters"
    if abs(point["D"] - D) > SAME or abs(point["Tc"] - Tc) > SAME:
        return f"its point {where} is recorded at D {point['D']:g} m, Tc {point['Tc']:g} s"
    try:
        params = GaitParameters(**point["params"])
    except (TypeError, ValueError, HeubrGaitError):
        return f"its point {where} has no valid gait parameters"
    if not (math.isclose(params.D, D, abs_tol=SAME) and math.isclose(params.Tc, Tc, abs_tol=SAME)):
        return f"its point {where} has the parameters of D {params.D:g} m, Tc {params.Tc:g} s"
    dt = settings.confirm_dt
    try:
        ev = evaluate(gait, params.replace(dt=dt), limits, dt, robot, settings.force_split)
    except HeubrGaitError as e:
        return f"its point {where} cannot be planned when run again ({e})"
    if not ev.feasible:
        return f"its point {where} does not hold when run again at {dt * 1e3:g} ms ({ev.binding})"
    return None


def recheck_frontier(
    robot: Robot, gait: str, entries: list[dict[str, Any]], limits: Limits, settings: SearchSettings
) -> str | None:
    """None if every cached frontier entry's point (its longest step) holds when run again, else the first reason."""
    for e in entries:
        if e["max_D_m"] is None:
            continue
        problem = recheck_point(robot, gait, e["point"], e["max_D_m"], e["Tc"], limits, settings)
        if problem is not None:
            return problem
    return None


def deciding(entries: list[dict[str, Any]], reference_Tc: float) -> list[dict[str, Any]]:
    """The entries that decide a frontier's answers (its longest step, its top speed, its step at ``reference_Tc``).

    The same rules as :class:`~heubr_gait.envelope.frontier.GaitFrontier`; ``reference_Tc`` in [s].
    """
    ok = [e for e in entries if e["max_D_m"] is not None]
    if not ok:
        return []
    picked = [
        max(ok, key=lambda e: e["max_D_m"]),
        max(ok, key=lambda e: (round(e["max_D_m"] / e["Tc"], 12), e["max_D_m"])),
        *(e for e in ok if abs(e["Tc"] - reference_Tc) < SAME),
    ]
    out: list[dict[str, Any]] = []
    for e in picked:
        if all(e is not o for o in out):
            out.append(e)
    return out


def recheck_row(
    robot: Robot, gait: str, Tc: float, Ds: list[float], points: list[dict[str, Any]], limits: Limits,
    settings: SearchSettings,
) -> str | None:  # fmt: skip
    """None if a cached ``--D`` row is at ``(Ds, Tc)`` and its longest feasible point holds again, else why not."""
    for p, D in zip(points, Ds, strict=True):
        if abs(p["D"] - D) > SAME or abs(p["Tc"] - Tc) > SAME:
            return f"its point {p['D']:g} m, {p['Tc']:g} s is not the grid's {D:g} m, {Tc:g} s"
    ok = [p for p in points if p["feasible"]]
    if not ok:
        return None
    best = max(ok, key=lambda p: p["D"])
    return recheck_point(robot, gait, best, best["D"], Tc, limits, settings)
