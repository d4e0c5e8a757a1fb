"""A short history of head joint states and base headings, for capture-time geometry.

Why: a face, sound or image percept arrives 50–300 ms after it was captured. Converting its
image-relative angles with the head pose at *arrival* adds the head's motion in between to the
target (the head overshoots, then chases its own error: the Reachy Mini field fix cut overshoot
from 12–15° to under 4° by using the pose at the frame's time stamp). This history answers "where
was the head (and the base) at time t" by linear interpolation between recorded samples.

Rules: stamps are seconds on the caller's clock; samples must come in time order (a sample older
than the newest resets that history and logs it: a simulator restart or a bag loop); the history
keeps at least ``window_s`` of samples and at most ``max_samples``; a query up to ``clamp_s``
outside the recorded span returns the nearest sample flagged ``clamped=True``, further out
``None``. Headings are interpolated along the shorter arc and returned wrapped into (−π, π].
"""

from __future__ import annotations

import bisect
import logging
import math
from dataclasses import dataclass
from typing import List, NamedTuple, Optional, Tuple

from .geometry import wrap_angle_rad as _wrap
from ..types import HeadPose, JointStateSample, RobotPose

LOGGER = logging.getLogger(__name__)


class HeadLookup(NamedTuple):
    """The head pose at a queried time; ``clamped`` when the time lay outside the recorded span."""

    pose: HeadPose
    clamped: bool


class HeadingLookup(NamedTuple):
    """The base heading (rad, wrapped into (−π, π]) at a queried time; ``clamped`` as for the head."""

    theta_rad: float
    clamped: bool


@dataclass(frozen=True)
class PoseHistoryConfig:
    """How much history to keep and how far outside it a query may be answered.

    Attributes:
        window_s: seconds of samples kept behind the newest one (≥ 2 s: percepts are at most a
            few hundred milliseconds late, and a margin costs little).
        max_samples: hard bound on each history's length (joint states come at about 50 Hz).
        clamp_s: a query this far outside the recorded span is answered with the nearest sample
            (flagged); percepts are often stamped a little after the newest joint state.
    """

    window_s: float = 3.0
    max_samples: int = 1000
    clamp_s: float = 0.1

    def __post_init__(self) -> None:
        problems = []
        if not (isinstance(self.window_s, (int, float)) and math.isfinite(self.window_s) and 2.0 <= self.window_s <= 600.0):
            problems.append(f"`window_s` must be in [2, 600] seconds; got {self.window_s!r}")
        if isinstance(self.max_samples, bool) or not isinstance(self.max_samples, int) or not 2 <= self.max_samples <= 1_000_000:
            problems.append(f"`max_samples` must be an integer in [2, 1000000]; got {self.max_samples!r}")
        if not (isinstance(self.clamp_s, (int, float)) and math.isfinite(self.clamp_s) and 0.0 <= self.clamp_s <= 10.0):
            problems.append(f"`clamp_s` must be in [0, 10] seconds; got {self.clamp_s!r}")
        if problems:
            raise ValueError("invalid PoseHistoryConfig: " + "; ".join(problems))


class _Series:
    """Stamped tuples of floats in time order, bounded in age and count."""

    def __init__(self, name: str, config: PoseHistoryConfig):
        self.name = name
        self.config = config
        self.stamps: List[float] = []
        self.values: List[Tuple[float, ...]] = []

    def add(self, stamp_s: float, value: Tuple[float, ...]) -> bool:
        """Append a sample; returns False (after clearing) when time went backwards."""
        if not (math.isfinite(stamp_s) and all(math.isfinite(v) for v in value)):
            LOGGER.warning("%s history: ignored a non-finite sample at %r", self.name, stamp_s)
            return True
        if self.stamps and stamp_s < self.stamps[-1]:
            LOGGER.warning("%s history: time went backwards (%.3f s -> %.3f s); history cleared",
                           self.name, self.stamps[-1], stamp_s)
            self.clear()
            self.stamps.append(stamp_s)
            self.values.append(value)
            return False
        if self.stamps and stamp_s == self.stamps[-1]:
            self.values[-1] = value  # a repeated stamp: keep the newer reading
            return True
        self.stamps.append(stamp_s)
        self.values.append(value)
        oldest = bisect.bisect_left(self.stamps, stamp_s - self.config.window_s)
        excess = max(oldest - 1, len(self.stamps) - self.config.max_samples, 0)  # keep one sample before the window
        if excess:
            del self.stamps[:excess]
            del self.values[:excess]
        return True

    def clear(self) -> None:
        self.stamps.clear()
        self.values.clear()

    def bracket(self, stamp_s: float) -> Optional[Tuple[Tuple[float, ...], Tuple[float, ...], float, bool]]:
        """(before, after, fraction, clamped) around ``stamp_s``, or None when out of reach."""
        if not self.stamps or not math.isfinite(stamp_s):
            return None
        first, last = self.stamps[0], self.stamps[-1]
        if stamp_s < first or stamp_s > last:
            edge = first if stamp_s < first else last
            if abs(stamp_s - edge) > self.config.clamp_s:
                return None
            value = self.values[0] if stamp_s < first else self.values[-1]
            return value, value, 0.0, True
        k = bisect.bisect_right(self.stamps, stamp_s) - 1
        if k >= len(self.stamps) - 1:
            return self.values[-1], self.values[-1], 0.0, False
        t0, t1 = self.stamps[k], self.stamps[k + 1]
        return self.values[k], self.values[k + 1], (stamp_s - t0) / (t1 - t0), False


class PoseHistory:
    """Recent head joint states and base headings, queried at a percept's capture time."""

    def __init__(self, config: PoseHistoryConfig = PoseHistoryConfig()) -> None:
        self.config = config
        self._head = _Series("head", config)
        self._base = _Series("base heading", config)

    def add_joints(self, sample: JointStateSample) -> None:
        """Record a measured head joint state."""
        if not self._head.add(sample.stamp_s, (sample.pitch_rad, sample.yaw_rad)):
            self._base.clear()  # one clock for both: a restart invalidates both

    def add_pose(self, pose: RobotPose) -> None:
        """Record a base pose (only the heading is kept)."""
        if not self._base.add(pose.stamp_s, (pose.theta_rad,)):
            self._head.clear()

    def reset(self) -> None:
        self._head.clear()
        self._base.clear()

    @property
    def head_span_s(self) -> Optional[Tuple[float, float]]:
        """(oldest, newest) stamp of the head history, None when empty."""
        return (self._head.stamps[0], self._head.stamps[-1]) if self._head.stamps else None

    @property
    def base_span_s(self) -> Optional[Tuple[float, float]]:
        return (self._base.stamps[0], self._base.stamps[-1]) if self._base.stamps else None

    def __len__(self) -> int:
        return len(self._head.stamps) + len(self._base.stamps)

    def head_at(self, stamp_s: float) -> Optional[HeadLookup]:
        """Head pose at ``stamp_s`` (linear interpolation), flagged when clamped, None out of reach."""
        found = self._head.bracket(stamp_s)
        if found is None:
            return None
        before, after, f, clamped = found
        pose = HeadPose(before[0] + f * (after[0] - before[0]), before[1] + f * (after[1] - before[1]))
        return HeadLookup(pose, clamped)

    def heading_at(self, stamp_s: float) -> Optional[HeadingLookup]:
        """Base heading at ``stamp_s``, interpolated along the shorter arc, wrapped into (−π, π]."""
        found = self._base.bracket(stamp_s)
        if found is None:
            return None
        before, after, f, clamped = found
        theta = before[0] + f * _wrap(after[0] - before[0])
        return HeadingLookup(_wrap(theta), clamped)

    def gaze_yaw_at(self, stamp_s: float) -> Optional[Tuple[float, bool]]:
        """Absolute gaze yaw (heading + head yaw, wrapped) at ``stamp_s`` and whether either was clamped."""
        head, heading = self.head_at(stamp_s), self.heading_at(stamp_s)
        if head is None or heading is None:
            return None
        return _wrap(heading.theta_rad + head.pose.yaw_rad), head.clamped or heading.clamped

