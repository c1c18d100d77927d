"""argparse types shared by every command line of the framework: a bad value is exit 2 with one
line naming it (argparse's own error), before any work is done."""

from __future__ import annotations

import argparse
from collections.abc import Callable


def _integer_in(text: str, least: int, most: int | None, what: str) -> int:
    try:
        value = int(text)
    except ValueError:
        value = least - 1
    if value < least or (most is not None and value > most):
        bound = f">= {least}" if most is None else f"in {least} .. {most}"
        raise argparse.ArgumentTypeError(f"{what} is an integer {bound}, got {text!r}")
    return value


def integer_in(least: int, most: int | None, what: str) -> Callable[[str], int]:
    """The type of an integer argument with its own bounds (most None: no upper bound)."""
    def parse(text: str) -> int:
        return _integer_in(text, least, most, what)
    return parse


def seed(text: str) -> int:
    """A seed, >= 0 (numpy's generators take no negative seed)."""
    return _integer_in(text, 0, None, "a seed")


def positive(text: str) -> int:
    """A count, >= 1."""
    return _integer_in(text, 1, None, "a count")
