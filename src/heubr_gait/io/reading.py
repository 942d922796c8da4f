"""The package's one reader of a file from outside: a regular UTF-8 file of bounded size and shape.

Below every stage: robots (URDF, robot spec), limits, cases and the envelope's archive read through
:func:`read_input_file`. The bounds of what an input may ask for are :mod:`heubr_gait.inputs.validation`.
"""

from __future__ import annotations

import errno
import os
import stat
from collections.abc import Callable
from pathlib import Path

from heubr_gait.exceptions import HeubrGaitError, shown
from heubr_gait.io.text_shape import MAX_KEY_CHARS, MAX_NESTING_DEPTH, check_text_shape

MAX_INPUT_FILE_BYTES = 1_000_000
"""Largest case file or limit file [bytes]."""
__all__ = ["MAX_INPUT_FILE_BYTES", "MAX_KEY_CHARS", "MAX_NESTING_DEPTH", "read_input_file"]

_SYNTAXES = ("toml", "json", "xml", "text")


def _refuse_special(p: Path, error: Callable[[str, str], HeubrGaitError], kind: str) -> None:
    """Refuse ``p`` before it is opened unless it is (a link to) a regular file; a missing file is left to open."""
    try:
        info = os.stat(p)
    except FileNotFoundError:
        return
    except RuntimeError as e:  # pragma: no cover - a loop some Python versions report so
        raise error(str(p), f"cannot be read ({e})") from None
    except OSError as e:  # a symlink loop (ELOOP), a name too long, a folder not searchable
        if e.errno == errno.ELOOP:
            raise error(str(p), f"is a symlink loop; name {kind} itself") from None
        raise error(str(p), f"cannot be read ({e.strerror or e})") from None
    if not stat.S_ISREG(info.st_mode):
        raise error(str(p), f"is not a regular file; name {kind}")


def read_input_file(
    path: str | os.PathLike[str],
    error: Callable[[str, str], HeubrGaitError],
    syntax: str | None = None,
    max_bytes: int = MAX_INPUT_FILE_BYTES,
    kind: str = "a .toml or .json file",
) -> str:
    """The text of a file from outside: a readable regular UTF-8 file of bounded size and shape.

    The one reader of the package's inputs (case, limit, envelope, robot spec and URDF files); anything else
    is refused, one line naming the file, the reason and the fix.

    ``error(path, reason)`` builds the exception to raise (for example ``CaseFileError``). ``path`` must be a
    ``str`` or ``os.PathLike``. A device (``/dev/zero``), a FIFO, a socket or a folder is refused before it is
    opened (and again on the open file, which is opened without blocking); a file of more than ``max_bytes``
    bytes (default :data:`MAX_INPUT_FILE_BYTES`) before it is read; a text nested more than
    :data:`MAX_NESTING_DEPTH` levels or with a key longer than :data:`MAX_KEY_CHARS` characters
    (:func:`check_text_shape`) before it is parsed. ``syntax``: ``"toml"``, ``"json"``, ``"xml"`` or
    ``"text"`` (no shape check here: an XML text is bounded by its own reader,
    :func:`heubr_gait.robots.urdf_file.parse_root`); by default ``"json"`` for a ``.json`` file, else
    ``"toml"``. ``kind`` completes the fix of a file that is not a regular one ("name a .toml or .json file").
    """
    if isinstance(path, bool) or not isinstance(path, (str, os.PathLike)):
        raise error(shown(path), f"is not a path (a str or os.PathLike is needed); name {kind}")
    p = Path(path)
    if syntax is not None and syntax not in _SYNTAXES:
        raise ValueError(f"syntax must be one of {_SYNTAXES}, not {syntax!r}")
    _refuse_special(p, error, kind)
    try:
        fd = os.open(p, os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_NOCTTY", 0))
    except FileNotFoundError as e:
        raise error(str(p), "file not found") from e
    except (OSError, ValueError) as e:  # ValueError: an embedded NUL byte
        raise error(str(p), f"cannot be read ({getattr(e, 'strerror', None) or e})") from None
    try:
        info = os.fstat(fd)
        if not stat.S_ISREG(info.st_mode):
            raise error(str(p), f"is not a regular file; name {kind}")
        if info.st_size > max_bytes:
            raise error(str(p), f"is {info.st_size} bytes, more than the bound {max_bytes}; split it")
        with os.fdopen(fd, "rb", closefd=False) as f:
            raw = f.read(max_bytes + 1)
    except OSError as e:
        raise error(str(p), f"cannot be read ({e.strerror or e})") from None
    finally:
        os.close(fd)
    if len(raw) > max_bytes:
        raise error(str(p), f"is more than the bound {max_bytes} bytes; split it")
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as e:
        raise error(str(p), f"is not UTF-8 text ({e.reason} at byte {e.start})") from None
    syntax = syntax or ("json" if p.suffix.lower() == ".json" else "toml")
    problem = check_text_shape(text, syntax) if syntax in ("toml", "json") else None
    if problem:
        raise error(str(p), problem)
    return text
