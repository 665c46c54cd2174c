"""Atomic file output: a file is written whole or not at all.

The data goes to a temporary file beside the target, which is renamed onto the
target only once it is complete, so a reader never sees half a file and a failed
run leaves no partial output. The new file gets the permissions an ordinary
``open(path, "w")`` would give it (``0o666`` less the umask, or the mode of the
file it replaces), not the private ``0o600`` of :func:`tempfile.mkstemp`.
Errors name the *target* (never the temporary file), so the CLI's one-line
message points at the path the user gave.

Only regular files are ever written: a target that exists and is not a regular
file (a device such as ``/dev/full``, a FIFO, a socket) is refused, as is a
target that is one of the command's inputs (also through a symlink, a hard link
or another spelling of the path), before any work starts.

A command that writes several files writes them as a set with
:func:`output_folder`: every file goes into a temporary folder beside the
target folder and is moved in only once all of them are complete.
"""

from __future__ import annotations

import contextlib
import errno
import os
import shutil
import stat
import tempfile
from collections.abc import Iterable, Iterator
from pathlib import Path
from typing import IO, Any

from usvplan.errors import ParameterError

__all__ = [
    "atomic_write",
    "atomic_write_bytes",
    "atomic_write_text",
    "check_not_input",
    "check_source",
    "check_target",
    "ensure_dir",
    "output_folder",
]

PathLike = str | os.PathLike[str]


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


def _kind(mode: int) -> str:
    """Words for a file type that is not a regular file or a folder."""
    kinds = (
        (stat.S_ISCHR, "a character device"),
        (stat.S_ISBLK, "a block device"),
        (stat.S_ISFIFO, "a FIFO (named pipe)"),
        (stat.S_ISSOCK, "a socket"),
    )
    return next((words for test, words in kinds if test(mode)), "not a regular file")


def _check_regular(path: Path, mode: int, verb: str) -> None:
    """Raise unless ``mode`` (of ``path``, from ``os.stat``) is a regular file's."""
    if stat.S_ISDIR(mode):
        raise IsADirectoryError(errno.EISDIR, os.strerror(errno.EISDIR), str(path))
    if not stat.S_ISREG(mode):
        raise ParameterError(
            f"{path}: is {_kind(mode)}, not a regular file; usvplan {verb} only regular files"
        )


def _same_file(a: Path, b: Path) -> bool:
    """Whether writing ``a`` would land on file ``b`` (same inode, also via links).

    A path whose folders do not exist yet (``nosuch/../in.csv``) is judged by its
    resolution (existing part physically, the rest as spelled), which is where the
    write lands once the missing folders are created.
    """
    try:
        sb = os.stat(b)
    except OSError:  # b does not exist: compare the spelled-out paths
        return os.path.normcase(a.resolve()) == os.path.normcase(b.resolve())
    for candidate in (a, a.resolve()):
        try:
            sa = os.stat(candidate)
        except OSError:
            continue
        return (sa.st_dev, sa.st_ino) == (sb.st_dev, sb.st_ino)
    return False


def check_not_input(path: PathLike, inputs: Iterable[PathLike]) -> None:
    """Raise :class:`ParameterError` if writing ``path`` would overwrite one of ``inputs``.

    The comparison is by device and inode (``os.path.samefile``), so a symlink, a
    hard link or a relative spelling of an input is caught too; a path that does
    not exist yet is compared after resolving it (``sub/../in.txt``).

    Examples
    --------
    >>> import tempfile, pathlib
    >>> d = pathlib.Path(tempfile.mkdtemp())
    >>> _ = (d / "in.csv").write_text("x")
    >>> check_not_input(d / "sub" / ".." / "in.csv", [d / "in.csv"])  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    usvplan.errors.ParameterError: .../in.csv: is an input of this command ...
    """
    target = Path(path)
    for source in inputs:
        if _same_file(target, Path(source)):
            raise ParameterError(
                f"{target}: is an input of this command ({source}); writing it would "
                "overwrite the input: choose another output name"
            )


def check_source(path: PathLike) -> Path:
    """Raise now if ``path`` is not an existing regular file that can be read.

    Reading a FIFO would block for ever and a device such as ``/dev/zero`` never
    ends, so inputs must be regular files (symlinks to them are fine).

    Raises
    ------
    FileNotFoundError, IsADirectoryError
        ``path`` does not exist, or is a folder (named in the message).
    ParameterError
        ``path`` is a device, FIFO or socket.

    Examples
    --------
    >>> check_source("/dev/zero")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    usvplan.errors.ParameterError: /dev/zero: is a character device, not a regular file; ...
    """
    source = Path(path)
    try:
        mode = os.stat(source).st_mode
    except OSError as exc:
        raise type(exc)(exc.errno, exc.strerror, str(source)) from None
    _check_regular(source, mode, "reads")
    return source


def check_target(path: PathLike, *, inputs: Iterable[PathLike] = ()) -> Path:
    """Raise now if ``path`` could never be written as a regular file, or is an input.

    For commands that write after a long computation, or write several files,
    so that they fail before doing anything rather than after.

    Raises
    ------
    IsADirectoryError
        ``path`` is an existing folder.
    NotADirectoryError
        One of its parents is a regular file.
    ParameterError
        ``path`` exists and is not a regular file (a device, FIFO or socket), or
        it is one of ``inputs`` (see :func:`check_not_input`).

    Examples
    --------
    >>> check_target("/tmp/usvplan-example/results.csv").name  # the folder is made later
    'results.csv'
    >>> check_target("/dev/null", inputs=["/dev/null"])  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    usvplan.errors.ParameterError: /dev/null: is a character device, not a regular file; ...
    """
    target = Path(path)
    try:
        mode = os.stat(target).st_mode
    except FileNotFoundError:
        mode = None
    except NotADirectoryError:
        mode = None  # a parent is a file: reported below
    if mode is not None:
        _check_regular(target, mode, "writes")
    for parent in target.parents:
        if parent.exists():
            if not parent.is_dir():
                raise NotADirectoryError(errno.ENOTDIR, os.strerror(errno.ENOTDIR), str(parent))
            break
    check_not_input(target, inputs)
    return target


def _make_parents(folder: Path) -> list[Path]:
    """:func:`ensure_dir` ``folder``; return the folders it created, deepest first."""
    missing = [p for p in (folder, *folder.parents) if not p.exists()]
    ensure_dir(folder)
    return missing


def _remove_empty(folders: list[Path]) -> None:
    """Remove folders made for a write that failed (deepest first; only if still empty)."""
    for folder in folders:
        with contextlib.suppress(OSError):
            folder.rmdir()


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
    ParameterError
        ``path`` exists and is not a regular file (a device, FIFO or socket).
    OSError
        Any other failure to write (a full disk too), named after ``path``.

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
    made = _make_parents(target.parent)
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=target.parent)
    except OSError as exc:
        _remove_empty(made)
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
        _remove_empty(made)
        if isinstance(exc, OSError) and exc.filename in (None, tmp):
            # a failed write (ENOSPC, EFBIG, EIO) carries no file name, or the hidden one
            raise type(exc)(exc.errno, exc.strerror or str(exc), str(target)) from None
        raise


def atomic_write_text(path: str | os.PathLike[str], text: str) -> None:
    """Write ``text`` (UTF-8) to ``path`` atomically."""
    with atomic_write(path, "w", encoding="utf-8", newline="\n") as handle:
        handle.write(text)


def atomic_write_bytes(path: str | os.PathLike[str], data: bytes) -> None:
    """Write ``data`` to ``path`` atomically."""
    with atomic_write(path, "wb") as handle:
        handle.write(data)


def _check_folder_target(folder: Path) -> None:
    """``folder`` must be an existing folder or absent, below folders only."""
    if folder.exists() and not folder.is_dir():
        raise NotADirectoryError(errno.ENOTDIR, os.strerror(errno.ENOTDIR), str(folder))
    for parent in folder.parents:
        if parent.exists():
            if not parent.is_dir():
                raise NotADirectoryError(errno.ENOTDIR, os.strerror(errno.ENOTDIR), str(parent))
            break


def _renamed(exc: OSError, staging: Path, folder: Path) -> OSError:
    """``exc`` with a file name inside ``staging`` pointed at ``folder`` instead."""
    name = exc.filename
    if isinstance(name, str) and name.startswith(str(staging)):
        name = str(folder) + name[len(str(staging)) :]
    return type(exc)(exc.errno, exc.strerror or str(exc), name)


def _commit(staging: Path, folder: Path, inputs: tuple[PathLike, ...]) -> None:
    """Move every file of ``staging`` into ``folder``: all of them, or none if one cannot go.

    A new ``folder`` is the staging folder renamed (one atomic step). Into an
    existing one, every destination is checked first (a folder, device or file
    under a file there refuses the whole set, naming it); then each file replaces
    its namesake by a rename within one file system, which needs no space.
    """
    if not folder.exists():
        try:
            os.rename(staging, folder)
            return
        except OSError:  # created meanwhile (or a mount point): merge file by file
            pass
    files = sorted(p for p in staging.rglob("*") if not p.is_dir())
    moves = [(src, folder / src.relative_to(staging)) for src in files]
    for _, dest in moves:
        check_target(dest, inputs=inputs)
    for src, dest in moves:
        ensure_dir(dest.parent)
        with contextlib.suppress(OSError):  # a replaced file keeps its permissions
            os.chmod(src, stat.S_IMODE(dest.stat().st_mode))
        os.replace(src, dest)


@contextlib.contextmanager
def output_folder(
    path: PathLike, *, inputs: Iterable[PathLike] = (), names: Iterable[str] = ()
) -> Iterator[Path]:
    """Stage a command's output set: yield a temporary folder, move its files to ``path``.

    The body writes every file into the yielded folder (created beside ``path``,
    so on the same file system). When the body ends normally the files move into
    ``path``: a new ``path`` appears whole; into an existing folder the set's files
    replace their namesakes and every other file there is left untouched. If the
    body raises, or one destination cannot take its file, nothing at all is moved
    and the temporary folder is removed. Errors name paths under ``path``, never
    the temporary folder.

    Raises
    ------
    NotADirectoryError
        ``path`` or a parent of it is a regular file (before the body runs).
    ParameterError
        ``path`` is one of ``inputs``; or a file of the set would land on a
        folder, device, other non-regular file or one of ``inputs`` in ``path``
        (then nothing is moved). The files the caller knows it will write can be
        given as ``names`` (relative to ``path``): they are checked before the
        body runs, so such a refusal comes before any work.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> d = pathlib.Path(tempfile.mkdtemp())
    >>> with output_folder(d / "run") as tmp:
    ...     atomic_write_text(tmp / "a.txt", "a")
    ...     atomic_write_text(tmp / "b.txt", "b")
    >>> sorted(p.name for p in (d / "run").iterdir()), sorted(p.name for p in d.iterdir())
    (['a.txt', 'b.txt'], ['run'])
    >>> with output_folder(d / "run") as tmp:
    ...     atomic_write_text(tmp / "a.txt", "new a")
    ...     raise RuntimeError("the second file failed")
    Traceback (most recent call last):
    ...
    RuntimeError: the second file failed
    >>> (d / "run" / "a.txt").read_text(), sorted(p.name for p in d.iterdir())
    ('a', ['run'])
    """
    folder = Path(path)
    inputs = tuple(inputs)
    _check_folder_target(folder)
    check_not_input(folder, inputs)
    for name in names:
        check_target(folder / name, inputs=inputs)
    made = _make_parents(folder.parent)
    try:
        staging = Path(
            tempfile.mkdtemp(prefix=f".{folder.name}.", suffix=".tmp", dir=folder.parent)
        )
    except OSError as exc:
        _remove_empty(made)
        raise OSError(exc.errno, exc.strerror, str(folder)) from None
    done = False
    try:
        os.chmod(staging, 0o777 & ~_umask())  # the folder it becomes gets ordinary permissions
        try:
            yield staging
            _commit(staging, folder, inputs)
            done = True
        except OSError as exc:
            raise _renamed(exc, staging, folder) from None
    finally:
        shutil.rmtree(staging, ignore_errors=True)
        if not done:
            _remove_empty(made)
