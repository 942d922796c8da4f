"""Gait cases: the paper's four presets, or a TOML file of cases.

A case file has one table per case, named by the case, with ``gait`` (``A``,
``B`` or ``C``) and any subset of the gait parameters; the rest take the
defaults of that gait (:func:`heubr_gait.gait_params.gait_parameters`)::

    ["C_long"]      # quote names with dots; [A_D0.3] also works (dotted keys are joined back)
    gait = "C"
    D = 0.6
    Tc = 1.8
"""

from __future__ import annotations

import sys
from pathlib import Path

from heubr_gait.comparison import Case
from heubr_gait.exceptions import HeubrGaitError, InvalidParameter
from heubr_gait.gait_params import PRESETS, check_gait, gait_parameters

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

PAPER_CASES: tuple[str, ...] = ("A_D0.3", "A_D0.5", "B_D0.5", "C_D0.5")


class CaseFileError(HeubrGaitError):
    """A case file cannot be read or has no cases."""

    def __init__(self, path: str, reason: str) -> None:
        self.path = path
        self.reason = reason
        super().__init__(f"case file {path!r}: {reason}")


def paper_cases() -> list[Case]:
    """The paper's four cases of section IV."""
    return [Case(name, *PRESETS[name]) for name in PAPER_CASES]


def _flatten_dotted(data: dict, prefix: str = "") -> dict:
    """Undo TOML's dotted-key nesting: ``[A_D0.3]`` is read as table ``A_D0`` holding ``3``."""
    out: dict = {}
    for key, value in data.items():
        name = f"{prefix}.{key}" if prefix else str(key)
        if (
            isinstance(value, dict)
            and "gait" not in value
            and value
            and all(isinstance(v, dict) for v in value.values())
        ):
            out.update(_flatten_dotted(value, name))
        else:
            out[name] = value
    return out


def load_cases(path: str | Path) -> list[Case]:
    """Read a TOML case file.

    Raises:
        CaseFileError: the file is missing, not TOML, or has no case tables.
        InvalidParameter: a case has an unknown gait or field or a value out of bounds
            (the message names the case).
    """
    p = Path(path)
    try:
        data = tomllib.loads(p.read_text())
    except FileNotFoundError as e:
        raise CaseFileError(str(p), "file not found") from e
    except (OSError, UnicodeDecodeError) as e:
        raise CaseFileError(str(p), f"cannot be read ({e})") from e
    except tomllib.TOMLDecodeError as e:
        raise CaseFileError(str(p), f"not valid TOML ({e})") from e
    cases = []
    for name, table in _flatten_dotted(data).items():
        if not isinstance(table, dict):
            raise CaseFileError(str(p), f"top-level key {name!r} must be a table [name] of a case")
        fields = dict(table)
        if "gait" not in fields:
            raise InvalidParameter("gait", None, "every case needs gait = 'A', 'B' or 'C'", where=f"case {name}")
        gait = fields.pop("gait")
        try:
            check_gait(gait)
            params = gait_parameters(str(gait), fields)
        except InvalidParameter as e:
            raise InvalidParameter(e.field, e.value, e.bound, where=f"case {name}") from e
        cases.append(Case(name, str(gait), params))
    if not cases:
        raise CaseFileError(str(p), "no cases: add a table such as [my_case] with gait = 'C'")
    return cases
