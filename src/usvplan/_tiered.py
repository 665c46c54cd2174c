"""Tiered numba kernels: small calls in a fresh process run the kernel's Python source.

The first call of any numba kernel in a process sets numba's code generator up
(its lowering library, LLVM, scipy's BLAS): about 0.3-0.5 s, even when every
kernel comes from numba's cache; after that a cached kernel loads in a few ms.
For a one-shot command on a small map (``usvplan plan`` on the paper's 40 x 40
grid) that set-up is most of the run, while the kernels' own Python source
answers the whole query in about 30 ms. So, in a process that declared itself
one-shot (:func:`allow_python_tier`: ``usvplan plan`` does), a
:class:`TieredKernel` runs the Python source of its kernel (and of the kernels
that one calls) while

* numba's code generator is not set up in this process yet,
* the call is small: its array arguments (and the arrays in its tuple
  arguments) hold at most :data:`SMALL_WORK` elements, and
* the process has spent less than :data:`INTERPRET_BUDGET_S` in such calls;

otherwise the compiled kernel, from then on. That is the ski-rental rule: rent
(the slower Python) until the rent has cost about what buying (numba's set-up)
costs, then buy; a process pays at most about twice the better of the two.
Elsewhere (the library, long runs, benchmarks, tests) every call is compiled,
as before.
Both tiers run the same source on the same arrays and give the same results
(``tests/test_tiered.py`` compares them); only kernels whose source also runs
as plain Python (no numba-only constructs) are tiered.

A tiered kernel stays usable inside other kernels: numba types it as the
compiled dispatcher it wraps. The environment variable ``USVPLAN_KERNELS``
(``compiled`` or ``interpreted``) fixes the tier for the whole process (to
measure what the rule saves: ``benchmarks/startup.py``).
"""

from __future__ import annotations

import contextlib
import functools
import os
import sys
import time
import types
from collections.abc import Callable, Iterator
from typing import Any

import numpy as np
from numba.core.dispatcher import Dispatcher
from numba.extending import typeof_impl

from usvplan.errors import ParameterError

__all__ = [
    "INTERPRET_BUDGET_S",
    "SMALL_WORK",
    "TIERS",
    "TieredKernel",
    "allow_python_tier",
    "forced_tier",
    "tiered",
]

SMALL_WORK = 1 << 15
"""Most array elements [-] a call may pass and still run as Python (a ~90 x 90 map's arrays)."""

INTERPRET_BUDGET_S = 0.3
"""Wall time [s] a process may spend in Python-run kernels: about numba's set-up cost."""

# Imported by numba's CPU target when it sets its code generator up (first compile or cache load).
_NUMBA_SET_UP_MARK = "numba.np.arraymath"


TIERS = ("compiled", "interpreted")


class _Tier:
    """The process-wide choice: ``compiled`` once bought; ``forced`` by tests or the env."""

    compiled = False
    python_allowed = False
    forced: str | None = os.environ.get("USVPLAN_KERNELS") or None
    interpreted_s = 0.0

    if forced not in (None, *TIERS):
        raise ParameterError(f"USVPLAN_KERNELS: expected one of {', '.join(TIERS)}, got {forced!r}")


_TIER = _Tier()


class TieredKernel:
    """A numba kernel that a small call in a fresh process runs as Python (module docstring).

    The numba dispatcher is made on the first compiled call (or when numba compiles
    a kernel that calls this one), so importing a module of kernels costs no numba
    work.

    Parameters
    ----------
    source : function
        The kernel's Python source.
    options : dict
        Options of ``numba.njit`` (``cache=True``, ``inline="always"``).

    Examples
    --------
    >>> @tiered(cache=False)
    ... def total(a):
    ...     s = 0.0
    ...     for v in a:
    ...         s += v
    ...     return s
    >>> float(total(np.arange(4.0)))
    6.0
    >>> with forced_tier("interpreted"):
    ...     float(total(np.arange(4.0)))
    6.0
    """

    def __init__(self, source: Callable[..., Any], options: dict[str, Any]) -> None:
        self.py_func = source
        self.options = options
        functools.update_wrapper(self, source)
        self._interpreted: Callable[..., Any] | None = None

    @property
    def targetoptions(self) -> dict[str, Any]:
        """The njit options: numba's inliner reads ``inline`` here, as on a dispatcher."""
        return self.options

    @functools.cached_property
    def compiled(self) -> Dispatcher:
        """The ``numba.njit`` dispatcher of the kernel."""
        import numba

        return numba.njit(**self.options)(self.py_func)

    def __call__(self, *args: Any) -> Any:
        if (_TIER.compiled and _TIER.forced is None) or not _interpret(args):
            return self.compiled(*args)
        if self._interpreted is None:
            self._interpreted = _python_twin(self, {})
        started = time.perf_counter()
        try:
            return self._interpreted(*args)
        finally:
            _TIER.interpreted_s += time.perf_counter() - started

    def __repr__(self) -> str:
        return f"TieredKernel({self.__qualname__})"


def tiered(**options: Any) -> Callable[[Callable[..., Any]], TieredKernel]:
    """Decorator: ``@tiered(cache=True)`` is ``@numba.njit(cache=True)``, tiered."""

    def wrap(source: Callable[..., Any]) -> TieredKernel:
        return TieredKernel(source, options)

    return wrap


@typeof_impl.register(TieredKernel)
def _typeof_tiered(value: TieredKernel, context: Any) -> Any:
    """Inside a kernel, a tiered kernel is the compiled dispatcher it wraps."""
    return typeof_impl(value.compiled, context)


@contextlib.contextmanager
def forced_tier(tier: str) -> Iterator[None]:
    """Run every tiered kernel ``"interpreted"`` or ``"compiled"`` inside the block (tests)."""
    if tier not in TIERS:
        raise ParameterError(f"tier: expected one of {', '.join(TIERS)}, got {tier!r}")
    before, _TIER.forced = _TIER.forced, tier
    try:
        yield
    finally:
        _TIER.forced = before


def allow_python_tier() -> None:
    """Let small calls run as Python until numba pays (module docstring): a one-shot process."""
    _TIER.python_allowed = True


def _interpret(args: tuple[Any, ...]) -> bool:
    """Whether this call runs as Python; once it does not, no later call does."""
    if _TIER.forced is not None:
        return _TIER.forced == "interpreted"
    if (
        _TIER.python_allowed
        and _TIER.interpreted_s < INTERPRET_BUDGET_S
        and _elements(args) <= SMALL_WORK
        and _NUMBA_SET_UP_MARK not in sys.modules
    ):
        return True
    _TIER.compiled = True
    return False


def _elements(args: tuple[Any, ...]) -> int:
    """Array elements in ``args`` and in their tuples (namedtuples of arrays), one level deep."""
    total = 0
    for a in args:
        if isinstance(a, np.ndarray):
            total += a.size
        elif isinstance(a, tuple):
            total += sum(v.size for v in a if isinstance(v, np.ndarray))
    return total


def _python_twin(kernel: Dispatcher | TieredKernel, made: dict[int, Callable[..., Any]]) -> Any:
    """The kernel's Python function, calling the Python twins of the kernels it calls."""
    source = kernel.py_func
    if id(source) in made:
        return made[id(source)]
    namespace = dict(source.__globals__)
    cells = tuple(
        types.CellType(_twin_or_value(c.cell_contents, made)) for c in source.__closure__ or ()
    )
    twin = types.FunctionType(
        source.__code__, namespace, source.__name__, source.__defaults__, cells or None
    )
    made[id(source)] = twin  # before the globals: kernels that call each other
    for name, value in namespace.items():
        namespace[name] = _twin_or_value(value, made)
    return twin


def _twin_or_value(value: Any, made: dict[int, Callable[..., Any]]) -> Any:
    if isinstance(value, (Dispatcher, TieredKernel)):
        return _python_twin(value, made)
    return value
