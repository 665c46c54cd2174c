"""The SIGINT handler of the CLI (usvplan.cli._interrupt), called directly."""

import signal
import sys

import pytest

from usvplan.cli import _interrupt


@pytest.fixture
def working(monkeypatch):
    """The handler's state as during a command's work, restored afterwards."""
    state = {"working": True, "pending": False, "seen": False, "resent": False, "closed": False}
    for key, value in state.items():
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


def test_after_close_an_interrupt_changes_nothing(working, monkeypatch):
    # the status is decided (an error line written): a SIGINT in the way out used to
    # interrupt the interpreter's shutdown and kill the process (status -2)
    monkeypatch.setattr(_interrupt.signal, "getsignal", lambda signum: _interrupt._on_sigint)
    _interrupt.close()
    _interrupt._on_sigint(signal.SIGINT, _frame_in("usvplan.cli.main"))  # no exception
    assert not _interrupt.pending() and working == []


def test_close_is_a_no_op_without_the_handler(working):
    _interrupt.close()  # the CLI called from Python: Python's own handler stays in charge
    assert _interrupt._state["closed"] is False
