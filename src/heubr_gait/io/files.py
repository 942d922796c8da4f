"""Every output file goes through here: the one atomic writer, the output folder's ownership, lock and publishing.

:func:`write_atomic` writes text or bytes to a temporary file in the target's folder, flushes it and
renames it over the target, so a reader sees the old file or the complete new one; :func:`write_figure`
does the same for a matplotlib figure. :class:`OutputFolder` holds an output folder (``--out``) for one
run of one command, by the rules of ``docs/outputs.md`` ("Output folder rules"): it writes only into a
new, empty or heubr_gait-written folder (a manifest ``DIR/.heubr_gait-<command>.json`` lists what the
command wrote), only names that are absent or its own, and removes only what its manifest lists; the
outputs are built in a staging folder and published only when the run succeeds (:meth:`OutputFolder.publish`),
the report last; the lock ``DIR/.heubr_gait.lock`` is held for the whole run (a second run is refused
with :class:`OutputFolderInUse`). Nothing here follows a symbolic link inside the output folder.
"""

from __future__ import annotations

import contextlib
import errno
import fcntl
import io
import json
import os
import re
import shutil
import stat
import tempfile
from collections.abc import Iterable
from pathlib import Path, PurePosixPath
from types import TracebackType
from typing import Any

from heubr_gait.exceptions import OutputError, OutputFolderInUse
from heubr_gait.io.jsonio import loads_bounded

LOCK_NAME = ".heubr_gait.lock"
"""The lock file of an output folder; it exists only while a run holds the folder."""
STAGE_PREFIX = ".heubr_gait-stage."
"""Start of a staging folder's name: ``.heubr_gait-stage.<command>.<pid>.<random>``."""
CACHE_NAME = ".cache"
"""The per-row cache of the envelope commands, ``DIR/.cache``: heubr_gait's in a folder that holds a manifest."""
MAX_MANIFEST_BYTES = 10_000_000
"""Largest manifest read [bytes]."""
_MANIFEST = re.compile(r"\.heubr_gait-([a-z][a-z_-]{0,40})\.json")
_MANIFEST_TMP = re.compile(r"\.\.heubr_gait-[a-z][a-z_-]{0,40}\.json\.[^/]*\.tmp")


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
    except BaseException as e:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        if isinstance(e, OSError) and not e.filename:  # a full disk: name the file, not only the reason
            e.filename = str(p)
        raise
    return p


def write_figure(fig: Any, path: str | Path, **savefig: Any) -> Path:
    """Render a matplotlib ``fig`` in memory (format from the suffix, PNG if none) and write it atomically."""
    buf = io.BytesIO()
    savefig.setdefault("format", Path(path).suffix.lstrip(".").lower() or "png")
    fig.savefig(buf, **savefig)
    return write_atomic(path, buf.getvalue())


class Interrupted(BaseException):
    """SIGINT or SIGTERM arrived during a run (a BaseException: nothing on the way catches it by mistake).

    Attributes:
        signum: the signal's number.
        outputs_published: it came while the new outputs were moved into place, which were completed first.
    """

    def __init__(self, signum: int, outputs_published: bool = False) -> None:
        super().__init__(f"signal {signum}")
        self.signum = signum
        self.outputs_published = outputs_published


_moving = False
_pending: int | None = None
_received: int | None = None
"""The signal a run received (reset when an output folder is entered): publish refuses to run after one, even
if the :class:`Interrupted` it raised was swallowed on the way (raised inside a finaliser, for example)."""


def interrupt(signum: int) -> None:
    """What a signal handler calls: raise :class:`Interrupted`, or hold the signal during a publish.

    While :meth:`OutputFolder.publish` moves the outputs into place, the signal is held until the moves are
    done (publish raises it then).
    """
    global _pending, _received
    if _moving:
        _pending = signum
        return
    _received = signum
    raise Interrupted(signum)


def manifest_name(command: str) -> str:
    """The manifest file of ``command`` (``heubr-compare-gaits`` -> ``.heubr_gait-compare-gaits.json``)."""
    key = command.removeprefix("heubr-")
    if not _MANIFEST.fullmatch(f".heubr_gait-{key}.json"):
        raise ValueError(f"not a command name: {command!r}")
    return f".heubr_gait-{key}.json"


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


def _lexists(p: Path) -> bool:
    return os.path.lexists(p)


def _is_real_dir(p: Path) -> bool:
    try:
        return stat.S_ISDIR(os.lstat(p).st_mode)
    except OSError:
        return False


def _safe_relative(text: object) -> bool:
    """A relative path of plain names (no ``..``, no absolute path, no empty part)."""
    if not isinstance(text, str) or not text or len(text) > 1000 or "\x00" in text or "\\" in text:
        return False
    parts = text.split("/")
    if _infrastructure(parts[0]) or parts[0] == CACHE_NAME:  # never the lock, a manifest, a staging folder
        return False
    return all(part not in ("", ".", "..") for part in parts) and not PurePosixPath(text).is_absolute()


def read_manifest(path: Path) -> tuple[str, tuple[str, ...]]:
    """The command and the files (relative paths) a manifest lists.

    Raises:
        OutputError: the manifest is not a small regular file of the documented form.
    """
    fix = "if the outputs of that folder are not needed, remove the folder by hand; else name another --out"
    try:
        st = os.lstat(path)
        if not stat.S_ISREG(st.st_mode) or st.st_size > MAX_MANIFEST_BYTES:
            raise OutputError(str(path.parent), f"its manifest {path.name} is not a small regular file; {fix}")
        data = loads_bounded(path.read_text(encoding="utf-8"))  # a depth bound: 100 000 levels recurse
    except (OSError, UnicodeDecodeError, ValueError) as e:
        raise OutputError(str(path.parent), f"its manifest {path.name} cannot be read ({e}); {fix}") from None
    files = data.get("files") if isinstance(data, dict) else None
    command = data.get("command") if isinstance(data, dict) else None
    if not isinstance(command, str) or not isinstance(files, list) or not all(_safe_relative(f) for f in files):
        raise OutputError(str(path.parent), f"its manifest {path.name} is damaged; {fix}")
    return command, tuple(files)


def _nested_output(p: Path) -> bool:
    """A real folder that holds a heubr_gait manifest (another command's output folder)."""
    if not _is_real_dir(p):
        return False
    try:
        return any(_MANIFEST.fullmatch(name) for name in os.listdir(p))
    except OSError:
        return False


def _infrastructure(name: str) -> bool:
    """The lock, a manifest, a staging folder, a manifest's temporary file."""
    return (
        name == LOCK_NAME
        or name.startswith(STAGE_PREFIX)
        or bool(_MANIFEST.fullmatch(name))
        or bool(_MANIFEST_TMP.fullmatch(name))
    )


def _shown_names(names: Iterable[str], limit: int = 3) -> str:
    names = sorted(names)
    text = ", ".join(repr(n) for n in names[:limit])
    return text + (f" and {len(names) - limit} more" if len(names) > limit else "")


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

    Raises:
        OutputError: ``path`` is empty, exists and is not a folder, cannot be created or written,
            holds files heubr_gait did not write, or a name the run writes belongs to someone else.
        OutputFolderInUse: another run holds the folder.
    """

    def __init__(self, path: str | Path, command: str = "heubr_gait", names: Iterable[str] = ()) -> None:
        if str(path) == "":
            raise OutputError("", "is empty; name a folder (it is created if missing)")
        self.path = Path(path)
        self.command = command
        self.names = tuple(names)
        self.manifest = self.path / manifest_name(command)
        self._fd: int | None = None
        self._stage: Path | None = None
        self._created = False
        self._claimed = False

    # ------------------------------------------------------------ entry and exit
    def __enter__(self) -> OutputFolder:
        global _received
        _received = None
        p = self.path
        if p.exists() and not p.is_dir():
            raise OutputError(str(p), "exists and is not a folder; name a folder (it is created if missing)")
        if p.is_dir():
            self._check(self.names)  # before the lock: a folder that is not ours gets no lock file either
        else:
            try:
                p.mkdir(parents=True, exist_ok=True)
            except OSError as e:
                raise OutputError(str(p), f"cannot be created ({e.strerror or e}); name a writable folder") from e
            self._created = True
        try:
            self._lock()
        except BaseException:
            self._release(failed=True)
            raise
        try:
            self._check(self.names)  # again, under the lock
            self._clean_stale()
            if not _lexists(self.manifest):
                self._write_manifest(())
                self._claimed = True
            self._stage = Path(tempfile.mkdtemp(prefix=f"{STAGE_PREFIX}{self._key}.{os.getpid()}.", dir=p))
        except BaseException:
            self._release(failed=True)
            raise
        return self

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

    def _release(self, failed: bool) -> None:
        if self._stage is not None:
            shutil.rmtree(self._stage, ignore_errors=True)
            self._stage = None
        if failed and self._claimed and not _lexists(self.path / CACHE_NAME):
            with contextlib.suppress(OSError, OutputError):
                if not read_manifest(self.manifest)[1]:  # a first run that failed leaves no claim behind
                    self.manifest.unlink()
        self._unlock()
        if failed and self._created:
            with contextlib.suppress(OSError):
                self.path.rmdir()  # only if empty

    # ------------------------------------------------------------ ownership
    def _manifests(self) -> dict[str, tuple[str, ...]]:
        """Every manifest of the folder: its file name -> the files it lists."""
        found = {}
        for name in os.listdir(self.path):
            if _MANIFEST.fullmatch(name):
                found[name] = read_manifest(self.path / name)[1]
        return found

    def own_files(self) -> tuple[str, ...]:
        """The files this command's manifest lists (none if there is no manifest)."""
        return read_manifest(self.manifest)[1] if _lexists(self.manifest) else ()

    def _check(self, names: Iterable[str]) -> None:
        """Refuse a folder heubr_gait does not own, and a name the run writes that is not absent or its own."""
        p = self.path
        try:
            entries = os.listdir(p)
            manifests = self._manifests()
        except OSError as e:
            raise OutputError(str(p), f"cannot be read ({e.strerror or e}); name a readable folder") from e
        owner = {f.split("/")[0]: name for name, files in manifests.items() for f in files}
        if manifests:
            owner.setdefault(CACHE_NAME, "")
        foreign = [n for n in entries if not _infrastructure(n) and n not in owner and not _nested_output(p / n)]
        if foreign and not manifests:
            raise OutputError(
                str(p),
                f"holds files heubr_gait did not write ({_shown_names(foreign)}); name a new or empty folder "
                "(it is created if missing), or one an earlier run of this command wrote",
            )
        mine = self.manifest.name
        for name in names:
            if not _lexists(p / name) or owner.get(name) == mine:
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
        write_atomic(self.manifest, text + "\n")

    def _clean_stale(self) -> None:
        """Remove what a killed run left: staging folders of processes that are gone, a manifest's temporary file."""
        for name in os.listdir(self.path):
            target = self.path / name
            if name.startswith(STAGE_PREFIX) and _is_real_dir(target):
                fields = name[len(STAGE_PREFIX) :].split(".")
                pid = int(fields[1]) if len(fields) >= 2 and fields[1].isdigit() else -1
                if not _alive(pid) or pid == os.getpid():
                    shutil.rmtree(target, ignore_errors=True)
            elif _MANIFEST_TMP.fullmatch(name) and not _is_real_dir(target):
                target.unlink(missing_ok=True)

    # ------------------------------------------------------------ publishing
    def publish(self, last: str) -> None:
        """Move every file of :attr:`stage` into the folder, ``last`` (the report) at the end.

        Files of this command's earlier run that this run does not write are
        removed (they are listed in its manifest); nothing else is touched.

        Raises:
            OutputError: a name to write is not absent or this command's, or a folder stands where a file goes.
        """
        if _received is not None:  # a signal came and its Interrupted was lost: the run must not publish
            raise Interrupted(_received)
        stage, out = self.stage, self.path
        new = sorted(_files_under(stage))
        self._check({f.split("/")[0] for f in new})
        old = set(self.own_files())
        # Ctrl-C and SIGTERM wait until the moves are done (interrupt()): the folder holds the old outputs or
        # the new ones, never a mix.
        global _moving, _pending
        _moving, done = True, False
        try:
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
            done = True
        finally:
            _moving, signum, _pending = False, _pending, None
            if signum is not None:
                raise Interrupted(signum, outputs_published=done)

    def _place(self, rel: str, old: set[str]) -> None:
        out = self.path
        parts = rel.split("/")
        here = out
        for i, part in enumerate(parts[:-1]):
            here = here / part
            if _is_real_dir(here):
                continue
            if _lexists(here):
                if not here.is_symlink() and "/".join(parts[: i + 1]) not in old:
                    raise OutputError(str(out), f"{'/'.join(parts[: i + 1])!r} is not a folder; move it away")
                here.unlink()  # a link (never followed) or a file of ours where a folder goes
            here.mkdir()
        target = out / rel
        if _is_real_dir(target):
            raise OutputError(str(out), f"holds a folder {rel!r} where a file goes; move it away")
        os.replace(self.stage / rel, target)

    # ------------------------------------------------------------ the lock
    def _lock(self) -> None:
        lock = self.path / LOCK_NAME
        clear = f"if no run is using {str(self.path)!r}, remove it by hand (rm -r {str(lock)!r})"
        for _ in range(100):
            try:
                st = os.lstat(lock)
            except FileNotFoundError:
                st = None
            except OSError as e:
                raise OutputError(str(self.path), f"cannot be read ({e.strerror or e}); name a readable folder") from e
            if st is not None and not stat.S_ISREG(st.st_mode):
                kind = "symbolic link" if stat.S_ISLNK(st.st_mode) else "folder" if stat.S_ISDIR(st.st_mode) else \
                    "special file"  # fmt: skip
                raise OutputError(str(self.path), f"its lock {LOCK_NAME} is a {kind}, not a lock file; {clear}")
            try:
                fd = os.open(lock, os.O_RDWR | os.O_CREAT | os.O_NOFOLLOW | os.O_NONBLOCK, 0o644)
            except OSError as e:
                if e.errno in (errno.ELOOP, errno.EISDIR):
                    raise OutputError(str(self.path), f"its lock {LOCK_NAME} is not a lock file; {clear}") from e
                reason = f"cannot be written ({e.strerror or e}); name a writable folder"
                raise OutputError(str(self.path), reason) from e
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError as e:
                holder = _read_pid(fd)
                try:
                    same = os.path.samestat(os.fstat(fd), os.lstat(lock))
                except FileNotFoundError:
                    same = False
                os.close(fd)
                if e.errno in (errno.EWOULDBLOCK, errno.EAGAIN, errno.EACCES):
                    if holder is not None and not _alive(holder):
                        # The run that wrote it is gone; a process it left (a worker) still holds the file.
                        if same:
                            with contextlib.suppress(FileNotFoundError):
                                lock.unlink()
                        continue
                    who = f"process {holder}" if holder is not None else "another process"
                    reason = f"in use by another run ({who} holds {LOCK_NAME}); wait for it or use another --out"
                    raise OutputFolderInUse(str(self.path), reason) from e
                raise OutputError(str(self.path), f"cannot be locked ({e.strerror or e}); {clear}") from e
            # The holder before us removes the file before it unlocks: a lock on a removed file is no lock.
            try:
                same = os.path.samestat(os.fstat(fd), os.stat(lock, follow_symlinks=False))
            except FileNotFoundError:
                same = False
            if same:
                os.ftruncate(fd, 0)
                os.write(fd, f"{os.getpid()}\n".encode())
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


def _discard(out: Path, rel: str) -> None:
    """Remove the file ``out/rel`` of an earlier run, if it is still a file or a link below real folders."""
    here = out
    parts = rel.split("/")
    for part in parts[:-1]:
        here = here / part
        if not _is_real_dir(here):
            return
    target = here / parts[-1]
    if _lexists(target) and not _is_real_dir(target):
        target.unlink()


def _prune(out: Path, removed: Iterable[str]) -> None:
    """Remove the folders of removed files that are now empty, deepest first."""
    folders = {"/".join(rel.split("/")[:i]) for rel in removed for i in range(1, rel.count("/") + 1)}
    for rel in sorted(folders, key=lambda f: -f.count("/")):
        target = out / rel
        if _is_real_dir(target):
            with contextlib.suppress(OSError):
                target.rmdir()
