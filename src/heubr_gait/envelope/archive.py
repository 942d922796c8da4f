"""The archive of frontier points confirmed feasible at 1 ms: a committed JSON list, read as untrusted input.

``heubr_gait/data/frontier_archive.json`` (:func:`load_archive`, through :mod:`importlib.resources`) lists
``{"gait", "D_m", "Tc_s", "params", "robot"}`` records: a step ``D_m`` [m] of ``gait`` at cycle time ``Tc_s``
[s] on ``robot``, with the :class:`~heubr_gait.planning.gait_params.GaitParameters` (``params``, every field)
that make it feasible at 1 ms under that robot's URDF limits (10 mm ZMP margin, friction 0.8, the default
force split). The frontier (:mod:`heubr_gait.envelope.frontier`) adds each archived cycle time within its range
to its entries, starts every entry from the archived points near it, and confirms an archived point at its own
cycle time again under the run's limits: so it reaches every archived point. ``scripts/update_frontier_archive.py``
adds a run's confirmed frontier points.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Sequence
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

from heubr_gait.exceptions import HeubrGaitError
from heubr_gait.planning.gait_params import GAITS, GaitParameters

ARCHIVE_NAME = "frontier_archive.json"
MAX_ARCHIVE_BYTES = 4_000_000
"""The archive file is refused beyond this size."""
MAX_ARCHIVE_POINTS = 5000
RECORD_KEYS = ("gait", "D_m", "Tc_s", "params", "robot")


class ArchiveError(HeubrGaitError):
    """The archive file is unreadable or a record is malformed."""

    def __init__(self, path: str, reason: str) -> None:
        self.path, self.reason = path, reason
        super().__init__(f"frontier archive {path!r}: {reason}; fix the record or restore the committed file")


@dataclass(frozen=True)
class ArchivedPoint:
    """One archived point: a step ``D_m`` [m] of ``gait`` at ``Tc_s`` [s] on ``robot``, and its parameters."""

    gait: str
    D_m: float
    Tc_s: float
    params: GaitParameters
    robot: str

    def to_dict(self) -> dict[str, Any]:
        """The JSON record."""
        import dataclasses

        return {"gait": self.gait, "D_m": self.D_m, "Tc_s": self.Tc_s, "params": dataclasses.asdict(self.params),
                "robot": self.robot}  # fmt: skip


def default_archive_path() -> Path:
    """The committed archive (``heubr_gait/data/frontier_archive.json``)."""
    return Path(str(resources.files("heubr_gait").joinpath("data").joinpath(ARCHIVE_NAME)))


def parse_archive(text: str, path: str = ARCHIVE_NAME) -> tuple[ArchivedPoint, ...]:
    """The records of an archive's text, validated (:class:`ArchiveError` names the first bad one)."""
    try:
        data = json.loads(text)
    except (ValueError, RecursionError) as e:
        raise ArchiveError(path, f"not valid JSON ({e})") from e
    if not isinstance(data, list) or len(data) > MAX_ARCHIVE_POINTS:
        raise ArchiveError(path, f"must be a JSON list of at most {MAX_ARCHIVE_POINTS} records")
    out = []
    for i, rec in enumerate(data):
        if not isinstance(rec, dict) or set(rec) != set(RECORD_KEYS):
            raise ArchiveError(path, f"record {i} must have exactly the keys {list(RECORD_KEYS)}")
        if rec["gait"] not in GAITS or not isinstance(rec["robot"], str) or not isinstance(rec["params"], dict):
            raise ArchiveError(path, f"record {i}: gait in {list(GAITS)}, robot a name, params an object")
        try:
            params = GaitParameters(**rec["params"])
        except (TypeError, HeubrGaitError) as e:
            raise ArchiveError(path, f"record {i}: params are not valid gait parameters ({e})") from e
        if abs(params.D - rec["D_m"]) > 1e-12 or abs(params.Tc - rec["Tc_s"]) > 1e-12:
            raise ArchiveError(path, f"record {i}: D_m and Tc_s must equal params' D and Tc")
        out.append(ArchivedPoint(rec["gait"], float(rec["D_m"]), float(rec["Tc_s"]), params, rec["robot"]))
    return tuple(out)


def load_archive(path: str | Path | None = None) -> tuple[ArchivedPoint, ...]:
    """The archive's points (the committed one if ``path`` is None), bounded in size and validated."""
    p = Path(path) if path is not None else default_archive_path()
    try:
        if p.stat().st_size > MAX_ARCHIVE_BYTES:
            raise ArchiveError(str(p), f"larger than {MAX_ARCHIVE_BYTES} bytes")
        text = p.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as e:
        raise ArchiveError(str(p), f"cannot be read ({e})") from e
    return parse_archive(text, str(p))


def archive_text(points: Sequence[ArchivedPoint]) -> str:
    """The archive file's text: one record per line, sorted by robot, gait, Tc and D."""
    ordered = sorted(points, key=lambda p: (p.robot, p.gait, p.Tc_s, p.D_m))
    return "[\n" + ",\n".join(json.dumps(p.to_dict(), sort_keys=True) for p in ordered) + "\n]\n"


def archive_fingerprint(points: Sequence[ArchivedPoint]) -> str:
    """SHA-256 of the archive's records (enters the frontier's cache key)."""
    return hashlib.sha256(archive_text(points).encode()).hexdigest()


def points_for(points: Sequence[ArchivedPoint], robot: str, gait: str) -> list[ArchivedPoint]:
    """The archived points of ``gait`` on ``robot``, by cycle time."""
    return sorted((p for p in points if p.robot == robot and p.gait == gait), key=lambda p: (p.Tc_s, p.D_m))
