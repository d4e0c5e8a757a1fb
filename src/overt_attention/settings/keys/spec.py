"""What a configuration key is: its name, parser, default, accepted values and effect.

Each group of keys lives in its own module of this package (``core``, ``motion``, ``social``,
``seeking``, ``scanning``), so the keys of a mode sit next to each other; :mod:`overt_attention.settings.config`
collects every group.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass
from typing import Callable, Dict, Mapping, Optional, Sequence, Tuple, Type, TypeVar

# -- value parsers: each returns the value or raises ValueError with the accepted values ----------


class KeyWord(str, enum.Enum):
    """A key's word as a typed value: equal to the word, and written as the word in logs and files."""

    def __str__(self) -> str:
        return str(self.value)

    def __format__(self, spec: str) -> str:
        return format(str(self.value), spec)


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


def same(value: object) -> object:
    """The parsed value is already in the core's units."""
    return value


def radians(value: object) -> float:
    """Degrees (the file's unit) to radians (the core's)."""
    return math.radians(float(value))  # type: ignore[arg-type]


def radians_each(values: object) -> Tuple[float, ...]:
    """A sequence of degrees to a tuple of radians."""
    return tuple(math.radians(float(v)) for v in values)  # type: ignore[union-attr]


def zero_is_none(value: object) -> Optional[float]:
    """A duration where 0 means "none" (no limit, or count frames instead)."""
    return float(value) if float(value) > 0.0 else None  # type: ignore[arg-type]


@dataclass(frozen=True)
class KeySpec:
    """One configuration key: its parser, default (``None``: required), accepted values and effect.

    ``field`` names the typed attribute the value lands in: a field of the settings record of one
    group (:class:`~overt_attention.settings.config.Config` itself for the core keys), converted by
    ``to_core`` from the file's units (degrees, 0 for "none") into the core's (radians, None).
    """

    key: str
    field: str
    parse: Callable[[str], object]
    default: Optional[str]
    accepted: str
    description: str
    to_core: Callable[[object], object] = same

    def core_value(self, parsed: object) -> object:
        """A parsed value in the core's units (what the typed field holds)."""
        return self.to_core(parsed)

    def default_value(self) -> object:
        """The default in the core's units; a required key has none."""
        if self.default is None:
            raise ValueError(f"key '{self.key}' is required and has no default")
        return self.to_core(self.parse(self.default))


SettingsT = TypeVar("SettingsT")


def typed_settings(specs: Sequence[KeySpec]) -> Callable[[Type[SettingsT]], Type[SettingsT]]:
    """Class decorator, applied under ``@dataclass(frozen=True)``: the record of ``specs``' values.

    Each key's field must be annotated on the class; its default becomes the key's default (parsed,
    in core units), so a record built in code and one read from a file agree. The ranges live in
    the parsers only: the record checks nothing itself, the file is checked once at load.
    """

    def decorate(cls: Type[SettingsT]) -> Type[SettingsT]:
        annotations = cls.__dict__.get("__annotations__", {})
        for spec in specs:
            if spec.field not in annotations:
                raise TypeError(f"{cls.__name__} has no field {spec.field!r} for key '{spec.key}'")
            if spec.default is not None:
                setattr(cls, spec.field, spec.default_value())
        cls.KEY_SPECS = tuple(specs)  # type: ignore[attr-defined]
        return cls

    return decorate


def build_settings(cls: Type[SettingsT], parsed: Mapping[str, object], **extra: object) -> SettingsT:
    """The record ``cls`` (made by :func:`typed_settings`) of parsed values by key name."""
    values: Dict[str, object] = {spec.field: spec.core_value(parsed[spec.key]) for spec in cls.KEY_SPECS}  # type: ignore[attr-defined]
    values.update(extra)
    return cls(**values)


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
