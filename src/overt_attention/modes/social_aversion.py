"""Gaze aversion for social mode: after long mutual gaze, look briefly away, then back.

People rarely hold mutual gaze for long; a robot that stares reads as rude in many cultures. The
aversion is a small state machine of its own (:class:`AversionPhase`), fed once per tick with the
engaged person's pose and whether their mutual gaze is fresh; social mode turns its answer into a
gaze request.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass
from typing import Optional

from ..settings.keys.social import SocialSettings
from ..types import HeadPose


class AversionPhase(enum.Enum):
    """Where the aversion is."""

    WATCHING = "watching"
    """Counting how long the mutual gaze has lasted."""
    AVERTED = "averted"
    """Looking away until ``until_s``."""


class AversionAction(enum.Enum):
    """What the mode should do with its gaze this tick."""

    KEEP = "keep"
    """Use the mode's own gaze request."""
    HOLD = "hold"
    """Looking away: send nothing (no retargeting until the aversion ends)."""
    LOOK_AWAY = "look_away"
    """Start the aversion: look at ``away``."""
    LOOK_BACK = "look_back"
    """The aversion is over: back to the person."""


@dataclass(frozen=True)
class AversionStep:
    """The aversion's answer for one tick; ``away`` and ``until_s`` are set with ``LOOK_AWAY``."""

    action: AversionAction
    away: Optional[HeadPose] = None
    until_s: float = -math.inf


KEEP = AversionStep(AversionAction.KEEP)


class GazeAversion:
    """Counts mutual gaze and schedules the look away, alternating sides."""

    def __init__(self, settings: SocialSettings) -> None:
        self._enabled = settings.gaze_aversion
        self._after_s, self._duration_s = settings.gaze_aversion_after_s, settings.gaze_aversion_duration_s
        self._angle_rad = settings.gaze_aversion_angle_rad
        self.phase = AversionPhase.WATCHING
        self._mutual_since_s: Optional[float] = None
        self._until_s = -math.inf
        self._side = 1.0

    def reset_mutual(self) -> None:
        """A new engagement: the mutual gaze is counted from zero."""
        self._mutual_since_s = None

    def step(self, person: Optional[HeadPose], mutual: bool, now_s: float) -> AversionStep:
        """``person``: the engaged face's pose (None without a face target); ``mutual``: fresh mutual gaze."""
        if not self._enabled or person is None:
            self._mutual_since_s = None
            return KEEP
        if self.phase is AversionPhase.AVERTED:
            if now_s < self._until_s:
                return AversionStep(AversionAction.HOLD)
            self.phase = AversionPhase.WATCHING
            self._mutual_since_s = None
            return AversionStep(AversionAction.LOOK_BACK)
        if not mutual:
            self._mutual_since_s = None
            return KEEP
        if self._mutual_since_s is None:
            self._mutual_since_s = now_s
            return KEEP
        if now_s - self._mutual_since_s < self._after_s:
            return KEEP
        self.phase = AversionPhase.AVERTED
        self._until_s = now_s + self._duration_s
        self._side = -self._side
        angle = self._angle_rad
        away = HeadPose(person.pitch_rad + angle / 2.0, person.yaw_rad + self._side * angle)
        return AversionStep(AversionAction.LOOK_AWAY, away, self._until_s)
