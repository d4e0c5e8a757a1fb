"""Throttled reporting: the first occurrence of a problem in full, then at most one line per period with a count."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Dict, Optional


@dataclass
class _Entry:
    last_report_s: float
    suppressed: int = 0


class Throttle:
    """Decides, per key, whether a repeated problem is reported now and how many were held back.

    ``report(key, now_s)`` returns ``None`` when the line is to be held back, else the number of
    occurrences held back since the last report (0 for the first one). Time is explicit (any
    monotonic clock); memory is bounded by the number of distinct keys, which callers keep small
    (a topic and a problem kind, never a received value).
    """

    MAX_KEYS = 256

    def __init__(self, period_s: float = 5.0) -> None:
        self.period_s = period_s
        self._entries: Dict[str, _Entry] = {}

    def report(self, key: str, now_s: float) -> Optional[int]:
        entry = self._entries.get(key)
        if entry is None:
            if len(self._entries) >= self.MAX_KEYS:
                self._entries.clear()
            self._entries[key] = _Entry(now_s)
            return 0
        if now_s - entry.last_report_s < self.period_s and now_s >= entry.last_report_s:
            entry.suppressed += 1
            return None
        held, entry.suppressed, entry.last_report_s = entry.suppressed, 0, now_s
        return held

    def is_first(self, key: str) -> bool:
        return key not in self._entries


def with_count(message: str, held_back: int) -> str:
    """``message`` with the number of occurrences held back since the last line, if any."""
    return message if held_back == 0 else f"{message} ({held_back} more since the last report)"
