"""The code version a batch row was measured with: package version, git commit, sources.

A row is reused on resume only when it was measured by the same code, so the
version must change with every change of the code that ran. Three parts, all
found without running ``git`` (a few file reads, about a millisecond after the
first call):

* ``usvplan.__version__``;
* the git commit of the checkout the package is imported from, read from
  ``.git/HEAD`` (a worktree's ``.git`` file, a loose ref or ``packed-refs``), or
  ``""`` outside a checkout (an installed wheel);
* a SHA-256 of the package's own ``*.py`` files (paths and bytes), so that an
  uncommitted edit is a new version too.

``code_version()`` joins them as ``VERSION+gCOMMIT12.sSOURCES12``.

Examples
--------
>>> v = code_version()
>>> v.startswith(package_version() + "+")
True
>>> len(source_digest())
64
"""

from __future__ import annotations

import functools
import hashlib
from pathlib import Path

__all__ = ["code_version", "git_commit", "package_version", "source_digest"]

_PACKAGE = Path(__file__).resolve().parents[2]  # src/usvplan


def package_version() -> str:
    """``usvplan.__version__``."""
    from usvplan import __version__

    return __version__


def _git_dir(start: Path) -> Path | None:
    """The git directory of the checkout holding ``start`` (following a worktree's
    ``gitdir:`` file), or ``None``."""
    for folder in (start, *start.parents):
        dot = folder / ".git"
        if dot.is_dir():
            return dot
        if dot.is_file():
            text = dot.read_text(encoding="utf-8", errors="replace").strip()
            if text.startswith("gitdir:"):
                target = Path(text.partition(":")[2].strip())
                return target if target.is_absolute() else (folder / target).resolve()
            return None
    return None


def _read_ref(git_dir: Path, ref: str) -> str:
    """The commit a ref names, from its loose file or ``packed-refs`` (a worktree's
    branch refs live in the common directory)."""
    common = git_dir
    if (git_dir / "commondir").is_file():
        common = (git_dir / (git_dir / "commondir").read_text().strip()).resolve()
    for base in (git_dir, common):
        loose = base / ref
        if loose.is_file():
            return loose.read_text(encoding="utf-8").strip()
    packed = common / "packed-refs"
    if packed.is_file():
        for line in packed.read_text(encoding="utf-8").splitlines():
            sha, _, name = line.partition(" ")
            if name.strip() == ref:
                return sha
    return ""


@functools.cache
def git_commit() -> str:
    """The commit hash of the checkout usvplan is imported from, ``""`` if none.

    Read from the files (``HEAD``, refs), never by running ``git``.
    """
    try:
        git_dir = _git_dir(_PACKAGE)
        if git_dir is None:
            return ""
        head = (git_dir / "HEAD").read_text(encoding="utf-8").strip()
        if head.startswith("ref:"):
            return _read_ref(git_dir, head.partition(":")[2].strip())
        return head  # a detached HEAD holds the hash itself
    except OSError:
        return ""


def source_digest() -> str:
    """SHA-256 over the relative paths and bytes of the package's ``*.py`` files."""
    digest = hashlib.sha256()
    for path in sorted(_PACKAGE.rglob("*.py")):
        digest.update(str(path.relative_to(_PACKAGE)).encode())
        digest.update(b"\0")
        digest.update(path.read_bytes())
    return digest.hexdigest()


def code_version() -> str:
    """``VERSION+gCOMMIT12.sSOURCES12`` (``g`` part empty outside a git checkout)."""
    return f"{package_version()}+g{git_commit()[:12]}.s{source_digest()[:12]}"
