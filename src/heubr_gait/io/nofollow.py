"""Paths inside a folder opened without following a link: the primitives of :mod:`heubr_gait.io.files`.

Every function takes an open folder (a file descriptor of the folder the user named, ``--out DIR`` or
``--cache-dir DIR``) and names below it; each component is opened with ``O_NOFOLLOW`` relative to the
one before (``openat``), so a symbolic link at any level is refused (``ELOOP`` or ``ENOTDIR``), never
followed; files are replaced by a rename inside their folder, so a hard link is never written through.
Only :mod:`heubr_gait.io.files` uses them; :class:`InsidePath` (the envelope's cache) is re-exported there.
"""

from __future__ import annotations

import contextlib
import errno
import os
import secrets
import shutil
import stat
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path

from heubr_gait.exceptions import OutputError

DIR_FLAGS = os.O_RDONLY | os.O_DIRECTORY | os.O_NOFOLLOW | os.O_CLOEXEC
"""Flags of a folder opened below another: a link is refused, not followed."""


FOLDER_FLAGS = os.O_RDONLY | os.O_DIRECTORY | os.O_CLOEXEC
"""The folder the user named (``--out``, ``--cache-dir``) is opened as named; nothing below it is followed."""
MAX_CACHE_ENTRY_BYTES = 64_000_000
"""Largest cache entry read [bytes]; a larger one counts as damaged (it is recomputed)."""


def kind(st: os.stat_result) -> str:
    """What an entry is, in words (``symbolic link``, ``folder``, ``file``, ``special file``)."""
    mode = st.st_mode
    if stat.S_ISLNK(mode):
        return "symbolic link"
    if stat.S_ISDIR(mode):
        return "folder"
    if stat.S_ISREG(mode):
        return "file"
    return "special file"


def payload(data: str | bytes) -> bytes:
    """``data`` as bytes (text as UTF-8)."""
    return data.encode("utf-8") if isinstance(data, str) else data


def named(e: OSError, path: object) -> OSError:
    """``e`` naming ``path`` (a full disk: name the file, not only the reason)."""
    e.filename = str(path)
    return e


def open_dir(parent: int, name: str) -> int:
    """The folder ``name`` of the open folder ``parent`` (a link there raises ``OSError`` ELOOP or ENOTDIR)."""
    if name in ("", ".", "..") or "/" in name:
        raise OSError(errno.EINVAL, "not a plain name", name)
    return os.open(name, DIR_FLAGS, dir_fd=parent)


def walk(root: int, parts: Sequence[str], create: bool = False) -> int:
    """A new descriptor of the folder ``root/parts[0]/parts[1]/...``, every part a real folder.

    With ``create``, a missing part is made (mode 0777 less the umask). The caller closes the result.

    Raises:
        OSError: a part is a link (ELOOP, ENOTDIR), a file (ENOTDIR), missing (ENOENT) or cannot be made.
    """
    fd = os.dup(root)
    try:
        for part in parts:
            try:
                nxt = open_dir(fd, part)
            except FileNotFoundError:
                if not create:
                    raise
                with contextlib.suppress(FileExistsError):
                    os.mkdir(part, dir_fd=fd)
                nxt = open_dir(fd, part)
            os.close(fd)
            fd = nxt
    except BaseException:
        os.close(fd)
        raise
    return fd


@contextlib.contextmanager
def walked(root: int, parts: Sequence[str], create: bool = False) -> Iterator[int]:
    """:func:`walk` as a context manager that closes the folder."""
    fd = walk(root, parts, create)
    try:
        yield fd
    finally:
        os.close(fd)


def lstat_at(folder: int, name: str) -> os.stat_result | None:
    """The entry ``name`` of ``folder`` itself (a link is not followed); None if there is none."""
    try:
        return os.stat(name, dir_fd=folder, follow_symlinks=False)
    except FileNotFoundError:
        return None


def is_dir_at(folder: int, name: str) -> bool:
    """Whether ``name`` in ``folder`` is a real folder (not a link to one)."""
    try:
        st = lstat_at(folder, name)
    except OSError:
        return False
    return st is not None and stat.S_ISDIR(st.st_mode)


def write_at(folder: int, name: str, payload: bytes, mode: int = 0o644) -> None:
    """Write ``payload`` to ``folder/name`` atomically: a new temporary file beside it, then a rename over it.

    Whatever ``name`` was (a file, a hard link, a symbolic link) is replaced, never written through.

    Raises:
        IsADirectoryError: ``name`` is a folder.
        OSError: the folder cannot be written (a full disk, a read-only folder).
    """
    if is_dir_at(folder, name):
        raise IsADirectoryError(errno.EISDIR, "a folder stands where a file goes", name)
    tmp = f".{name[:200]}.{secrets.token_hex(6)}.tmp"
    fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL | os.O_NOFOLLOW | os.O_CLOEXEC, 0o600, dir_fd=folder)
    try:
        try:
            view = memoryview(payload)
            while view:
                view = view[os.write(fd, view) :]
            os.fsync(fd)
            os.fchmod(fd, mode)
        finally:
            os.close(fd)
        os.replace(tmp, name, src_dir_fd=folder, dst_dir_fd=folder)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp, dir_fd=folder)
        raise


def read_at(folder: int, name: str, max_bytes: int) -> bytes:
    """The bytes of the regular file ``folder/name`` (a link is refused), at most ``max_bytes``.

    Raises:
        OSError: ``name`` is a link (ELOOP), not a regular file (EINVAL), larger than ``max_bytes`` (EFBIG),
            or cannot be read.
    """
    fd = os.open(name, os.O_RDONLY | os.O_NOFOLLOW | os.O_NONBLOCK | os.O_CLOEXEC, dir_fd=folder)
    try:
        st = os.fstat(fd)
        if not stat.S_ISREG(st.st_mode):
            raise OSError(errno.EINVAL, "not a regular file", name)
        if st.st_size > max_bytes:
            raise OSError(errno.EFBIG, f"larger than {max_bytes} bytes", name)
        chunks, left = [], max_bytes + 1
        while left > 0:
            chunk = os.read(fd, min(left, 1 << 20))
            if not chunk:
                break
            chunks.append(chunk)
            left -= len(chunk)
        data = b"".join(chunks)
        if len(data) > max_bytes:
            raise OSError(errno.EFBIG, f"larger than {max_bytes} bytes", name)
        return data
    finally:
        os.close(fd)


def unlink_at(folder: int, name: str) -> bool:
    """Remove the entry ``name`` of ``folder`` if it is not a folder (a link itself, never its target)."""
    st = lstat_at(folder, name)
    if st is None or stat.S_ISDIR(st.st_mode):
        return False
    with contextlib.suppress(FileNotFoundError):
        os.unlink(name, dir_fd=folder)
    return True


def rmtree_at(folder: int, name: str) -> None:
    """Remove the real folder ``name`` of ``folder`` and everything in it (links removed, never followed)."""
    if is_dir_at(folder, name):
        shutil.rmtree(name, ignore_errors=True, dir_fd=folder)


def remove_path(root: int, rel: str) -> bool:
    """Remove the file (or link) ``root/rel`` if every folder on the way is a real one; whether it was removed."""
    parts = rel.split("/")
    try:
        with walked(root, parts[:-1]) as fd:
            return unlink_at(fd, parts[-1])
    except (FileNotFoundError, NotADirectoryError):
        return False
    except OSError as e:
        if e.errno == errno.ELOOP:
            return False
        raise


def rmdir_path(root: int, rel: str) -> bool:
    """Remove the folder ``root/rel`` if it is empty and every part of ``rel`` is a real folder."""
    parts = rel.split("/")
    try:
        with walked(root, parts[:-1]) as fd:
            if not is_dir_at(fd, parts[-1]):
                return False
            os.rmdir(parts[-1], dir_fd=fd)
            return True
    except OSError:
        return False


@dataclass(frozen=True)
class InsidePath:
    """A file or folder ``root/parts...`` reached without following a link below ``root``.

    ``root`` is the folder the user named (``--out DIR`` or ``--cache-dir DIR``), opened as named; every
    part below it must be a real folder (the last one may be a file). The envelope's cache is one
    (``InsidePath(DIR, (".cache",))``); ``path / name`` is the entry ``name`` in it. It can be pickled,
    so a worker process reaches the same place.
    """

    root: Path
    parts: tuple[str, ...] = ()

    def __truediv__(self, name: str) -> InsidePath:
        if not isinstance(name, str) or name in ("", ".", "..") or "/" in name or "\x00" in name:
            raise ValueError(f"not a plain file name: {name!r}")
        return InsidePath(self.root, (*self.parts, name))

    def __str__(self) -> str:
        return str(Path(self.root, *self.parts))

    @property
    def name(self) -> str:
        """The last part (the root's name if there is none)."""
        return self.parts[-1] if self.parts else Path(self.root).name

    @contextlib.contextmanager
    def _parent(self, create: bool = False) -> Iterator[int]:
        if not self.parts:
            raise IsADirectoryError(errno.EISDIR, "is the root folder", str(self))
        if create:
            Path(self.root).mkdir(parents=True, exist_ok=True)
        root = os.open(self.root, FOLDER_FLAGS)
        try:
            with walked(root, self.parts[:-1], create=create) as folder:
                yield folder
        finally:
            os.close(root)

    def is_file(self) -> bool:
        """Whether it is a regular file (no link followed on the way or at the end)."""
        try:
            with self._parent() as folder:
                st = lstat_at(folder, self.parts[-1])
        except OSError:
            return False
        return st is not None and stat.S_ISREG(st.st_mode)

    def read_bytes(self, max_bytes: int = MAX_CACHE_ENTRY_BYTES) -> bytes:
        """Its bytes, at most ``max_bytes``.

        Raises:
            OSError: a link on the way or at the end, not a regular file, larger than ``max_bytes``.
        """
        try:
            with self._parent() as folder:
                return read_at(folder, self.parts[-1], max_bytes)
        except OSError as e:
            raise named(e, self) from None

    def read_text(self, encoding: str = "utf-8", max_bytes: int = MAX_CACHE_ENTRY_BYTES) -> str:
        """Its text (see :meth:`read_bytes`)."""
        return self.read_bytes(max_bytes).decode(encoding)

    def write(self, data: str | bytes) -> None:
        """Write it atomically, making the missing folders below the root (a link on the way: ``OSError``)."""
        try:
            with self._parent(create=True) as folder:
                write_at(folder, self.parts[-1], payload(data))
        except OSError as e:
            raise named(e, self) from None

    def check_folder(self, where: str, fix: str) -> None:
        """Refuse (:class:`OutputError`) a part that exists and is not a real folder (a link, a file).

        ``where``: the folder named in the error; ``fix``: what the user can do besides removing it.
        """
        try:
            root = os.open(self.root, FOLDER_FLAGS)
        except FileNotFoundError:
            return
        except OSError as e:
            raise OutputError(where, f"{str(self.root)!r} cannot be opened ({e.strerror or e})") from e
        fd = os.dup(root)
        os.close(root)
        try:
            for i, part in enumerate(self.parts):
                st = lstat_at(fd, part)
                if st is None:
                    return
                if not stat.S_ISDIR(st.st_mode):
                    here = str(Path(self.root, *self.parts[: i + 1]))
                    raise OutputError(
                        where, f"{here!r} is a {kind(st)}, not a folder; remove it by hand (rm {here!r}) or {fix}"
                    )
                nxt = open_dir(fd, part)
                os.close(fd)
                fd = nxt
        finally:
            os.close(fd)
