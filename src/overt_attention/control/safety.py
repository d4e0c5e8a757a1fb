"""Pepper's safety envelope: the one place every head and base command passes through.

Nothing the node sends to the robot may leave this envelope. The numbers and their sources:

* HeadYaw ±119.5° (±2.0857 rad) and HeadPitch −40.5°…+25.5° (−0.7068…0.4451 rad, positive down):
  Aldebaran's Pepper joint documentation (2-8, ``joints_pep``). The URDF allows pitch up to 36.5°
  down; the documented, tighter bound is used.
* The yaw-dependent pitch limits (Pepper's anti-collision envelope of the head against the shoulders),
  from the same page, interpolated linearly between the documented breakpoints.
* Joint speed limits from Pepper's URDF: HeadYaw 7.33998 rad/s, HeadPitch 9.22756 rad/s.
* Base rotation: ALMotion's move configuration for Pepper, MaxVelTheta 1.0 rad/s and MaxAccTheta
  0.75 rad/s² by default.
"""

from __future__ import annotations

import bisect
import logging
import math
from dataclasses import dataclass
from typing import List, Optional, Sequence, Tuple

import numpy as np

from ..types import BaseRotation, HeadPose, HeadTrajectory, TrajectoryPoint

LOGGER = logging.getLogger(__name__)

#: (|yaw| degrees, min pitch degrees, max pitch degrees): Pepper's documented head envelope.
PITCH_ENVELOPE_DEG: Tuple[Tuple[float, float, float], ...] = (
    (0.0, -40.5, 25.5),
    (33.33, -40.5, 25.5),
    (61.6, -35.2, 20.9),
    (91.4, -35.1, 13.5),
    (119.5, -35.0, 13.5),
)


_BREAKS_DEG = tuple(b[0] for b in PITCH_ENVELOPE_DEG)
_LOW_DEG = tuple(b[1] for b in PITCH_ENVELOPE_DEG)
_HIGH_DEG = tuple(b[2] for b in PITCH_ENVELOPE_DEG)


def _interp(x: float, xs: Sequence[float], ys: Sequence[float]) -> float:
    """``numpy.interp`` for one value, with its arithmetic (the envelope is checked for every point of
    every head goal: numpy's call overhead on a scalar was most of a social tick's time)."""
    if x <= xs[0]:
        return float(ys[0])
    if x >= xs[-1]:
        return float(ys[-1])
    j = bisect.bisect_right(xs, x) - 1
    slope = (ys[j + 1] - ys[j]) / (xs[j + 1] - xs[j])
    return slope * (x - xs[j]) + ys[j]


@dataclass(frozen=True)
class HeadLimits:
    """Joint ranges and speed limits of Pepper's head (radians, rad/s)."""

    yaw_min_rad: float = -2.0857
    yaw_max_rad: float = 2.0857
    pitch_min_rad: float = -0.7068
    pitch_max_rad: float = 0.4451
    yaw_vel_max_rad_s: float = 7.33998
    pitch_vel_max_rad_s: float = 9.22756

    def pitch_range_at_yaw(self, yaw_rad: float) -> Tuple[float, float]:
        """Return (min, max) pitch in radians allowed at ``yaw_rad`` (the anti-collision envelope)."""
        abs_yaw_deg = min(abs(math.degrees(yaw_rad)), PITCH_ENVELOPE_DEG[-1][0])
        low_deg = _interp(abs_yaw_deg, _BREAKS_DEG, _LOW_DEG)
        high_deg = _interp(abs_yaw_deg, _BREAKS_DEG, _HIGH_DEG)
        return (
            max(math.radians(low_deg), self.pitch_min_rad),
            min(math.radians(high_deg), self.pitch_max_rad),
        )

    def clamp(self, pose: HeadPose) -> HeadPose:
        """Saturate a pose into the envelope: yaw into its range, then pitch into the range at that yaw."""
        yaw = min(max(pose.yaw_rad, self.yaw_min_rad), self.yaw_max_rad)
        low, high = self.pitch_range_at_yaw(yaw)
        pitch = min(max(pose.pitch_rad, low), high)
        return HeadPose(pitch, yaw)

    def clamp_arrays(self, pitch_rad: np.ndarray, yaw_rad: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
        """:meth:`clamp` for arrays of poses, with the same arithmetic (the same floats, pose by pose)."""
        yaw = np.minimum(np.maximum(np.asarray(yaw_rad, dtype=float), self.yaw_min_rad), self.yaw_max_rad)
        abs_yaw_deg = np.minimum(np.abs(np.degrees(yaw)), PITCH_ENVELOPE_DEG[-1][0])
        low = np.maximum(np.radians(np.interp(abs_yaw_deg, _BREAKS_DEG, _LOW_DEG)), self.pitch_min_rad)
        high = np.minimum(np.radians(np.interp(abs_yaw_deg, _BREAKS_DEG, _HIGH_DEG)), self.pitch_max_rad)
        pitch = np.minimum(np.maximum(np.asarray(pitch_rad, dtype=float), low), high)
        return pitch, yaw

    def contains(self, pose: HeadPose, tolerance_rad: float = 1e-9) -> bool:
        """True when ``pose`` lies inside the envelope (within ``tolerance_rad``)."""
        if not (math.isfinite(pose.yaw_rad) and math.isfinite(pose.pitch_rad)):
            return False
        if not self.yaw_min_rad - tolerance_rad <= pose.yaw_rad <= self.yaw_max_rad + tolerance_rad:
            return False
        low, high = self.pitch_range_at_yaw(pose.yaw_rad)
        return low - tolerance_rad <= pose.pitch_rad <= high + tolerance_rad


@dataclass(frozen=True)
class BaseLimits:
    """Limits of the base rotation (ALMotion defaults for Pepper)."""

    max_vel_rad_s: float = 1.0
    max_acc_rad_s2: float = 0.75
    max_angle_per_command_rad: float = math.pi


#: Smallest time step between two points of a head goal.
MIN_POINT_STEP_S = 1e-3

PEPPER_HEAD_LIMITS = HeadLimits()
PEPPER_BASE_LIMITS = BaseLimits()


class SafetyEnvelope:
    """Clamps and checks every outgoing command; the only path from the core to the actuators.

    A head trajectory is made safe in three steps: non-finite points reject the whole goal, every
    position is saturated into the (yaw-dependent) envelope, and time is stretched where the speed
    between consecutive points would exceed the joint limit times ``velocity_fraction``.
    """

    def __init__(
        self,
        head: HeadLimits = PEPPER_HEAD_LIMITS,
        base: BaseLimits = PEPPER_BASE_LIMITS,
        *,
        velocity_fraction: float = 1.0,
    ) -> None:
        if not 0.0 < velocity_fraction <= 1.0:
            raise ValueError(f"`velocity_fraction` must be in (0, 1]; got {velocity_fraction!r}")
        self.head = head
        self.base = base
        self.yaw_vel_max_rad_s = head.yaw_vel_max_rad_s * velocity_fraction
        self.pitch_vel_max_rad_s = head.pitch_vel_max_rad_s * velocity_fraction

    # -- head ----------------------------------------------------------------------------------
    def enforce_head(self, trajectory: HeadTrajectory) -> Optional[HeadTrajectory]:
        """Return a trajectory inside the envelope, or ``None`` when it cannot be made safe."""
        if not trajectory.points:
            return None
        # Every point at once (this runs for every head goal): (time, pitch, yaw, pitch vel, yaw
        # vel, pitch acc, yaw acc) per row.
        values = np.array(trajectory.points, dtype=float)  # TrajectoryPoint is a tuple in this order
        finite = np.isfinite(values).all(axis=1)
        if not finite.all():
            LOGGER.error("rejected a head goal with a non-finite value: %s", trajectory.points[int(np.argmin(finite))])
            return None
        pitch, yaw = self.head.clamp_arrays(values[:, 1], values[:, 2])  # once, for both paths
        if self._already_safe(values, pitch, yaw):
            return trajectory  # what the planner sends: nothing to clamp or stretch
        clamped = self._clamp_points(values, pitch, yaw)
        timed = self._limit_speed(clamped)
        return HeadTrajectory(start_s=trajectory.start_s, points=tuple(timed))

    def _already_safe(self, values: np.ndarray, pitch: np.ndarray, yaw: np.ndarray) -> bool:
        """True when clamping (``pitch``, ``yaw``: the positions clamped) and stretching would leave
        every point as it is (the same checks, at once)."""
        if not (np.array_equal(pitch, values[:, 1]) and np.array_equal(yaw, values[:, 2])):
            return False
        if np.any(np.abs(values[:, 3]) > self.pitch_vel_max_rad_s) or np.any(np.abs(values[:, 4]) > self.yaw_vel_max_rad_s):
            return False
        times = values[:, 0]
        if np.any(times < 0.0):
            return False
        need = np.maximum(np.maximum(np.abs(np.diff(values[:, 1])) / self.pitch_vel_max_rad_s,
                                     np.abs(np.diff(values[:, 2])) / self.yaw_vel_max_rad_s), MIN_POINT_STEP_S)
        return bool(np.all(np.diff(times) >= need))

    def _clamp_points(self, values: np.ndarray, pitch: np.ndarray, yaw: np.ndarray) -> List[TrajectoryPoint]:
        """Positions into the envelope (``pitch``, ``yaw``: already clamped; a saturated joint rests at
        the bound), speeds into the limits."""
        pitch_moving, yaw_moving = pitch == values[:, 1], yaw == values[:, 2]
        pitch_vel = np.clip(np.where(pitch_moving, values[:, 3], 0.0), -self.pitch_vel_max_rad_s, self.pitch_vel_max_rad_s)
        yaw_vel = np.clip(np.where(yaw_moving, values[:, 4], 0.0), -self.yaw_vel_max_rad_s, self.yaw_vel_max_rad_s)
        pitch_acc = np.where(pitch_moving, values[:, 5], 0.0)
        yaw_acc = np.where(yaw_moving, values[:, 6], 0.0)
        times = np.maximum(values[:, 0], 0.0)
        columns = (times, pitch, yaw, pitch_vel, yaw_vel, pitch_acc, yaw_acc)
        return [TrajectoryPoint(*row) for row in zip(*(c.tolist() for c in columns))]

    def _limit_speed(self, points: List[TrajectoryPoint]) -> List[TrajectoryPoint]:
        """Stretch the time between points where the mean speed would exceed the limits.

        Times become strictly increasing (at least ``MIN_POINT_STEP_S`` apart). The first point keeps
        its time: the joint controller itself limits how fast the head reaches it.
        """
        out = [points[0]]
        for prev, cur in zip(points, points[1:]):
            dt_in = cur.time_from_start_s - prev.time_from_start_s
            need = max(
                abs(cur.pitch_rad - prev.pitch_rad) / self.pitch_vel_max_rad_s,
                abs(cur.yaw_rad - prev.yaw_rad) / self.yaw_vel_max_rad_s,
                MIN_POINT_STEP_S,
            )
            dt_out = max(dt_in, need)
            scale = min(1.0, dt_in / dt_out) if dt_in > 0 else 1.0
            out.append(TrajectoryPoint(
                out[-1].time_from_start_s + dt_out, cur.pitch_rad, cur.yaw_rad, cur.pitch_vel_rad_s * scale,
                cur.yaw_vel_rad_s * scale, cur.pitch_acc_rad_s2 * scale * scale, cur.yaw_acc_rad_s2 * scale * scale,
            ))
        return out

    def violations(self, trajectory: HeadTrajectory) -> List[str]:
        """List every way ``trajectory`` leaves the envelope (empty when it is safe)."""
        problems = []
        for i, p in enumerate(trajectory.points):
            if not self.head.contains(HeadPose(p.pitch_rad, p.yaw_rad), tolerance_rad=1e-9):
                problems.append(f"point {i}: pose ({p.pitch_rad:.4f}, {p.yaw_rad:.4f}) outside the envelope")
            if abs(p.pitch_vel_rad_s) > self.pitch_vel_max_rad_s + 1e-9:
                problems.append(f"point {i}: pitch velocity {p.pitch_vel_rad_s:.3f} rad/s over the limit")
            if abs(p.yaw_vel_rad_s) > self.yaw_vel_max_rad_s + 1e-9:
                problems.append(f"point {i}: yaw velocity {p.yaw_vel_rad_s:.3f} rad/s over the limit")
        for i, (a, b) in enumerate(zip(trajectory.points, trajectory.points[1:])):
            dt = b.time_from_start_s - a.time_from_start_s
            if dt <= 0:
                problems.append(f"points {i}-{i + 1}: time does not increase")
                continue
            if abs(b.pitch_rad - a.pitch_rad) / dt > self.pitch_vel_max_rad_s + 1e-6:
                problems.append(f"points {i}-{i + 1}: pitch speed over the limit")
            if abs(b.yaw_rad - a.yaw_rad) / dt > self.yaw_vel_max_rad_s + 1e-6:
                problems.append(f"points {i}-{i + 1}: yaw speed over the limit")
        return problems

    # -- base ----------------------------------------------------------------------------------
    def enforce_base(self, command: BaseRotation) -> BaseRotation:
        """Bound a base command; anything non-finite or malformed becomes a stop."""
        if command.stop:
            return BaseRotation(stop=True)
        if command.angle_rad is not None and command.angular_vel_rad_s is None:
            if not math.isfinite(command.angle_rad):
                LOGGER.error("rejected a non-finite base rotation; stopping the base instead")
                return BaseRotation(stop=True)
            return BaseRotation(angle_rad=_clip(command.angle_rad, self.base.max_angle_per_command_rad))
        if command.angular_vel_rad_s is not None and command.angle_rad is None:
            if not math.isfinite(command.angular_vel_rad_s):
                LOGGER.error("rejected a non-finite base velocity; stopping the base instead")
                return BaseRotation(stop=True)
            return BaseRotation(angular_vel_rad_s=_clip(command.angular_vel_rad_s, self.base.max_vel_rad_s))
        LOGGER.error("rejected a base command with neither or both of angle and velocity: %s", command)
        return BaseRotation(stop=True)


def _clip(value: float, bound: float) -> float:
    return min(max(value, -bound), bound)
