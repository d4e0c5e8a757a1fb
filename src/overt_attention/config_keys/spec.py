"""What a configuration key is: its name, parser, default, accepted values and effect.

Each group of keys lives in its own module of this package (``core``, ``motion``, ``social``,
``seeking``, ``scanning``), so the keys of a mode sit next to each other; :mod:`overt_attention.config`
collects every group.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, Optional, Sequence, Tuple

# -- value parsers: each returns the value or raises ValueError with the accepted values ----------


def choice(options: Sequence[str], *, lower: bool = False) -> Callable[[str], str]:
    def parse(value: str) -> str:
        candidate = value.lower() if lower else value
        if candidate not in options:
            raise ValueError(f"'{value}' is not one of: {', '.join(options)}")
        return candidate

    return parse


def boolean(value: str) -> bool:
    lowered = value.lower()
    if lowered not in ("true", "false"):
        raise ValueError(f"'{value}' is not one of: true, false")
    return lowered == "true"


def number(low: float, high: float, *, low_open: bool = False, unit: str = "") -> Callable[[str], float]:
    def parse(value: str) -> float:
        try:
            number = float(value)
        except ValueError:
            raise ValueError(f"'{value}' is not a number (expected {range_text(low, high, low_open, unit)})") from None
        if not math.isfinite(number) or number < low or number > high or (low_open and number == low):
            raise ValueError(f"{value} is outside {range_text(low, high, low_open, unit)}")
        return number

    return parse


def range_text(low: float, high: float, low_open: bool, unit: str) -> str:
    bracket = "(" if low_open else "["
    return f"{bracket}{low:g}, {high:g}]{' ' + unit if unit else ''}"


def file_name(value: str) -> str:
    if not value:
        raise ValueError("a file name is required")
    return value


@dataclass(frozen=True)
class KeySpec:
    """One configuration key: its parser, default (``None``: required), accepted values and effect.

    ``field`` names the typed attribute of :class:`~overt_attention.config.Config` for core keys;
    other groups leave it ``None`` and read their values with ``Config.value(key)``.
    """

    key: str
    field: Optional[str]
    parse: Callable[[str], object]
    default: Optional[str]
    accepted: str
    description: str




def number_list(low: float, high: float, *, unit: str = "", min_count: int = 1) -> Callable[[str], Tuple[float, ...]]:
    """A whitespace- or comma-separated list of numbers, each inside [low, high]."""

    def parse(value: str) -> Tuple[float, ...]:
        items = [item for item in value.replace(",", " ").split() if item]
        if len(items) < min_count:
            raise ValueError(f"'{value}' needs at least {min_count} number(s) in [{low:g}, {high:g}]{' ' + unit if unit else ''}")
        numbers = []
        for item in items:
            try:
                number_value = float(item)
            except ValueError:
                raise ValueError(f"'{item}' in '{value}' is not a number") from None
            if not math.isfinite(number_value) or not low <= number_value <= high:
                raise ValueError(f"{item} in '{value}' is outside [{low:g}, {high:g}]{' ' + unit if unit else ''}")
            numbers.append(number_value)
        return tuple(numbers)

    return parse


def whole_number(low: int, high: int) -> Callable[[str], int]:
    """A whole number inside [low, high] (a count: ``4.5`` is refused)."""

    def parse(value: str) -> int:
        try:
            result = int(value)
        except ValueError:
            raise ValueError(f"'{value}' is not a whole number (expected [{low}, {high}])") from None
        if not low <= result <= high:
            raise ValueError(f"{value} is outside [{low}, {high}]")
        return result

    return parse


def ordered_range(low: float, high: float, unit: str) -> Callable[[str], Tuple[float, float]]:
    """Two numbers ``lower upper`` inside [low, high] with lower < upper."""
    pair = number_list(low, high, unit=unit, min_count=2)

    def parse(value: str) -> Tuple[float, float]:
        numbers = pair(value)
        if len(numbers) != 2 or not numbers[0] < numbers[1]:
            raise ValueError(f"'{value}' must be two numbers 'lower upper' in [{low:g}, {high:g}] {unit} with lower < upper")
        return float(numbers[0]), float(numbers[1])

    return parse
