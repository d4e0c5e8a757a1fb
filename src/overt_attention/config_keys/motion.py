"""Motion keys: gaze-shift timing, dead zone, speed cap, realignment (issue: human-like gaze motion)."""

from __future__ import annotations

from typing import Tuple

from .spec import KeySpec

KEYS: Tuple[KeySpec, ...] = ()
