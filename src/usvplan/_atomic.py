"""Atomic file output: a file is written whole or not at all.

The data goes to a temporary file beside the target, which is renamed onto the
target only once it is complete, so a reader never sees half a file and a failed
run leaves no partial output. The new file gets the permissions an ordinary
``open(path, "w")`` would give it (``0o666`` less the umask, or the mode of the
file it replaces), not the private ``0o600`` of :func:`tempfile.mkstemp`.
Errors name the *target* (never the temporary file), so the CLI's one-line
message points at the path the user gave.
"""

from __future__ import annotations

import contextlib
import errno
import os
import stat
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import IO, Any

__all__ = ["atomic_write", "atomic_write_bytes", "atomic_write_text", "check_target", "ensure_dir"]


def ensure_dir(path: str | os.PathLike[str]) -> Path:
    """Create folder ``path`` (and its parents) if needed; return it as a :class:`Path`.

    Raises
    ------
    NotADirectoryError
        ``path`` or one of its parents exists and is not a folder (the message
        names that path, unlike :meth:`Path.mkdir`'s bare "File exists").
    OSError
        The folder cannot be created (permissions, read-only file system).

    Examples
    --------
    >>> import tempfile, pathlib
    >>> d = pathlib.Path(tempfile.mkdtemp())
    >>> ensure_dir(d / "a" / "b").is_dir()
    True
    >>> _ = (d / "file").write_text("x")
    >>> ensure_dir(d / "file" / "sub")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    NotADirectoryError: [Errno 20] Not a directory: '.../file'
    """
    folder = Path(path)
    for candidate in (folder, *folder.parents):
        if candidate.exists():
            if not candidate.is_dir():
                raise NotADirectoryError(errno.ENOTDIR, os.strerror(errno.ENOTDIR), str(candidate))
            break
    folder.mkdir(parents=True, exist_ok=True)
    return folder


def check_target(path: str | os.PathLike[str]) -> Path:
    """Raise now if ``path`` could never be written as a file (it is a folder).

    For commands that write after a long computation, or write several files,
    so that they fail before doing anything rather than after.

    Raises
    ------
    IsADirectoryError
        ``path`` is an existing folder.
    NotADirectoryError
        One of its parents is a regular file.
    """
    target = Path(path)
    if target.is_dir():
        raise IsADirectoryError(errno.EISDIR, os.strerror(errno.EISDIR), str(target))
    for parent in target.parents:
        if parent.exists():
            if not parent.is_dir():
                raise NotADirectoryError(errno.ENOTDIR, os.strerror(errno.ENOTDIR), str(parent))
            break
    return target


def _new_file_mode(target: Path) -> int:
    """Permissions for the new file: those of the file it replaces, else 0o666 - umask."""
    with contextlib.suppress(OSError):
        return stat.S_IMODE(target.stat().st_mode)
    return 0o666 & ~_umask()


def _umask() -> int:
    """The process umask, read without changing it where the system allows."""
    with contextlib.suppress(OSError, ValueError):
        for line in Path("/proc/self/status").read_text().splitlines():  # Linux >= 4.7
            if line.startswith("Umask:"):
                return int(line.split()[1], 8)
    mask = os.umask(0o022)  # elsewhere reading it means setting it; restore at once
    os.umask(mask)
    return mask


@contextlib.contextmanager
def atomic_write(path: str | os.PathLike[str], mode: str = "w", **kwargs: Any) -> Iterator[IO]:
    """Open a temporary file beside ``path``; rename it onto ``path`` on success.

    If the body raises, the temporary file is removed and ``path`` is untouched.
    Missing parent folders are created.

    Raises
    ------
    IsADirectoryError
        ``path`` is an existing folder.
    NotADirectoryError
        A parent of ``path`` is a regular file.
    OSError
        Any other failure to write, named after ``path``.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> d = pathlib.Path(tempfile.mkdtemp())
    >>> with atomic_write(d / "a.txt") as f:
    ...     _ = f.write("hello")
    >>> (d / "a.txt").read_text()
    'hello'
    >>> sorted(p.name for p in d.iterdir())  # no temporary file left behind
    ['a.txt']
    """
    target = check_target(path)
    ensure_dir(target.parent)
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=target.parent)
    except OSError as exc:
        raise OSError(exc.errno, exc.strerror, str(target)) from None
    try:
        os.fchmod(fd, _new_file_mode(target))
        with os.fdopen(fd, mode, **kwargs) as handle:
            yield handle
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp, target)
    except BaseException as exc:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        if isinstance(exc, OSError) and exc.filename == tmp:
            raise type(exc)(exc.errno, exc.strerror, str(target)) from None
        raise


def atomic_write_text(path: str | os.PathLike[str], text: str) -> None:
    """Write ``text`` (UTF-8) to ``path`` atomically."""
    with atomic_write(path, "w", encoding="utf-8", newline="\n") as handle:
        handle.write(text)


def atomic_write_bytes(path: str | os.PathLike[str], data: bytes) -> None:
    """Write ``data`` to ``path`` atomically."""
    with atomic_write(path, "wb") as handle:
        handle.write(data)
