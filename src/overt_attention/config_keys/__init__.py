"""The configuration keys, one module per group; :data:`ALL_KEYS` is every key in file order."""

from __future__ import annotations

from typing import Tuple

from . import core, motion, scanning, seeking, social
from .spec import KeySpec

GROUPS: Tuple[Tuple[str, Tuple[KeySpec, ...]], ...] = (
    ("core", core.KEYS),
    ("motion", motion.KEYS),
    ("social", social.KEYS),
    ("scanning", scanning.KEYS),
    ("seeking", seeking.KEYS),
)
ALL_KEYS: Tuple[KeySpec, ...] = tuple(spec for _, group in GROUPS for spec in group)
