"""A rate limit on explicit time: the debug images and the verbose lines stay within their rates."""

from __future__ import annotations

import math


class Throttle:
    """Lets an action through at most once per ``period_s``; time comes in as an argument.

    A clock that goes backwards (a simulation restarted) lets the next action through at once.
    """

    def __init__(self, rate_hz: float) -> None:
        if not (math.isfinite(rate_hz) and rate_hz > 0.0):
            raise ValueError(f"a throttle's rate must be a positive number of Hz; got {rate_hz!r}")
        self.period_s = 1.0 / float(rate_hz)
        self._last_s = -math.inf

    def ready(self, now_s: float) -> bool:
        """True (and the period restarts) when ``period_s`` has passed since the last True."""
        if now_s < self._last_s or now_s - self._last_s >= self.period_s - 1e-9:
            self._last_s = now_s
            return True
        return False
