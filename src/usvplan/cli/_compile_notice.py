"""A word while numba compiles: the first run of a command compiles its kernels (a
minute or two on a slow machine) and caches them; without a message it looks hung.

:func:`install` listens to numba's ``numba:compile`` events, which numba sends only
when a kernel is not in its cache, and on the first one says so on stderr with a
progress bar (tqdm) counting the kernels compiled. Only on a terminal: redirected
output and the tests see nothing.
"""

from __future__ import annotations

import sys
from typing import Any

__all__ = ["install"]

_installed: list[Any] = []


def install() -> None:
    """Listen for numba compilations for the rest of the process (once)."""
    if _installed or not sys.stderr.isatty():
        return
    from numba.core import event
    from tqdm import tqdm

    class Notice(event.Listener):
        bar: Any = None
        depth = 0

        def on_start(self, ev: Any) -> None:
            if self.bar is None:
                sys.stderr.write("usvplan: compiling numba kernels (first run only; they are "
                                 "cached for the next runs)\n")  # fmt: skip
                self.bar = tqdm(desc="kernels compiled", unit=" kernels", file=sys.stderr,
                                mininterval=0.0)  # fmt: skip
                self.bar.refresh()
            self.depth += 1

        def on_end(self, ev: Any) -> None:
            self.depth -= 1
            self.bar.update(1)
            if self.depth == 0:
                self.bar.refresh()

    listener = Notice()
    event.register("numba:compile", listener)
    _installed.append(listener)
