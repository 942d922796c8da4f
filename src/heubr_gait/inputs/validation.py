"""The one place that validates what comes from outside: case names and fields, input files, numbers, bounds.

Every check raises one of our exceptions (exit 2 in the command-line tools) whose message names the value, the
bound and the fix. The resource bounds are module constants checked before any work starts, listed with their
values in ``docs/cli.md`` (options and bounds):

- samples: :data:`MAX_SAMPLES_PER_CYCLE` (``Tc / dt``), :data:`MAX_SAMPLES_PER_RUN` (a compare run),
  :data:`MAX_BATCH_CANDIDATES` and :data:`MAX_BATCH_SAMPLES` (one ``plan_cycles`` or ``cycle_dynamics_batch``);
- input files: :data:`MAX_CASES`, :data:`MAX_INPUT_FILE_BYTES`, :data:`MAX_NESTING_DEPTH`, :data:`MAX_KEY_CHARS`;
- simulation: :data:`MAX_SIM_STEPS_PER_CASE` (``cycles * Tc / sim_step``), :data:`MAX_REPLAY_STEPS_PER_CASE`;
- envelope: :data:`MAX_ENVELOPE_POINTS`, :data:`MAX_GRID_VALUES`, :data:`MAX_JOBS`,
  :data:`MAX_FRONTIER_EVALUATIONS` (coarse evaluations one frontier sweep could need at most).

Case names are restricted to :data:`CASE_NAME_RULE` (they become folder names) and always resolved inside the
output folder (:func:`case_folder`).
"""

from __future__ import annotations

import argparse
import math
import os
import re
from collections.abc import Callable, Iterable, Mapping
from pathlib import Path

from heubr_gait.exceptions import InvalidParameter, TooMuchWork, shown
from heubr_gait.gaits import UNUSED_FIELDS as UNUSED_FIELDS  # re-exported: the case-file rules
from heubr_gait.gaits.parameters import CASE_FIELD_RANGES, EVENT_ORDERS, HIP_PATHS, field_names, finite_real
from heubr_gait.io.reading import MAX_INPUT_FILE_BYTES as MAX_INPUT_FILE_BYTES  # re-exported: the bounds table
from heubr_gait.io.text_shape import MAX_KEY_CHARS as MAX_KEY_CHARS  # re-exported: the bounds table above
from heubr_gait.io.text_shape import MAX_NESTING_DEPTH as MAX_NESTING_DEPTH
from heubr_gait.limits import FRICTION_RANGE  # the friction limit's admissible range

MAX_SAMPLES_PER_CYCLE = 100_000
"""Most samples ``Tc / dt`` of one planned cycle (100 s at 1 ms, or 2 s at 20 us)."""
MAX_SAMPLES_PER_RUN = 400_000
"""Most samples over every case of one ``compare_gaits`` run (it bounds the CSV written; ``docs/cli.md``)."""
MAX_BATCH_CANDIDATES = 4_096
"""Most candidates of one :func:`~heubr_gait.planning.cycle.plan_cycles` or
:func:`~heubr_gait.dynamics.inverse.cycle_dynamics_batch` call."""
MAX_BATCH_SAMPLES = 1_000_000
"""Most samples over the candidates of one batch call (it bounds the memory of the cycles and their dynamics)."""
MAX_CASES = 100
"""Most cases in one case file."""
MAX_SIM_STEPS_PER_CASE = 500_000
"""Most MuJoCo steps of one case, ``cycles * Tc / sim_step``."""
MAX_REPLAY_STEPS_PER_CASE = 100_000
"""Most RK4 steps of one strict replay, ``Tc / replay_step``."""
MAX_ENVELOPE_POINTS = 1_000
"""Most (gait, D, Tc) points of one envelope sweep (each costs up to a few hundred cycle evaluations)."""
MAX_GRID_VALUES = 200
"""Most values of one ``--D`` or ``--Tc`` of the envelope."""
MAX_JOBS = 64
"""Most local worker processes of the envelope."""
MAX_FRONTIER_EVALUATIONS = 2_000_000
"""Most coarse evaluations a frontier sweep (frontier and sensitivity) may need in the worst case."""
FRONTIER_RESOLUTION_RANGE = (0.001, 0.1)
"""The frontier's resolution in D [m]."""
FPS_RANGE = (1.0, 240.0)
"""Admissible frames per second of an animation."""
MIN_STEP_S = 1e-5
"""Least simulation or replay step [s]."""

CASE_NAME_RULE = "1 to 64 of letters, digits, '_', '.', '-', not starting with '.' or '-'"
_CASE_NAME = re.compile(r"[A-Za-z0-9_][A-Za-z0-9_.\-]{0,63}", re.ASCII)
RESERVED_NAMES = frozenset(
    {"figures", "report.json", "report.md", "animation.html", "simulation.json", "simulation.md", "simulation.html"}
)
"""Output names a case may not take (compared case-insensitively)."""

TEXT_FIELDS: dict[str, tuple[str, ...]] = {"event_order": EVENT_ORDERS, "hip_path": HIP_PATHS}
"""Case fields that take a word, with their valid values (every other field is a real number)."""


# ---------------------------------------------------------------- case names and fields
def check_case_name(name: object) -> str:
    """Return ``name`` if it is a safe case name (:data:`CASE_NAME_RULE`), else raise :class:`InvalidParameter`."""
    fix = "rename the case"
    if not isinstance(name, str) or not _CASE_NAME.fullmatch(name):
        raise InvalidParameter("case name", name, CASE_NAME_RULE, fix=fix)
    if name.lower() in RESERVED_NAMES:
        raise InvalidParameter("case name", name, f"must not be an output name {sorted(RESERVED_NAMES)}", fix=fix)
    return name


def case_folder(out: Path, name: str) -> Path:
    """The folder of case ``name`` inside ``out``; raises :class:`InvalidParameter` unless it is a child of ``out``."""
    folder = out / check_case_name(name)
    if folder.parent.resolve() != out.resolve() or folder.name != name:
        raise InvalidParameter("case name", name, f"must name a folder inside {str(out)!r}", fix="rename the case")
    return folder


def check_unique_names(names: Iterable[str]) -> None:
    """Refuse two cases whose names differ only in letter case (or not at all): their folders would collide."""
    seen: dict[str, str] = {}
    for name in names:
        key = name.lower()
        if key in seen:
            raise InvalidParameter(
                "case name",
                name,
                f"must differ from {seen[key]!r} (names are folders; letter case does not count)",
                fix="rename one of the two cases",
            )
        seen[key] = name


def check_case_fields(gait: str, fields: Mapping[str, object], refused: Mapping[str, str] | None = None) -> None:
    """Refuse case-file fields that would not be honoured exactly, before the parameters are built.

    Args:
        gait: the case's gait letter (already checked).
        fields: the case's fields other than ``gait``.
        refused: field name -> why this tool refuses it (for example ``dt`` in a simulation).

    Raises:
        InvalidParameter: an unknown field, a field the tool refuses, a field the gait does not use, a value that is
            not a finite real number, or one beyond :data:`CASE_FIELD_RANGES`.
    """
    valid = field_names()
    for name, value in fields.items():
        if name not in valid:
            raise InvalidParameter(str(name), value, f"unknown field; valid fields are {list(valid)}")
        if refused and name in refused:
            raise InvalidParameter(name, value, refused[name], fix=f"remove {name} from the case")
        if name in UNUSED_FIELDS.get(gait, ()):  # the gait's own (heubr_gait.gaits.gait(gait).unused_fields)
            raise InvalidParameter(
                name, value, f"gait {gait} does not use {name} (it would be ignored)", fix=f"remove {name}"
            )
        if name in TEXT_FIELDS:
            if value not in TEXT_FIELDS[name]:
                raise InvalidParameter(name, value, f"must be one of {list(TEXT_FIELDS[name])}")
            continue
        x = finite_real(name, value)
        if name in CASE_FIELD_RANGES:
            lo, hi, unit = CASE_FIELD_RANGES[name]
            if not lo < x <= hi:
                raise InvalidParameter(name, value, f"{lo:g} < {name} <= {hi:g} {unit}")


# ---------------------------------------------------------------- resource bounds
def check_samples_per_cycle(Tc: float, dt: float, field: str = "dt", where: str = "") -> int:
    """The number of samples of a cycle ``Tc / dt``; raises :class:`TooMuchWork` beyond :data:`MAX_SAMPLES_PER_CYCLE`.

    Computed without allocating anything (``dt`` may be 1e-300).
    """
    n = Tc / dt
    if not n <= MAX_SAMPLES_PER_CYCLE:
        raise TooMuchWork(
            field,
            dt,
            f"Tc / {field} = {Tc:g} / {dt:g} = {n:.3g} samples per cycle > {MAX_SAMPLES_PER_CYCLE}",
            where=where,
            fix=f"use {field} >= {Tc / MAX_SAMPLES_PER_CYCLE:.3g} s",
        )
    return math.ceil(n - 1e-9)


def check_batch_size(field: str, n: int) -> None:
    """Raise :class:`TooMuchWork` if a batch call is given more than :data:`MAX_BATCH_CANDIDATES` items."""
    if n > MAX_BATCH_CANDIDATES:
        raise TooMuchWork(
            field, n, f"at most {MAX_BATCH_CANDIDATES} candidates per call", fix="call it on chunks of the list"
        )


def check_batch_samples(field: str, n: int) -> None:
    """Raise :class:`TooMuchWork` if a batch call's candidates have more than :data:`MAX_BATCH_SAMPLES` samples."""
    if n > MAX_BATCH_SAMPLES:
        raise TooMuchWork(
            f"samples of {field}",
            n,
            f"at most {MAX_BATCH_SAMPLES} samples over the candidates of one call",
            fix="call it on chunks of the list, or use a larger dt",
        )


def check_total(field: str, total: float, bound: int, what: str, fix: str) -> None:
    """Raise :class:`TooMuchWork` if ``total`` exceeds ``bound`` (``what`` says what is counted)."""
    if not total <= bound:
        raise TooMuchWork(field, total, f"{what} must be <= {bound}", fix=fix)


ENVELOPE_D_RANGE = (0.0, 5.0)
"""Admissible step lengths of the envelope grid, ``0 < D <= 5`` [m]."""
ENVELOPE_TC_RANGE = (0.1, 10.0)
"""Admissible cycle times of the envelope grid, ``0.1 <= Tc <= 10`` [s]."""


def check_envelope_grid(D: Iterable[float], Tc: Iterable[float], gaits: Iterable[str], confirm_dt: float) -> None:
    """Refuse an envelope grid with values out of range or more than :data:`MAX_ENVELOPE_POINTS` points."""
    D, Tc, gaits = list(D), list(Tc), list(gaits)
    for x in D:
        if not ENVELOPE_D_RANGE[0] < x <= ENVELOPE_D_RANGE[1]:
            raise InvalidParameter("--D", x, f"0 < D <= {ENVELOPE_D_RANGE[1]:g} m", fix="drop it from --D")
    for x in Tc:
        if not ENVELOPE_TC_RANGE[0] <= x <= ENVELOPE_TC_RANGE[1]:
            raise InvalidParameter(
                "--Tc", x, f"{ENVELOPE_TC_RANGE[0]:g} <= Tc <= {ENVELOPE_TC_RANGE[1]:g} s", fix="drop it from --Tc"
            )
        check_samples_per_cycle(x, confirm_dt, field="confirm_dt")
    n = len(D) * len(Tc) * len(gaits)
    if n > MAX_ENVELOPE_POINTS:
        raise TooMuchWork(
            "grid points",
            n,
            f"gaits x D x Tc = {len(gaits)} x {len(D)} x {len(Tc)} = {n} > {MAX_ENVELOPE_POINTS}",
            fix="use fewer --D or --Tc values or fewer --gaits",
        )


def check_frontier_budget(
    n_tc: int,
    n_gaits: int,
    n_variants: int,
    searches_per_entry: int,
    evaluations_per_search: int,
    refine: int,
    sensitivity_tc: int | None = None,
) -> int:
    """The worst-case coarse evaluations of a frontier sweep; :class:`TooMuchWork` beyond the bound.

    The bound: :data:`MAX_FRONTIER_EVALUATIONS`.

    ``n_tc`` cycle times (plus ``2 refine`` refined ones) per gait, ``sensitivity_tc`` of them (all if
    None) per sensitivity variant, each entry at most ``searches_per_entry`` point searches of at most
    ``evaluations_per_search``.
    """
    if n_tc < 1:
        raise InvalidParameter("--Tc", [], "the frontier needs at least one cycle time", fix="give --Tc")
    per_gait = n_tc + 2 * refine
    entries = n_gaits * (per_gait + n_variants * min(per_gait, sensitivity_tc or per_gait))
    n = entries * searches_per_entry * evaluations_per_search
    if n > MAX_FRONTIER_EVALUATIONS:
        raise TooMuchWork(
            "evaluations",
            n,
            f"frontier entries x searches x evaluations = {entries} x {searches_per_entry} x "
            f"{evaluations_per_search} = {n} > {MAX_FRONTIER_EVALUATIONS}",
            fix="use fewer --Tc values, a coarser --resolution, fewer --gaits or --sensitivity limits",
        )
    return n


def check_output_file(option: str, path: str | os.PathLike[str]) -> Path:
    """``path`` if a file can be written there: a non-empty name, not a folder, in an existing folder.

    Checked before any work is spent (``--out FILE`` of the scripts).

    Raises:
        InvalidParameter: an empty name, a folder, a special file, or a folder that does not exist.
    """
    text = os.fspath(path) if isinstance(path, os.PathLike) else path
    if not isinstance(text, str) or not text.strip():
        raise InvalidParameter(option, text, "must name a file", fix=f"give {option} FILE.json")
    p = Path(text)
    if p.is_dir():
        raise InvalidParameter(option, text, "is a folder, not a file", fix=f"give {option} FOLDER/FILE.json")
    if p.exists() and not p.is_file():
        raise InvalidParameter(option, text, "is not a regular file", fix="name a regular file")
    if not p.parent.is_dir():
        raise InvalidParameter(
            option, text, f"its folder {str(p.parent)!r} does not exist", fix="create the folder first"
        )
    return p


def check_call_samples(field: str, n: int) -> None:
    """Raise :class:`TooMuchWork` if one library call is given more than :data:`MAX_BATCH_SAMPLES` samples.

    The bound of a batch (:func:`check_batch_samples`), for a motion given as arrays
    (:func:`heubr_gait.dynamics.inverse.inverse_dynamics`): checked before its results are allocated.
    """
    if n > MAX_BATCH_SAMPLES:
        raise TooMuchWork(
            f"samples of {field}",
            n,
            f"at most {MAX_BATCH_SAMPLES} samples per call",
            fix="call it on chunks of the motion, or sample it more coarsely",
        )


def check_cache_dir(path: Path) -> Path:
    """``path`` if it is a folder or does not exist yet; raises :class:`InvalidParameter` if it is anything else.

    A link to a folder is the folder the user named; a link to nothing (dangling) is refused, as a file is.
    """
    if path.is_symlink() and not path.exists():
        raise InvalidParameter(
            "--cache-dir", str(path), "is a link to nothing", fix="name a folder, remove the link, or drop --cache-dir"
        )
    if path.exists() and not path.is_dir():
        raise InvalidParameter("--cache-dir", str(path), "must be a folder", fix="name a folder or drop --cache-dir")
    return path


# ---------------------------------------------------------------- command-line numbers (argparse types)
def _finite_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError as e:
        raise argparse.ArgumentTypeError(f"{shown(text)} is not a number") from e
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"{shown(text)} must be finite")
    return value


def finite_float(text: str) -> float:
    """An argparse type: a finite number (its range is checked where it is used)."""
    return _finite_float(text)


def positive_float(text: str) -> float:
    """An argparse type: a finite number > 0."""
    value = _finite_float(text)
    if not value > 0:
        raise argparse.ArgumentTypeError(f"{shown(text)} must be a finite number > 0")
    return value


def nonnegative_float(text: str) -> float:
    """An argparse type: a finite number >= 0."""
    value = _finite_float(text)
    if not value >= 0:
        raise argparse.ArgumentTypeError(f"{shown(text)} must be a finite number >= 0")
    return value


def float_in_range(lower: float, upper: float, unit: str = "", lower_open: bool = False) -> Callable[[str], float]:
    """An argparse type factory: a finite number in ``[lower, upper]`` (``(lower, upper]`` if ``lower_open``)."""
    text_unit = f" {unit}" if unit else ""
    bound = f"{'(' if lower_open else '['}{lower:g}, {upper:g}]{text_unit}"

    def parse(text: str) -> float:
        value = _finite_float(text)
        low_ok = value > lower if lower_open else value >= lower
        if not (low_ok and value <= upper):
            raise argparse.ArgumentTypeError(f"{shown(text)} must be in {bound}")
        return value

    return parse


def int_in_range(lower: int, upper: int | None = None) -> Callable[[str], int]:
    """An argparse type factory: an integer in ``[lower, upper]`` (no upper bound if None)."""

    def parse(text: str) -> int:
        try:
            value = int(text) if len(text) <= 20 else None
        except ValueError as e:
            raise argparse.ArgumentTypeError(f"{shown(text)} is not an integer") from e
        if value is None or value < lower or (upper is not None and value > upper):
            bound = f"in [{lower}, {upper}]" if upper is not None else f">= {lower}"
            raise argparse.ArgumentTypeError(f"{shown(text)} must be an integer {bound}")
        return value

    return parse


friction_arg = float_in_range(*FRICTION_RANGE, lower_open=True)
"""argparse type of ``--friction``: ``0 < mu <= 10``."""
fps_arg = float_in_range(*FPS_RANGE, unit="frames/s")
"""argparse type of ``--fps``: 1 to 240 frames per second."""
