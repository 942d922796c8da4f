"""The names of an output folder and its manifests: which names are heubr_gait's, what a manifest lists.

A manifest ``DIR/.heubr_gait-<command>.json`` names the command and lists, relative to ``DIR``, every file
it wrote (``docs/outputs.md``, "Output folder rules"); it is read through the open folder without following
a link (:func:`read_manifest`). Used by :class:`heubr_gait.io.files.OutputFolder`, which re-exports the names.
"""

from __future__ import annotations

import errno
import os
import re
from collections.abc import Iterable
from pathlib import PurePosixPath

from heubr_gait.exceptions import OutputError
from heubr_gait.io.jsonio import loads_bounded
from heubr_gait.io.nofollow import open_dir, read_at

LOCK_NAME = ".heubr_gait.lock"
"""The lock file of an output folder; it exists only while a run holds the folder."""
STAGE_PREFIX = ".heubr_gait-stage."
"""Start of a staging folder's name: ``.heubr_gait-stage.<command>.<pid>.<random>``."""
CACHE_NAME = ".cache"
"""The per-row cache of the envelope commands, ``DIR/.cache``: heubr_gait's in a folder that holds a manifest."""
MAX_MANIFEST_BYTES = 10_000_000
"""Largest manifest read [bytes]."""
MANIFEST = re.compile(r"\.heubr_gait-([a-z][a-z_-]{0,40})\.json")
"""A manifest's name."""
MANIFEST_TMP = re.compile(r"\.\.heubr_gait-[a-z][a-z_-]{0,40}\.json\.[^/]*\.tmp")
"""A manifest's temporary file (a killed run's)."""


def manifest_name(command: str) -> str:
    """The manifest file of ``command`` (``heubr-compare-gaits`` -> ``.heubr_gait-compare-gaits.json``)."""
    key = command.removeprefix("heubr-")
    if not MANIFEST.fullmatch(f".heubr_gait-{key}.json"):
        raise ValueError(f"not a command name: {command!r}")
    return f".heubr_gait-{key}.json"


def safe_relative(text: object) -> bool:
    """A relative path of plain names (no ``..``, no absolute path, no empty part)."""
    if not isinstance(text, str) or not text or len(text) > 1000 or "\x00" in text or "\\" in text:
        return False
    parts = text.split("/")
    if infrastructure(parts[0]) or parts[0] == CACHE_NAME:  # never the lock, a manifest, a staging folder
        return False
    return all(part not in ("", ".", "..") for part in parts) and not PurePosixPath(text).is_absolute()


def read_manifest(folder: int, name: str, where: str) -> tuple[str, tuple[str, ...]]:
    """The command and the files (relative paths) the manifest ``name`` of the open ``folder`` lists.

    ``where``: the folder's path, for the messages.

    Raises:
        OutputError: the manifest is not a small regular file (a link is not followed) of the documented form.
    """
    fix = "if the outputs of that folder are not needed, remove the folder by hand; else name another --out"
    try:
        data = loads_bounded(read_at(folder, name, MAX_MANIFEST_BYTES).decode("utf-8"))  # depth bounded first
    except OSError as e:
        if e.errno in (errno.ELOOP, errno.EINVAL, errno.EFBIG, errno.EISDIR):
            raise OutputError(where, f"its manifest {name} is not a small regular file; {fix}") from e
        raise OutputError(where, f"its manifest {name} cannot be read ({e.strerror or e}); {fix}") from e
    except (UnicodeDecodeError, ValueError, RecursionError) as e:
        raise OutputError(where, f"its manifest {name} cannot be read ({e}); {fix}") from e
    files = data.get("files") if isinstance(data, dict) else None
    command = data.get("command") if isinstance(data, dict) else None
    if not isinstance(command, str) or not isinstance(files, list) or not all(safe_relative(f) for f in files):
        raise OutputError(where, f"its manifest {name} is damaged; {fix}")
    return command, tuple(files)


def nested_output(folder: int, name: str) -> bool:
    """A real folder that holds a heubr_gait manifest (another command's output folder)."""
    try:
        fd = open_dir(folder, name)
    except OSError:
        return False
    try:
        return any(MANIFEST.fullmatch(n) for n in os.listdir(fd))
    except OSError:
        return False
    finally:
        os.close(fd)


def infrastructure(name: str) -> bool:
    """The lock, a manifest, a staging folder, a manifest's temporary file."""
    return (
        name == LOCK_NAME
        or name.startswith(STAGE_PREFIX)
        or bool(MANIFEST.fullmatch(name))
        or bool(MANIFEST_TMP.fullmatch(name))
    )


def shown_names(names: Iterable[str], limit: int = 3) -> str:
    """Up to ``limit`` of ``names``, sorted and quoted, and how many more."""
    names = sorted(names)
    text = ", ".join(repr(n) for n in names[:limit])
    return text + (f" and {len(names) - limit} more" if len(names) > limit else "")
