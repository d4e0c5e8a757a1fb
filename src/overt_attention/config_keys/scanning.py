"""Scanning mode keys: saliency model, habituation, inhibition of return, dwell, range."""

from __future__ import annotations

from typing import Tuple

from .spec import KeySpec

KEYS: Tuple[KeySpec, ...] = ()
