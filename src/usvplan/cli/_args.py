"""Argument types shared by several sub-commands."""

from __future__ import annotations

import argparse

__all__ = ["number_pair"]


def number_pair(text: str) -> tuple[float, float]:
    """``"A,B"`` -> ``(A, B)`` as floats; argparse reports anything else in one line.

    >>> number_pair("37.8,-122.5")
    (37.8, -122.5)
    """
    try:
        a, b = (float(v) for v in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected two numbers 'A,B', got {text!r}") from None
    return a, b
