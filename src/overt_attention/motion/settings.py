"""The motion layer's settings: :class:`MotionConfig`, defined beside the motion keys whose values it holds.

A loaded configuration carries it as ``config.motion`` (built once at load, the keys' ranges checked
there); code may build one with other values (``MotionConfig(dead_zone_deg=3.0)``), unchecked.
"""

from __future__ import annotations

import functools
from dataclasses import replace
from typing import Optional

from ..settings.keys.motion import BASE_INTERFACES, BASE_PROFILES, MotionConfig

__all__ = ["BASE_INTERFACES", "BASE_PROFILES", "MotionConfig", "request_variant"]


@functools.lru_cache(maxsize=16)
def request_variant(config: MotionConfig, duration_s: Optional[float], dead_zone_deg: Optional[float]) -> MotionConfig:
    """``config`` with one request's own duration and dead zone (checked by the caller).

    A mode asks with the same few values again and again (social's 1 deg dead zone on every
    face): each variant is built once.
    """
    if duration_s is not None:
        config = replace(config, base_duration_s=float(duration_s), duration_per_deg_s=0.0)
    if dead_zone_deg is not None:
        config = replace(config, dead_zone_deg=float(dead_zone_deg))
    return config
