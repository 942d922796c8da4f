"""The archive of frontier points confirmed feasible at 1 ms: a committed JSON list, read as untrusted input.

``heubr_gait/data/frontier_archive.json`` (:func:`load_archive`, through :mod:`importlib.resources`) lists
``{"gait", "D_m", "Tc_s", "params", "robot"}`` records: a step ``D_m`` [m] of ``gait`` at cycle time ``Tc_s``
[s] on ``robot``, with the :class:`~heubr_gait.gaits.parameters.GaitParameters` (``params``, every field)
that make it feasible at 1 ms under that robot's URDF limits (10 mm ZMP margin, friction 0.8, the default
force split). The frontier (:mod:`heubr_gait.envelope.frontier`) adds each archived cycle time within its range
to its entries, starts every entry from the archived points near it, and confirms an archived point at its own
cycle time again under the run's limits: so it reaches every archived point, and an archived point is never
an answer unless it holds again (the archive is re-confirmed, not trusted). ``scripts/update_frontier_archive.py``
adds a run's confirmed frontier points, through :func:`write_archive`: the whole new archive validated strictly
before it atomically replaces the old one.
"""

from __future__ import annotations

import dataclasses
import hashlib
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

from heubr_gait.exceptions import HeubrGaitError
from heubr_gait.gaits import gait_letters
from heubr_gait.gaits.parameters import GaitParameters
from heubr_gait.io.files import write_atomic
from heubr_gait.io.jsonio import dumps_strict, loads_strict
from heubr_gait.io.reading import read_input_file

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
        return {"gait": self.gait, "D_m": self.D_m, "Tc_s": self.Tc_s, "params": dataclasses.asdict(self.params),
                "robot": self.robot}  # fmt: skip


def default_archive_path() -> Path:
    """The committed archive (``heubr_gait/data/frontier_archive.json``)."""
    return Path(str(resources.files("heubr_gait").joinpath("data").joinpath(ARCHIVE_NAME)))


def parse_archive(text: str, path: str = ARCHIVE_NAME) -> tuple[ArchivedPoint, ...]:
    """The records of an archive's text, validated (:class:`ArchiveError` names the first bad one)."""
    try:
        data = loads_strict(text)
    except (ValueError, RecursionError) as e:
        raise ArchiveError(path, f"not valid strict JSON ({e})") from e
    if not isinstance(data, list) or len(data) > MAX_ARCHIVE_POINTS:
        raise ArchiveError(path, f"must be a JSON list of at most {MAX_ARCHIVE_POINTS} records")
    out = []
    for i, rec in enumerate(data):
        if not isinstance(rec, dict) or set(rec) != set(RECORD_KEYS):
            raise ArchiveError(path, f"record {i} must have exactly the keys {list(RECORD_KEYS)}")
        known = gait_letters()
        if rec["gait"] not in known or not isinstance(rec["robot"], str) or not isinstance(rec["params"], dict):
            raise ArchiveError(path, f"record {i}: gait in {list(known)}, robot a name, params an object")
        given = rec["params"].values()
        numbers = [rec["D_m"], rec["Tc_s"], *(v for v in given if v is not None and not isinstance(v, str))]
        if not all(_finite(x) for x in numbers):
            raise ArchiveError(path, f"record {i}: D_m, Tc_s and every numeric parameter must be finite numbers")
        try:
            params = GaitParameters(**rec["params"])
        except (TypeError, ValueError, HeubrGaitError) as e:
            raise ArchiveError(path, f"record {i}: params are not valid gait parameters ({e})") from e
        if abs(params.D - rec["D_m"]) > 1e-12 or abs(params.Tc - rec["Tc_s"]) > 1e-12:
            raise ArchiveError(path, f"record {i}: D_m and Tc_s must equal params' D and Tc")
        out.append(ArchivedPoint(rec["gait"], float(rec["D_m"]), float(rec["Tc_s"]), params, rec["robot"]))
    return tuple(out)


def _finite(x: object) -> bool:
    """A finite real number (not a bool)."""
    return isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)


def read_bounded_text(path: str | Path, max_bytes: int, error: Callable[[str, str], HeubrGaitError]) -> str:
    """The UTF-8 text of the JSON file ``path``, at most ``max_bytes`` bytes; else ``error(path, reason)``.

    The package's one reader (:func:`heubr_gait.io.reading.read_input_file`): a FIFO, a device or a folder is
    refused without blocking, the size before reading, the nesting before parsing.
    """
    return read_input_file(path, error, syntax="json", max_bytes=max_bytes, kind="a .json file")


def load_archive(path: str | Path | None = None) -> tuple[ArchivedPoint, ...]:
    """The archive's points (the committed one if ``path`` is None), bounded in size and validated."""
    p = Path(path) if path is not None else default_archive_path()
    return parse_archive(read_bounded_text(p, MAX_ARCHIVE_BYTES, ArchiveError), str(p))


def write_archive(path: str | Path, points: Sequence[ArchivedPoint]) -> Path:
    """Write ``points`` as the archive ``path``: the whole new text validated strictly first, then atomically.

    The text is parsed back (:func:`parse_archive`: strict JSON, finite numbers, every record's step and cycle
    time its parameters') and must give the same points; only then is it written to a temporary file beside
    ``path`` and renamed over it (:func:`heubr_gait.io.files.write_atomic`), so a reader sees the old archive or
    the complete new one, and an archive that would not load is never written.

    Raises:
        ArchiveError: the new archive would not be valid (nothing is written).
    """
    text = archive_text(points)
    if len(text.encode()) > MAX_ARCHIVE_BYTES:
        raise ArchiveError(str(path), f"the new archive would be larger than {MAX_ARCHIVE_BYTES} bytes; not written")
    back = parse_archive(text, str(path))
    if sorted(back, key=_order) != sorted(points, key=_order):
        raise ArchiveError(str(path), "the new archive does not read back as written; not written")
    return write_atomic(path, text)


def _order(p: ArchivedPoint) -> tuple[str, str, float, float]:
    return (p.robot, p.gait, p.Tc_s, p.D_m)


def archive_text(points: Sequence[ArchivedPoint]) -> str:
    """The archive file's text: one record per line, sorted by robot, gait, Tc and D."""
    ordered = sorted(points, key=_order)
    return "[\n" + ",\n".join(dumps_strict(p.to_dict(), sort_keys=True) for p in ordered) + "\n]\n"


def archive_fingerprint(points: Sequence[ArchivedPoint]) -> str:
    """SHA-256 of the archive's records (enters the frontier's cache key)."""
    return hashlib.sha256(archive_text(points).encode()).hexdigest()


def points_for(points: Sequence[ArchivedPoint], robot_name: str, gait: str) -> list[ArchivedPoint]:
    """The archived points of ``gait`` on the robot named ``robot_name``, by cycle time."""
    return sorted((p for p in points if p.robot == robot_name and p.gait == gait), key=lambda p: (p.Tc_s, p.D_m))
