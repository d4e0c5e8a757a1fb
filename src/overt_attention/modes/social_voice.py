"""The design's case 3 (a voice, no face): when a back search may start, and how it moves.

Why a part of its own: D5.3 says the head turns toward the sound. A two-microphone pair cannot tell
front from back, so ``voiceBackSearch`` (an option, off by default) may look behind for a voice
with no face toward it, but only for a voice that persists (a single word is no reason to turn
round) and only at the speed of a gaze shift (it swung round at about 200 deg/s before issue 14).
"""

from __future__ import annotations

import math
from typing import List, Optional, Sequence, Tuple

from ..perception.geometry import wrap_angle_rad
from ..types import GazeRequest, HeadPose
from .social_people import Candidate

#: Speed of the gaze (head and base together) while looking behind for a voice, at most.
BACK_SEARCH_SPEED_RAD_S = math.radians(60.0)
#: Voice onsets from one direction within this long count as one persisting voice.
VOICE_PERSISTENCE_WINDOW_S = 10.0


class VoiceOnsets:
    """Speech onsets, each a (stamp, world yaw), kept for :data:`VOICE_PERSISTENCE_WINDOW_S`."""

    def __init__(self) -> None:
        self._onsets: List[Tuple[float, float]] = []

    def add(self, stamp_s: float, world_yaw_rad: float) -> None:
        """Record an onset; those older than the window are dropped, so the list stays short."""
        self._onsets = [(t, w) for t, w in self._onsets if stamp_s - t <= VOICE_PERSISTENCE_WINDOW_S]
        self._onsets.append((stamp_s, world_yaw_rad))

    def persists(self, world_yaw_rad: float, heard_now: bool, tolerance_rad: float, now_s: float) -> bool:
        """The voice goes on: still heard now (after the look toward it), or more than one burst from
        within ``tolerance_rad`` of this direction inside the window."""
        self._onsets = [(t, w) for t, w in self._onsets if now_s - t <= VOICE_PERSISTENCE_WINDOW_S]
        near = [t for t, w in self._onsets if abs(wrap_angle_rad(w - world_yaw_rad)) <= tolerance_rad]
        return heard_now or len(near) >= 2


def back_search_request(front: HeadPose, back_yaw_rad: float, comfort_pitch_rad: float) -> Tuple[GazeRequest, float]:
    """The look behind: one gaze request (base turns allowed) over at least amplitude / gaze speed,
    its pitch the comfort-range one given; returns the request and its duration."""
    duration_s = abs(wrap_angle_rad(back_yaw_rad - front.yaw_rad)) / BACK_SEARCH_SPEED_RAD_S
    return GazeRequest(HeadPose(comfort_pitch_rad, back_yaw_rad), allow_base=True, duration_s=duration_s), duration_s


def face_toward(view: Sequence[Candidate], yaw_rad: float, band_rad: float) -> Optional[Candidate]:
    """The face in view nearest to a voice direction, if within ``band_rad`` of it."""
    near = [c for c in view if abs(wrap_angle_rad(c.pose.yaw_rad - yaw_rad)) <= band_rad]
    return min(near, key=lambda c: abs(wrap_angle_rad(c.pose.yaw_rad - yaw_rad))) if near else None
