"""Social mode keys: faces and voices, strategies, engagement, gaze aversion."""

from __future__ import annotations

from typing import Tuple

from .spec import KeySpec

KEYS: Tuple[KeySpec, ...] = ()
