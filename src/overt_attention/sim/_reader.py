"""A checking reader of YAML mappings: every problem collected with its key, reported together.

Used by the scenario files; each ``want_*`` method returns the value (or a default) and records a
problem naming the key (``people[1].path.speed_m_s``), what was expected and the value received.
"""

from __future__ import annotations

import math
from typing import Any, Dict, List, Sequence, Tuple

RGB = Tuple[float, float, float]
Interval = Tuple[float, float]


_MISSING = object()


class Reader:
    def __init__(self) -> None:
        self.problems: List[str] = []

    def fail(self, key: str, message: str, value: Any = _MISSING) -> None:
        got = "" if value is _MISSING else f"; got {value!r}"
        self.problems.append(f"`{key}` {message}{got}")

    def mapping(self, data: Any, key: str, allowed: Sequence[str]) -> Dict[str, Any]:
        if data is None:
            return {}
        if not isinstance(data, dict):
            self.fail(key, "must be a mapping", data)
            return {}
        for extra in sorted(set(data) - set(allowed), key=str):
            self.fail(f"{key}.{extra}" if key else str(extra), f"is not a known key (known: {', '.join(allowed)})")
        return data

    def number(
        self, data: Dict[str, Any], key: str, prefix: str, default: Any = _MISSING, *,
        low: float = -math.inf, high: float = math.inf, low_open: bool = False, hint: str = "",
    ) -> float:
        full = f"{prefix}.{key}" if prefix else key
        value = data.get(key, default)
        if value is _MISSING:
            self.fail(full, "is required")
            return max(low, 0.0) if math.isfinite(low) else 0.0
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            self.fail(full, "must be a finite number", value)
            return max(low, 0.0) if math.isfinite(low) else 0.0
        too_low = value <= low if low_open else value < low
        if too_low or value > high:
            bracket = "(" if low_open else "["
            self.fail(full, f"must be in {bracket}{low:g}, {high:g}]{hint}", value)
        return float(value)

    def vector(self, data: Dict[str, Any], key: str, prefix: str, length: int, default: Any = _MISSING, *,
               low: float = -math.inf, high: float = math.inf) -> Tuple[float, ...]:
        full = f"{prefix}.{key}" if prefix else key
        value = data.get(key, default)
        if value is _MISSING:
            self.fail(full, "is required")
            return (0.0,) * length
        ok = isinstance(value, (list, tuple)) and len(value) == length and all(
            isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) for v in value
        )
        if not ok:
            self.fail(full, f"must be a list of {length} finite numbers", value)
            return (0.0,) * length
        if any(v < low or v > high for v in value):
            self.fail(full, f"values must be in [{low:g}, {high:g}]", value)
        return tuple(float(v) for v in value)

    def choice(self, data: Dict[str, Any], key: str, prefix: str, choices: Sequence[str], default: Any = _MISSING) -> str:
        full = f"{prefix}.{key}" if prefix else key
        value = data.get(key, default)
        if value is _MISSING:
            self.fail(full, f"is required (one of: {', '.join(choices)})")
            return choices[0]
        if value not in choices:
            self.fail(full, f"must be one of: {', '.join(choices)}", value)
            return choices[0]
        return str(value)

    def text(self, data: Dict[str, Any], key: str, prefix: str, default: Any = _MISSING) -> str:
        full = f"{prefix}.{key}" if prefix else key
        value = data.get(key, default)
        if value is _MISSING:
            self.fail(full, "is required")
            return ""
        if not isinstance(value, str) or not value.strip():
            self.fail(full, "must be a non-empty string", value)
            return str(value)
        return value

    def flag(self, data: Dict[str, Any], key: str, prefix: str, default: bool) -> bool:
        value = data.get(key, default)
        if not isinstance(value, bool):
            self.fail(f"{prefix}.{key}", "must be true or false", value)
            return default
        return value

    def items(self, data: Dict[str, Any], key: str, prefix: str = "") -> List[Any]:
        full = f"{prefix}.{key}" if prefix else key
        value = data.get(key, [])
        if value is None:
            return []
        if not isinstance(value, list):
            self.fail(full, "must be a list", value)
            return []
        return value

    def intervals(self, data: Dict[str, Any], key: str, prefix: str) -> Tuple[Interval, ...]:
        full = f"{prefix}.{key}"
        value = data.get(key, "never")
        if value == "never" or value is None:
            return ()
        if value == "always":
            return ((0.0, math.inf),)
        if not isinstance(value, list):
            self.fail(full, "must be `always`, `never` or a list of [start_s, end_s] pairs", value)
            return ()
        out: List[Interval] = []
        for i, pair in enumerate(value):
            ok = (
                isinstance(pair, (list, tuple)) and len(pair) == 2
                and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in pair)
                and 0.0 <= pair[0] < pair[1]
            )
            if not ok:
                self.fail(f"{full}[{i}]", "must be a pair [start_s, end_s] with 0 <= start_s < end_s", pair)
                continue
            out.append((float(pair[0]), float(pair[1])))
        return tuple(sorted(out))

    def colour(self, data: Dict[str, Any], key: str, prefix: str, default: Any = _MISSING) -> RGB:
        values = self.vector(data, key, prefix, 3, default, low=0.0, high=1.0)
        return (values[0], values[1], values[2])


