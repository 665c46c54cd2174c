"""Ctrl-C at any moment: exit status 130 and one line, ``usvplan: interrupted``.

Python turns SIGINT into a ``KeyboardInterrupt`` raised wherever the main thread
happens to be, and some of those places break the promise of a clean stop:

- while the command's modules are imported (numpy, numba, matplotlib), before the
  CLI's ``try``: a traceback, and death by the signal (exit -2);
- inside a callback (a weakref or import-lock callback, llvmlite's ctypes
  object-cache callback while numba compiles a kernel): Python prints
  ``Exception ignored in ...`` and *drops* the interrupt, so the run goes on to
  its end;
- after an interrupt inside numba's compiler, LLVM objects are left half-built,
  and the interpreter's final clean-up runs their finalisers.

So :func:`install` replaces the handler. Until the command starts its work
(imports, argument parsing: :func:`running` not yet called) nothing has been
written, and the handler prints the line and ends the process at once. During
the work it raises ``KeyboardInterrupt``, so that the command's ``with`` blocks
remove their staged output (or the command handles it: it may print its own line
and return 130); an interrupt that a callback swallowed reaches
``sys.unraisablehook``, which drops its ``Exception ignored`` report and sends the
signal again :data:`RESEND_S` later, until one reaches the command. A second
Ctrl-C from the user ends the process at once. Once the command's exit status
is decided (:func:`close`), a SIGINT changes nothing: :func:`leave` then ends the
process with that status, without the interpreter's clean-up, whatever the status
(before, an error exit of 2 went on into the interpreter's shutdown, and a SIGINT
there killed the process: status -2).
"""

from __future__ import annotations

import os
import signal
import sys
import threading
from types import FrameType

__all__ = [
    "EXIT_INTERRUPTED", "RESEND_S", "close", "install", "leave", "pending", "running", "seen",
]  # fmt: skip

EXIT_INTERRUPTED = 130
"""Exit status after SIGINT (128 + 2, as a shell reports it)."""
RESEND_S = 0.05
"""Delay [s] before an interrupt that a callback swallowed is sent again."""
LINE = b"usvplan: interrupted\n"

_state = {"working": False, "pending": False, "seen": False, "resent": False, "closed": False}


def install() -> None:
    """Handle SIGINT as the module docstring says (in the main thread; else a no-op)."""
    if threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGINT, _on_sigint)
        sys.unraisablehook = _unraisable


def running() -> None:
    """The command's work starts: from now on an interrupt unwinds its ``with`` blocks."""
    _state["working"] = True


def pending() -> bool:
    """``True`` once SIGINT has arrived (through :func:`install`'s handler)."""
    return _state["pending"]


def seen() -> bool:
    """Record that the CLI caught the interrupt; ``True`` if there was one."""
    _state["seen"] = _state["pending"]
    return _state["seen"]


def close() -> None:
    """The exit status is decided: from now on a SIGINT is ignored (no line, no
    ``KeyboardInterrupt``), so the process ends with that status. A no-op unless
    :func:`install` set the handler (the CLI called from Python keeps Python's)."""
    if signal.getsignal(signal.SIGINT) is _on_sigint:
        _state["closed"] = True


def leave(status: int) -> None:
    """Flush the streams and end the process with ``status``, skipping the
    interpreter's clean-up (finalisers of objects an interrupt left half-built, and
    the shutdown that a SIGINT would interrupt); a SIGINT from here on is ignored."""
    close()
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (OSError, ValueError):
            pass
    os._exit(status)


def _on_sigint(signum: int, frame: FrameType | None) -> None:
    if _state["closed"]:  # the command has ended: its status stands
        return
    resent, _state["resent"] = _state["resent"], False
    if not _state["working"] or (_state["pending"] and not resent):
        os.write(2, LINE)  # nothing written yet, or the user pressed Ctrl-C again
        os._exit(EXIT_INTERRUPTED)
    _state["pending"] = True
    if _state["seen"]:
        return
    if _in_compiler(frame):  # numba loading or compiling a kernel: deliver it after
        _resend_later()
        return
    raise KeyboardInterrupt


def _in_compiler(frame: FrameType | None) -> bool:
    """Whether the main thread is inside numba or llvmlite: an exception raised there
    leaves a dispatcher with a half-loaded kernel that the next call jumps into (a
    segmentation fault, seen when ``simulate`` was interrupted as its first rollout
    loaded the cached kernel)."""
    while frame is not None:
        if frame.f_globals.get("__name__", "").startswith(("numba", "llvmlite")):
            return True
        frame = frame.f_back
    return False


def _resend_later() -> None:
    timer = threading.Timer(RESEND_S, _resend)  # from outside the handler
    timer.daemon = True
    timer.start()


def _resend() -> None:
    if not _state["seen"]:
        _state["resent"] = True
        os.kill(os.getpid(), signal.SIGINT)


def _unraisable(info: object) -> None:
    """A ``KeyboardInterrupt`` that a callback swallowed is sent again (its report
    dropped); any other unraisable exception is reported as Python does."""
    if not isinstance(getattr(info, "exc_value", None), KeyboardInterrupt):
        sys.__unraisablehook__(info)
    elif _state["pending"] and not _state["seen"]:
        _resend_later()
