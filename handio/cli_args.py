"""Argument types for the ``handio`` command line: numbers checked at the door.

Each factory returns a callable for argparse's ``type=``. A bad value makes argparse print
one usage line naming the option and the value, and exit 2, before any work starts::

    p.add_argument("--budget", type=positive_int(), default=4000)
    p.add_argument("--sigma", type=finite_float(low=0.0, low_open=True), default=5.0)
    p.add_argument("--error-rate", type=fraction(), default=0.0)
"""

from __future__ import annotations

import argparse
import math
import re
from collections.abc import Callable

# Python's int() and float() also take "1_0", " 5 " and non-ASCII digits; a command line should
# not: what the user typed is what the message quotes.
_INT = re.compile(r"[+-]?[0-9]+")
_FLOAT = re.compile(r"[+-]?([0-9]+\.?[0-9]*|\.[0-9]+)([eE][+-]?[0-9]+)?|[+-]?(inf|infinity|nan)", re.IGNORECASE)


def _number(text: str, kind: type) -> float:
    pattern = _INT if kind is int else _FLOAT
    if not pattern.fullmatch(text):
        raise argparse.ArgumentTypeError(f"not a{'n integer' if kind is int else ' number'}: {text!r}")
    return kind(text)  # type: ignore[no-any-return]


def bounded_int(low: int | None = None, high: int | None = None) -> Callable[[str], int]:
    """An integer within ``[low, high]`` (either bound may be left open)."""

    def parse(text: str) -> int:
        value = int(_number(text, int))
        if low is not None and value < low:
            raise argparse.ArgumentTypeError(f"must be >= {low}: {text!r}")
        if high is not None and value > high:
            raise argparse.ArgumentTypeError(f"must be <= {high}: {text!r}")
        return value

    parse.__name__ = "integer"  # argparse names the type in its message
    return parse


def positive_int(high: int | None = None) -> Callable[[str], int]:
    """An integer >= 1 (and <= ``high`` if given)."""
    return bounded_int(1, high)


def non_negative_int(high: int | None = None) -> Callable[[str], int]:
    """An integer >= 0 (and <= ``high`` if given)."""
    return bounded_int(0, high)


def finite_float(
    low: float | None = None,
    high: float | None = None,
    *,
    low_open: bool = False,
    high_open: bool = False,
) -> Callable[[str], float]:
    """A finite number within the bounds; ``*_open`` excludes the bound itself."""

    def parse(text: str) -> float:
        value = float(_number(text, float))
        if not math.isfinite(value):
            raise argparse.ArgumentTypeError(f"must be a finite number: {text!r}")
        if low is not None and (value < low or (low_open and value == low)):
            raise argparse.ArgumentTypeError(f"must be {'>' if low_open else '>='} {low:g}: {text!r}")
        if high is not None and (value > high or (high_open and value == high)):
            raise argparse.ArgumentTypeError(f"must be {'<' if high_open else '<='} {high:g}: {text!r}")
        return value

    parse.__name__ = "number"
    return parse


def positive_float(high: float | None = None) -> Callable[[str], float]:
    """A finite number > 0 (and <= ``high`` if given)."""
    return finite_float(0.0, high, low_open=True)


def non_negative_float(high: float | None = None) -> Callable[[str], float]:
    """A finite number >= 0 (and <= ``high`` if given)."""
    return finite_float(0.0, high)


def fraction() -> Callable[[str], float]:
    """A share between 0 and 1 inclusive (an error rate, a drop probability)."""
    return finite_float(0.0, 1.0)


def port() -> Callable[[str], int]:
    """A TCP port: 0 (pick a free one) to 65535."""
    return bounded_int(0, 65535)
