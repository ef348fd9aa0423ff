"""The argparse ``type=`` functions of every command line: text → value, or one clear line.

Each is built on :mod:`reduced.model.units` (angles in any notation, finite numbers, lists and
ranges), so a command receives values [rad], [cm], … never strings; a value that does not
parse is refused by argparse with the units' message, one line and exit status 2.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable
from typing import Any

import numpy as np

from reduced.errors import SelfRightError
from reduced.model.units import parse_angle, parse_angle_list, parse_float, parse_leg_cm, parse_list


def typed(parse: Callable[[str], Any], name: str) -> Callable[[str], Any]:
    """An argparse type from a parser that raises SelfRightError (its message is kept)."""

    def convert(text: str) -> Any:
        try:
            return parse(text)
        except SelfRightError as err:
            raise argparse.ArgumentTypeError(str(err)) from err

    convert.__name__ = name
    return convert


def angle(option: str) -> Callable[[str], float]:
    """An angle [rad]: radians, ``pi/4``-style or ``45deg``."""
    return typed(lambda text: parse_angle(text, option), "angle")


def angle_list(option: str) -> Callable[[str], np.ndarray]:
    """Angles [rad]: ``a,b,c`` or ``START:STOP:STEP``, each in any angle notation."""
    return typed(lambda text: parse_angle_list(text, option), "angle list")


def number(option: str) -> Callable[[str], float]:
    """A finite number."""
    return typed(lambda text: parse_float(text, option), "number")


def number_list(option: str) -> Callable[[str], np.ndarray]:
    """Numbers: ``a,b,c`` or ``START:STOP:STEP``."""
    return typed(lambda text: parse_list(text, option), "list")


def _non_negative(option: str, zero_allowed: bool) -> Callable[[str], float]:
    """A finite number > 0 (≥ 0 when ``zero_allowed``)."""
    bound = "≥ 0" if zero_allowed else "> 0"

    def parse(text: str) -> float:
        value = parse_float(text, option)
        if value < 0 or (value == 0 and not zero_allowed):
            raise argparse.ArgumentTypeError(f"invalid {option} {text!r}: must be {bound}")
        return value

    return typed(parse, f"number {bound}")


def positive(option: str) -> Callable[[str], float]:
    """A finite number > 0."""
    return _non_negative(option, zero_allowed=False)


def positive_or_zero(option: str) -> Callable[[str], float]:
    """A finite number ≥ 0."""
    return _non_negative(option, zero_allowed=True)


def int_within(lo: int, hi: int | None = None) -> Callable[[str], int]:
    """An integer in [lo, hi] (no upper bound when ``hi`` is None)."""

    def convert(text: str) -> int:
        try:
            value = int(str(text).strip())
        except ValueError as err:
            raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}") from err
        if value < lo or (hi is not None and value > hi):
            bound = f"≥ {lo}" if hi is None else f"within {lo} … {hi}"
            raise argparse.ArgumentTypeError(f"must be {bound}, got {value}")
        return value

    convert.__name__ = "integer"
    return convert


positive_int = int_within(1)


def _leg(text: str) -> float:
    value = parse_leg_cm(text)
    if 0 < value < 1:
        print(f"note: --leg {value:g} cm — did you mean {value * 100:g} cm?", file=sys.stderr)
    return value


leg_cm = typed(_leg, "leg length")


class Alias(argparse.Action):
    """An old option name kept one release: stores into the new one with a note on stderr."""

    def __init__(self, *args: Any, new: str, **kwargs: Any) -> None:
        self.new = new
        super().__init__(*args, **kwargs)

    def __call__(
        self,
        parser: argparse.ArgumentParser,
        namespace: argparse.Namespace,
        values: Any,
        option_string: str | None = None,
    ) -> None:
        print(f"note: {option_string} is deprecated, use {self.new}", file=sys.stderr)
        setattr(namespace, self.dest, values)
