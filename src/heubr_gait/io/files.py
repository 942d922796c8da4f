"""Every output file goes through here: the one atomic writer, the output folder's ownership, lock and publishing.

:func:`write_atomic` writes text or bytes to a temporary file in the target's folder, flushes it and
renames it over the target, so a reader sees the old file or the complete new one; :func:`write_figure`
does the same for a matplotlib figure. :class:`OutputFolder` holds an output folder (``--out``) for one
run of one command, by the rules of ``docs/outputs.md`` ("Output folder rules"): it writes only into a
new, empty or heubr_gait-written folder (a manifest ``DIR/.heubr_gait-<command>.json`` lists what the
command wrote), only names that are absent or its own, and removes only what its manifest lists; the
outputs are built in a staging folder and published only when the run succeeds (:meth:`OutputFolder.publish`),
the report last; the lock ``DIR/.heubr_gait.lock`` is held for the whole run (a second run is refused
with :class:`OutputFolderInUse`). :class:`InsidePath` names a file or folder below a folder the user
named (the envelope's cache ``DIR/.cache``, or ``--cache-dir``).

Nothing here follows a link inside the output folder: the folder the user named is opened once and
every name below it is opened relative to it, one component at a time, with ``O_NOFOLLOW``
(:mod:`heubr_gait.io.nofollow`); files are replaced by a rename, so a hard link is never written
through; the lock is refused unless it is a regular file with one name. Signals that come while the
folder is being set up, published or released wait until that step is done (:func:`interrupt`).
"""

from __future__ import annotations

import contextlib
import errno
import fcntl
import io
import json
import os
import secrets
import stat
import tempfile
from collections.abc import Iterable
from pathlib import Path
from types import TracebackType
from typing import Any

from heubr_gait.exceptions import OutputError, OutputFolderInUse
from heubr_gait.io.interrupts import Interrupted, held, interrupt, outputs_published
from heubr_gait.io.interrupts import state as _signal_state
from heubr_gait.io.manifest import (
    CACHE_NAME,
    LOCK_NAME,
    MANIFEST,
    MANIFEST_TMP,
    MAX_MANIFEST_BYTES,
    STAGE_PREFIX,
    infrastructure,
    manifest_name,
    nested_output,
    read_manifest,
    shown_names,
)
from heubr_gait.io.nofollow import (
    FOLDER_FLAGS,
    MAX_CACHE_ENTRY_BYTES,
    InsidePath,
    is_dir_at,
    kind,
    lstat_at,
    named,
    open_dir,
    payload,
    remove_path,
    rmdir_path,
    rmtree_at,
    unlink_at,
    walked,
    write_at,
)

__all__ = [
    "CACHE_NAME",
    "LOCK_NAME",
    "MAX_CACHE_ENTRY_BYTES",
    "MAX_MANIFEST_BYTES",
    "STAGE_PREFIX",
    "InsidePath",
    "Interrupted",
    "OutputFolder",
    "interrupt",
    "make_folder",
    "manifest_name",
    "outputs_published",
    "published_path",
    "read_manifest",
    "write_atomic",
    "write_figure",
]

_stages: dict[str, tuple[Path, int]] = {}
"""The staging folders held by this process: their path (as text) -> (path, open descriptor)."""


def _in_stage(p: Path) -> tuple[int, tuple[str, ...]] | None:
    """The descriptor of the held staging folder ``p`` is in and ``p``'s parts below it, if any."""
    for stage, fd in _stages.values():
        for mine, other in ((p, stage), (Path(os.path.abspath(p)), Path(os.path.abspath(stage)))):
            n = len(other.parts)
            if len(mine.parts) > n and mine.parts[:n] == other.parts:
                return fd, mine.parts[n:]
    return None


def write_atomic(path: str | Path | InsidePath, data: str | bytes) -> Path:
    """Write ``data`` (text as UTF-8, or bytes) to ``path`` atomically and return the path.

    The parent folder is created if missing. The file ends up with mode 0644. A path in a held
    staging folder, or an :class:`InsidePath`, is written without following a link below that folder.
    """
    if isinstance(path, InsidePath):
        path.write(data)
        return Path(str(path))
    p = Path(path)
    data_bytes = payload(data)
    staged = _in_stage(p)
    if staged is not None:
        fd, parts = staged
        try:
            with walked(fd, parts[:-1], create=True) as folder:
                write_at(folder, parts[-1], data_bytes)
        except OSError as e:
            raise named(e, p) from None
        return p
    p.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=p.parent, prefix=f".{p.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data_bytes)
            f.flush()
            os.fsync(f.fileno())
        os.chmod(tmp, 0o644)
        os.replace(tmp, p)
    except BaseException as e:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        if isinstance(e, OSError) and not e.filename:  # a full disk: name the file, not only the reason
            e.filename = str(p)
        raise
    return p


def make_folder(path: str | os.PathLike[str]) -> Path:
    """Make the folder ``path`` and its missing parents; in a held staging folder no link below it is followed."""
    p = Path(path)
    staged = _in_stage(p)
    if staged is None:
        p.mkdir(parents=True, exist_ok=True)
        return p
    fd, parts = staged
    try:
        with walked(fd, parts, create=True):
            pass
    except OSError as e:
        raise named(e, p) from None
    return p


def write_figure(fig: Any, path: str | Path, **savefig: Any) -> Path:
    """Render a matplotlib ``fig`` in memory (format from the suffix, PNG if none) and write it atomically."""
    buf = io.BytesIO()
    savefig.setdefault("format", Path(path).suffix.lstrip(".").lower() or "png")
    fig.savefig(buf, **savefig)
    return write_atomic(path, buf.getvalue())


def published_path(path: str | os.PathLike[str]) -> str:
    """``path`` with a staging folder left out: where a staged file goes once published."""
    parts = Path(path).parts
    return str(Path(*[x for x in parts if not x.startswith(STAGE_PREFIX)])) if parts else str(path)


def _alive(pid: int) -> bool:
    """Whether process ``pid`` exists."""
    if pid <= 0:
        return False
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


class OutputFolder:
    """An output folder held for one run of ``command`` (a context manager); the rules are the module's.

    Args:
        path: the folder (``--out``), created if missing.
        command: the command's name, for example ``heubr-compare-gaits``; it names the manifest.
        names: the top-level names the run will write (checked before any work; :meth:`publish`
            checks the names it really writes again).

    On entry the folder is checked (a new, empty or heubr_gait folder; the names
    absent or the command's own), locked, a killed run's staging folder removed,
    the folder claimed (the manifest written if missing) and a staging folder
    :attr:`stage` made. On exit the staging folder is removed and the lock released.
    ``path`` itself is opened as named; nothing below it is followed (a link at any level).

    Raises:
        OutputError: ``path`` is empty, exists and is not a folder, cannot be created or written,
            holds files heubr_gait did not write, or a name the run writes belongs to someone else;
            its lock is not a regular file with one name.
        OutputFolderInUse: another run holds the folder.
    """

    def __init__(self, path: str | Path, command: str = "heubr_gait", names: Iterable[str] = ()) -> None:
        if str(path) == "":
            raise OutputError("", "is empty; name a folder (it is created if missing)")
        self.path = Path(path)
        self.command = command
        self.names = tuple(names)
        self.manifest = self.path / manifest_name(command)
        self._dir: int | None = None
        self._fd: int | None = None
        self._stage: Path | None = None
        self._stage_fd: int | None = None
        self._created = False
        self._claimed = False

    # ------------------------------------------------------------ entry and exit
    def __enter__(self) -> OutputFolder:
        _signal_state.received, _signal_state.published = None, False
        try:
            with held():
                self._enter()
        except BaseException:
            self._release(failed=True)
            raise
        return self

    def _enter(self) -> None:
        p = self.path
        if p.exists() and not p.is_dir():
            raise OutputError(str(p), "exists and is not a folder; name a folder (it is created if missing)")
        if not p.is_dir():
            try:
                p.mkdir(parents=True, exist_ok=True)
            except OSError as e:
                raise OutputError(str(p), f"cannot be created ({e.strerror or e}); name a writable folder") from e
            self._created = True
        try:
            self._dir = os.open(p, FOLDER_FLAGS)
        except OSError as e:
            raise OutputError(str(p), f"cannot be read ({e.strerror or e}); name a readable folder") from e
        self._check(self.names)  # before the lock: a folder that is not ours gets no lock file either
        self._lock()
        self._check(self.names)  # again, under the lock
        self._clean_stale()
        if lstat_at(self._dir, self.manifest.name) is None:
            self._write_manifest(())
            self._claimed = True
        name = f"{STAGE_PREFIX}{self._key}.{os.getpid()}.{secrets.token_hex(4)}"
        try:
            os.mkdir(name, 0o700, dir_fd=self._dir)
            self._stage = p / name
            self._stage_fd = open_dir(self._dir, name)
        except OSError as e:
            raise OutputError(str(p), f"cannot be written ({e.strerror or e}); name a writable folder") from e
        _stages[str(self._stage)] = (self._stage, self._stage_fd)

    def __exit__(
        self, exc_type: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None
    ) -> None:
        self._release(failed=exc_type is not None)

    @property
    def stage(self) -> Path:
        """The staging folder of this run, inside the output folder; its content is published by :meth:`publish`."""
        if self._stage is None:
            raise RuntimeError("the output folder is not held")
        return self._stage

    @property
    def _key(self) -> str:
        return self.manifest.name.removeprefix(".heubr_gait-").removesuffix(".json")

    @property
    def _folder(self) -> int:
        if self._dir is None:
            raise RuntimeError("the output folder is not held")
        return self._dir

    def cache(self, *parts: str) -> InsidePath:
        """The envelope's cache ``DIR/.cache`` (``parts``: a folder below it), for :class:`InsidePath` writes.

        Raises:
            OutputError: ``.cache`` or a part below it exists and is not a real folder (a link, a file).
        """
        path = InsidePath(self.path, (CACHE_NAME, *parts))
        path.check_folder(str(self.path), "give --no-cache")
        return path

    def _release(self, failed: bool) -> None:
        try:
            with held():
                self._free(failed)
        except Interrupted:
            if self._dir is not None or self._fd is not None:  # it came before the step was held: free again
                with held():
                    self._free(True)
            raise

    def _free(self, failed: bool) -> None:
        """Remove the staging folder (and a failed first run's claim), release the lock, close the folder."""
        if self._stage is not None:
            _stages.pop(str(self._stage), None)
            if self._stage_fd is not None:
                os.close(self._stage_fd)
                self._stage_fd = None
            if self._dir is not None:
                rmtree_at(self._dir, self._stage.name)
            self._stage = None
        if failed and self._claimed and self._dir is not None and lstat_at(self._dir, CACHE_NAME) is None:
            with contextlib.suppress(OSError, OutputError):
                if not self.own_files():  # a first run that failed leaves no claim behind
                    unlink_at(self._dir, self.manifest.name)
        self._unlock()
        if self._dir is not None:
            os.close(self._dir)
            self._dir = None
        if failed and self._created:
            with contextlib.suppress(OSError):
                self.path.rmdir()  # only if empty

    # ------------------------------------------------------------ ownership
    def _manifests(self) -> dict[str, tuple[str, ...]]:
        """Every manifest of the folder: its file name -> the files it lists."""
        where = str(self.path)
        return {n: read_manifest(self._folder, n, where)[1] for n in os.listdir(self._folder) if MANIFEST.fullmatch(n)}

    def own_files(self) -> tuple[str, ...]:
        """The files this command's manifest lists (none if there is no manifest)."""
        if lstat_at(self._folder, self.manifest.name) is None:
            return ()
        return read_manifest(self._folder, self.manifest.name, str(self.path))[1]

    def _check(self, names: Iterable[str]) -> None:
        """Refuse a folder heubr_gait does not own, and a name the run writes that is not absent or its own."""
        p, fd = self.path, self._folder
        try:
            entries = os.listdir(fd)
            manifests = self._manifests()
        except OSError as e:
            raise OutputError(str(p), f"cannot be read ({e.strerror or e}); name a readable folder") from e
        owner = {f.split("/")[0]: name for name, files in manifests.items() for f in files}
        if manifests:
            owner.setdefault(CACHE_NAME, "")
        foreign = [n for n in entries if not infrastructure(n) and n not in owner and not nested_output(fd, n)]
        if foreign and not manifests:
            raise OutputError(
                str(p),
                f"holds files heubr_gait did not write ({shown_names(foreign)}); name a new or empty folder "
                "(it is created if missing), or one an earlier run of this command wrote",
            )
        mine = self.manifest.name
        for name in names:
            if lstat_at(fd, name) is None or owner.get(name) == mine:
                continue
            if owner.get(name):
                other = owner[name].removeprefix(".heubr_gait-").removesuffix(".json")
                raise OutputError(
                    str(p),
                    f"{name!r} is an output of {other} (listed in {owner[name]}); {self.command} does not replace "
                    "it: name another --out for this command",
                )
            raise OutputError(
                str(p),
                f"{name!r} is there and {self.command} did not write it; move it away or name another --out",
            )

    def _write_manifest(self, files: Iterable[str]) -> None:
        text = json.dumps({"command": self.command, "files": sorted(set(files))}, indent=1)
        try:
            write_at(self._folder, self.manifest.name, (text + "\n").encode())
        except OSError as e:
            raise named(e, self.manifest) from None

    def _clean_stale(self) -> None:
        """Remove what a killed run left: staging folders of processes that are gone, a manifest's temporary file."""
        fd = self._folder
        for name in os.listdir(fd):
            if name.startswith(STAGE_PREFIX) and is_dir_at(fd, name):
                fields = name[len(STAGE_PREFIX) :].split(".")
                pid = int(fields[1]) if len(fields) >= 2 and fields[1].isdigit() else -1
                if not _alive(pid) or pid == os.getpid():
                    rmtree_at(fd, name)
            elif MANIFEST_TMP.fullmatch(name):
                unlink_at(fd, name)

    # ------------------------------------------------------------ publishing
    def publish(self, last: str) -> None:
        """Move every file of :attr:`stage` into the folder, ``last`` (the report) at the end.

        Files of this command's earlier run that this run does not write are
        removed (they are listed in its manifest); nothing else is touched.

        Raises:
            OutputError: a name to write is not absent or this command's, or a folder stands where a file goes.
        """
        if _signal_state.received is not None:  # a signal came and its Interrupted was lost: do not publish
            raise Interrupted(_signal_state.received)
        stage, out = self.stage, self._folder
        new = sorted(_files_under(stage))
        self._check({f.split("/")[0] for f in new})
        old = set(self.own_files())
        # Ctrl-C and SIGTERM wait until the moves are done (interrupt()): the folder holds the old outputs or
        # the new ones, never a mix.
        with held():
            self._write_manifest(old | set(new))  # a publish cut short still lists everything it may have moved
            for rel in new:
                if rel != last:
                    self._place(rel, old)
            gone = sorted(old - set(new))
            for rel in gone:
                _discard(out, rel)
            _prune(out, gone)
            if last in new:
                self._place(last, old)
            self._write_manifest(new)
            _signal_state.published = True

    def _place(self, rel: str, old: set[str]) -> None:
        parts = rel.split("/")
        stage_fd = self._stage_fd
        if stage_fd is None:
            raise RuntimeError("the output folder is not held")
        fd = os.dup(self._folder)
        try:
            for i, part in enumerate(parts[:-1]):
                st = lstat_at(fd, part)
                if st is not None and not stat.S_ISDIR(st.st_mode):
                    if not stat.S_ISLNK(st.st_mode) and "/".join(parts[: i + 1]) not in old:
                        raise OutputError(str(self.path), f"{'/'.join(parts[: i + 1])!r} is not a folder; move it away")
                    os.unlink(part, dir_fd=fd)  # a link (never followed) or a file of ours where a folder goes
                    st = None
                if st is None:
                    os.mkdir(part, dir_fd=fd)
                nxt = open_dir(fd, part)
                os.close(fd)
                fd = nxt
            if is_dir_at(fd, parts[-1]):
                raise OutputError(str(self.path), f"holds a folder {rel!r} where a file goes; move it away")
            with walked(stage_fd, parts[:-1]) as src:
                os.replace(parts[-1], parts[-1], src_dir_fd=src, dst_dir_fd=fd)
        finally:
            os.close(fd)

    # ------------------------------------------------------------ the lock
    def _lock(self) -> None:
        folder = self._folder
        lock = self.path / LOCK_NAME
        clear = f"if no run is using {str(self.path)!r}, remove it by hand (rm -r {str(lock)!r})"
        for _ in range(100):
            try:
                st = lstat_at(folder, LOCK_NAME)
            except OSError as e:
                raise OutputError(str(self.path), f"cannot be read ({e.strerror or e}); name a readable folder") from e
            if st is not None:
                self._check_lock(st, clear)
            try:
                fd = os.open(LOCK_NAME, os.O_RDWR | os.O_CREAT | os.O_NOFOLLOW | os.O_NONBLOCK, 0o644, dir_fd=folder)
            except OSError as e:
                if e.errno in (errno.ELOOP, errno.EISDIR):
                    raise OutputError(str(self.path), f"its lock {LOCK_NAME} is not a lock file; {clear}") from e
                reason = f"cannot be written ({e.strerror or e}); name a writable folder"
                raise OutputError(str(self.path), reason) from e
            try:
                self._check_lock(os.fstat(fd), clear)  # a hard link made between the two looks
            except OutputError:
                os.close(fd)
                raise
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError as e:
                holder = _read_pid(fd)
                now = lstat_at(folder, LOCK_NAME)
                same = now is not None and os.path.samestat(os.fstat(fd), now)
                os.close(fd)
                if e.errno in (errno.EWOULDBLOCK, errno.EAGAIN, errno.EACCES):
                    if holder is not None and not _alive(holder):
                        # The run that wrote it is gone; a process it left (a worker) still holds the file.
                        if same:
                            with contextlib.suppress(FileNotFoundError):
                                os.unlink(LOCK_NAME, dir_fd=folder)
                        continue
                    who = f"process {holder}" if holder is not None else "another process"
                    reason = f"in use by another run ({who} holds {LOCK_NAME}); wait for it or use another --out"
                    raise OutputFolderInUse(str(self.path), reason) from e
                raise OutputError(str(self.path), f"cannot be locked ({e.strerror or e}); {clear}") from e
            # The holder before us removes the file before it unlocks: a lock on a removed file is no lock.
            now = lstat_at(folder, LOCK_NAME)
            mine = os.fstat(fd)
            if now is not None and os.path.samestat(mine, now) and mine.st_nlink == 1:
                os.ftruncate(fd, 0)
                os.write(fd, f"{os.getpid()}\n".encode())
                self._fd = fd
                return
            os.close(fd)
        raise OutputFolderInUse(str(self.path), "in use: its lock keeps changing hands; try again")

    def _check_lock(self, st: os.stat_result, clear: str) -> None:
        """Refuse a lock that is not a regular file with one name (a link, a folder, a hard link to a file)."""
        if not stat.S_ISREG(st.st_mode):
            raise OutputError(str(self.path), f"its lock {LOCK_NAME} is a {kind(st)}, not a lock file; {clear}")
        if st.st_nlink != 1:
            raise OutputError(
                str(self.path),
                f"its lock {LOCK_NAME} is a hard link ({st.st_nlink} names of one file), not a lock file; {clear}",
            )

    def _unlock(self) -> None:
        if self._fd is None:
            return
        if self._dir is not None:
            now = lstat_at(self._dir, LOCK_NAME)
            if now is not None and os.path.samestat(os.fstat(self._fd), now):
                with contextlib.suppress(FileNotFoundError):
                    os.unlink(LOCK_NAME, dir_fd=self._dir)
        os.close(self._fd)
        self._fd = None


def _read_pid(fd: int) -> int | None:
    """The process id a lock file names, if any."""
    try:
        text = os.pread(fd, 32, 0).decode("ascii", "replace").strip()
    except OSError:
        return None
    return int(text) if text.isdigit() else None


def _files_under(folder: Path) -> list[str]:
    """Every file below ``folder`` (links not followed), as relative paths with ``/``."""
    found = []
    for root, dirs, files in os.walk(folder):
        rel = Path(root).relative_to(folder)
        found += [(rel / f).as_posix() for f in files]
        found += [(rel / d).as_posix() for d in dirs if (Path(root) / d).is_symlink()]
    return found


def _discard(out: int, rel: str) -> None:
    """Remove the file ``out/rel`` of an earlier run, if it is still a file or a link below real folders."""
    remove_path(out, rel)


def _prune(out: int, removed: Iterable[str]) -> None:
    """Remove the folders of removed files that are now empty, deepest first (below real folders only)."""
    folders = {"/".join(rel.split("/")[:i]) for rel in removed for i in range(1, rel.count("/") + 1)}
    for rel in sorted(folders, key=lambda f: -f.count("/")):
        rmdir_path(out, rel)
