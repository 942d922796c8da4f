"""Every output file goes through here: the one atomic writer, the output folder's lock, publishing.

- :func:`write_atomic` writes text or bytes to a temporary file in the target's
  folder, flushes it to disk and renames it over the target (``os.replace``),
  so a reader sees the old file or the complete new one, never a part;
  :func:`write_figure` does the same for a matplotlib figure;
- :class:`OutputFolder` prepares an output folder (``--out``) and holds its
  lock, ``DIR/.heubr_gait.lock`` (``fcntl.flock``), for the whole run: a second
  run into the same folder is refused at once with :class:`OutputFolderInUse`;
- :func:`publish` moves a staged output into the folder, the report last.

Nothing here follows a symbolic link inside the output folder: an old output
that is a link is replaced by the new file, the place it points to is left alone.
"""

from __future__ import annotations

import contextlib
import errno
import fcntl
import io
import os
import shutil
import tempfile
from collections.abc import Iterable
from pathlib import Path
from types import TracebackType
from typing import Any

from heubr_gait.exceptions import OutputError, OutputFolderInUse

LOCK_NAME = ".heubr_gait.lock"
"""The lock file of an output folder; it exists only while a run holds the folder."""


def write_atomic(path: str | Path, data: str | bytes) -> Path:
    """Write ``data`` (text as UTF-8, or bytes) to ``path`` atomically and return the path.

    The parent folder is created if missing. The file ends up with mode 0644.
    """
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    payload = data.encode("utf-8") if isinstance(data, str) else data
    fd, tmp = tempfile.mkstemp(dir=p.parent, prefix=f".{p.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(payload)
            f.flush()
            os.fsync(f.fileno())
        os.chmod(tmp, 0o644)
        os.replace(tmp, p)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise
    return p


def write_figure(fig: Any, path: str | Path, **savefig: Any) -> Path:
    """Render a matplotlib ``fig`` in memory (format from the suffix, PNG if none) and write it atomically."""
    buf = io.BytesIO()
    savefig.setdefault("format", Path(path).suffix.lstrip(".").lower() or "png")
    fig.savefig(buf, **savefig)
    return write_atomic(path, buf.getvalue())


def _remove(target: Path) -> None:
    """Remove an old output: a file or a link is unlinked (never followed), a real folder removed."""
    if target.is_symlink() or not target.is_dir():
        target.unlink(missing_ok=True)
    else:
        shutil.rmtree(target)


def publish(stage: Path, out: Path, last: str) -> None:
    """Move every item of the staging folder ``stage`` into ``out``, replacing old ones, ``last`` at the end."""
    for item in sorted(stage.iterdir(), key=lambda p: p.name == last):
        target = out / item.name
        if target.is_symlink() or target.exists():
            _remove(target)
        os.replace(item, target)


class OutputFolder:
    """An output folder held for one run (a context manager).

    On entry: the folder is created if missing, checked to be a writable folder,
    and locked (``DIR/.heubr_gait.lock``); old copies of the ``reports`` are
    removed, so that a run that fails leaves none. On exit the lock is released
    and its file removed.

    Raises:
        OutputError: ``path`` exists and is not a folder, or cannot be created or written,
            or holds a folder where a report goes.
        OutputFolderInUse: another run holds the folder.
    """

    def __init__(self, path: str | Path, reports: Iterable[str] = ()) -> None:
        self.path = Path(path)
        self.reports = tuple(reports)
        self._fd: int | None = None

    def __enter__(self) -> OutputFolder:
        p = self.path
        if p.exists() and not p.is_dir():
            raise OutputError(str(p), "exists and is not a folder; name a folder (it is created if missing)")
        try:
            p.mkdir(parents=True, exist_ok=True)
        except OSError as e:
            raise OutputError(str(p), f"cannot be created ({e.strerror or e}); name a writable folder") from e
        self._lock()
        try:
            for name in self.reports:
                target = p / name
                if target.is_dir() and not target.is_symlink():
                    raise OutputError(str(p), f"holds a folder named {name!r} where the report goes; remove it")
                target.unlink(missing_ok=True)
        except BaseException:
            self._unlock()
            raise
        return self

    def __exit__(
        self, exc_type: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None
    ) -> None:
        self._unlock()

    def _lock(self) -> None:
        lock = self.path / LOCK_NAME
        for _ in range(100):
            try:
                fd = os.open(lock, os.O_RDWR | os.O_CREAT | os.O_NOFOLLOW, 0o644)
            except OSError as e:
                reason = f"cannot be written ({e.strerror or e}); name a writable folder"
                raise OutputError(str(self.path), reason) from e
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError as e:
                os.close(fd)
                if e.errno in (errno.EWOULDBLOCK, errno.EAGAIN, errno.EACCES):
                    reason = f"in use by another run (it holds {LOCK_NAME}); wait for it or use another --out"
                    raise OutputFolderInUse(str(self.path), reason) from e
                raise OutputError(str(self.path), f"cannot be locked ({e.strerror or e})") from e
            # The holder before us removes the file before it unlocks: a lock on a removed file is no lock.
            try:
                same = os.path.samestat(os.fstat(fd), os.stat(lock, follow_symlinks=False))
            except FileNotFoundError:
                same = False
            if same:
                self._fd = fd
                return
            os.close(fd)
        raise OutputFolderInUse(str(self.path), "in use: its lock keeps changing hands; try again")

    def _unlock(self) -> None:
        if self._fd is None:
            return
        with contextlib.suppress(FileNotFoundError):
            os.unlink(self.path / LOCK_NAME)
        os.close(self._fd)
        self._fd = None
