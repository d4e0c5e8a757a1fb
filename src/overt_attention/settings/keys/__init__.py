"""The configuration keys, one module per group; :data:`ALL_KEYS` is every key in file order.

:data:`GROUPS` is the file's sections; :data:`SETTINGS` the typed record each group's values land
in (``Config.<name>``), each listing its keys (``KEY_SPECS``). A key listed in the core section may
land in another group's record (``realignmentThreshold`` in motion's); the core keys that land in
no record land in :class:`~overt_attention.settings.config.Config` itself (:data:`CORE_KEYS`).
"""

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

#: ``Config`` attribute name -> the typed settings record of one group.
SETTINGS: Tuple[Tuple[str, type], ...] = (
    ("motion", motion.MotionConfig),
    ("social", social.SocialSettings),
    ("scanning", scanning.ScanningSettings),
    ("seeking", seeking.SeekingSettings),
)
_CLAIMED = {spec.key for _, record in SETTINGS for spec in record.KEY_SPECS}  # type: ignore[attr-defined]
#: The keys whose values are attributes of ``Config`` itself.
CORE_KEYS: Tuple[KeySpec, ...] = tuple(spec for spec in core.KEYS if spec.key not in _CLAIMED)
