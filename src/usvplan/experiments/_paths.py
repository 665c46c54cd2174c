"""Where the shipped scenarios live, in a checkout and in an installed package.

The repository's top-level ``scenarios/`` folder is the one source; the package
reaches it through ``usvplan/scenarios`` (a link in the checkout, copied into
the wheel at build time), so ``pip install .`` and editable installs both find it.
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path

__all__ = ["scenario_path"]


def scenario_path(name: str) -> Path:
    """Path of a shipped scenario file, e.g. ``scenario_path("maps/paper_40x40.txt")``.

    Raises
    ------
    FileNotFoundError
        If the file is not shipped.
    """
    path = Path(str(resources.files("usvplan") / "scenarios" / name))
    if not path.exists():
        raise FileNotFoundError(f"shipped scenario not found: {name}")
    return path
