"""Argument types shared by several sub-commands."""

from __future__ import annotations

import argparse
import math
from collections.abc import Callable
from typing import TypeVar

T = TypeVar("T")

__all__ = ["bounded_float", "bounded_int", "number_pair", "split_pair"]


def split_pair(text: str, convert: Callable[[str], T], expected: str) -> tuple[T, T]:
    """``"A,B"`` -> ``(convert(A), convert(B))``; anything else is one line naming ``expected``.

    >>> split_pair("3,4", int, "X,Y (two integers)")
    (3, 4)
    >>> split_pair("3,4,5", int, "X,Y (two integers)")
    Traceback (most recent call last):
    ...
    argparse.ArgumentTypeError: expected X,Y (two integers), got '3,4,5'
    """
    try:
        a, b = (convert(v) for v in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected {expected}, got {text!r}") from None
    return a, b


def number_pair(text: str) -> tuple[float, float]:
    """``"A,B"`` -> ``(A, B)`` as floats; argparse reports anything else in one line.

    >>> number_pair("37.8,-122.5")
    (37.8, -122.5)
    """
    return split_pair(text, float, "two numbers 'A,B'")


def bounded_float(low: float, high: float, *, open_low: bool = False) -> Callable[[str], float]:
    """An argparse type: a finite float in ``[low, high]`` (``(low, high]`` with ``open_low``).

    ``inf``, ``nan`` and ``1e400`` (which Python reads as ``inf``) are refused in
    one line naming the range.

    >>> bounded_float(0.0, 1e6, open_low=True)("2.5")
    2.5
    >>> bounded_float(0.0, 1e6, open_low=True)("inf")
    Traceback (most recent call last):
    ...
    argparse.ArgumentTypeError: expected a finite number in (0, 1e+06], got 'inf'
    """
    bracket = "(" if open_low else "["

    def parse(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            value = math.nan
        above = value > low if open_low else value >= low
        if not (math.isfinite(value) and above and value <= high):
            raise argparse.ArgumentTypeError(
                f"expected a finite number in {bracket}{low:g}, {high:g}], got {text!r}"
            )
        return value

    return parse


def bounded_int(low: int, high: int, why: str = "") -> Callable[[str], int]:
    """An argparse type: an integer in ``[low, high]``; the refusal names the limit and ``why``.

    >>> bounded_int(0, 1000, "the limit's reason")("1001")
    Traceback (most recent call last):
    ...
    argparse.ArgumentTypeError: expected an integer in [0, 1000] (the limit's reason), got '1001'
    """

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            value = None
        if value is None or not low <= value <= high:
            reason = f" ({why})" if why else ""
            raise argparse.ArgumentTypeError(
                f"expected an integer in [{low}, {high}]{reason}, got {text[:40]!r}"
            )
        return value

    return parse
