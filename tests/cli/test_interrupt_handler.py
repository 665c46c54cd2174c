"""The SIGINT handler of the CLI (usvplan.cli._interrupt), called directly."""

import signal
import sys

import pytest

from usvplan.cli import _interrupt


@pytest.fixture
def working(monkeypatch):
    """The handler's state as during a command's work, restored afterwards."""
    for key, value in {"working": True, "pending": False, "seen": False, "resent": False}.items():
        monkeypatch.setitem(_interrupt._state, key, value)
    sent = []
    monkeypatch.setattr(_interrupt, "_resend_later", lambda: sent.append(True))
    return sent


def _frame_in(module: str):
    """A frame whose globals say it runs in ``module``."""
    return eval("sys._getframe()", {"__name__": module, "sys": sys})


@pytest.mark.parametrize("module", ["numba.core.dispatcher", "llvmlite.binding.ffi"])
def test_an_interrupt_inside_numba_is_delivered_after_it(working, module):
    # raising inside numba's loader left a half-loaded kernel that the next call
    # jumped into: simulate --animate interrupted at 2.6-3.0 s ended with SIGSEGV
    _interrupt._on_sigint(signal.SIGINT, _frame_in(module))  # no KeyboardInterrupt
    assert working == [True] and _interrupt.pending()


def test_an_interrupt_in_our_code_unwinds_it(working):
    with pytest.raises(KeyboardInterrupt):
        _interrupt._on_sigint(signal.SIGINT, _frame_in("usvplan.control.dwa.generator"))
    assert working == [] and _interrupt.pending()
