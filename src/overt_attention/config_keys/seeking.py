"""Seeking mode keys: the search pattern, confirmation and timeout."""

from __future__ import annotations

from typing import Tuple

from .spec import KeySpec

KEYS: Tuple[KeySpec, ...] = ()
