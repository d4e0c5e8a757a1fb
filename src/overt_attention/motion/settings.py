"""The motion layer's settings: :class:`MotionConfig`, defined beside the motion keys whose values it holds.

A loaded configuration carries it as ``config.motion`` (built once at load, the keys' ranges checked
there); code may build one with other values (``MotionConfig(dead_zone_deg=3.0)``), unchecked.
"""

from __future__ import annotations

from ..config_keys.motion import BASE_INTERFACES, BASE_PROFILES, MotionConfig

__all__ = ["BASE_INTERFACES", "BASE_PROFILES", "MotionConfig"]
