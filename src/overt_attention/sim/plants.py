"""Simulation plants: Pepper's head under a joint trajectory controller, and its rotating base.

Why: the planner, the benchmarks and the simulator need something that moves the way the robot
does, with its limits, without ROS. Both plants are advanced to a time (``step(now_s)``), clamp to
their limits and reuse the core types (pyrobosim's ``RobotDynamics.step`` pattern).

* :class:`HeadPlant` behaves like ros_control's ``JointTrajectoryController``: a new goal replaces
  the running one from its ``start_s`` (pre-emption), starting from the controller's current
  desired state; between points that carry positions, velocities and accelerations it
  interpolates with quintics, between position-only points linearly (the original node's
  single-point 0.5 s goal is then a linear ramp from where the head is). The head follows the
  interpolated reference except that joint speed is clamped to the limits and positions to the
  envelope.
* :class:`BasePlant` executes ``BaseRotation`` commands: a displacement as a trapezoidal turn
  inside MaxVelTheta / MaxAccTheta (like ``ALMotion.moveTo``), a velocity command ramped within
  MaxAccTheta and stopped by a watchdog when commands stop coming, and a stop that brakes.
"""

from __future__ import annotations

import bisect
import logging
import math
from collections import deque
from typing import Deque, List, Optional, Tuple

import numpy as np

from ..perception.geometry import wrap_angle_rad
from ..motion import PITCH, YAW, evaluate_quintic, quintic_coefficients
from ..control.safety import PEPPER_BASE_LIMITS, PEPPER_HEAD_LIMITS, BaseLimits, HeadLimits
from ..types import Action, BaseRotation, HeadPose, HeadTrajectory, JointStateSample, RobotPose

LOGGER = logging.getLogger(__name__)

#: Interpolation modes of :meth:`HeadPlant.set_trajectory`.
INTERPOLATIONS = ("auto", "quintic", "linear")


class _Reference:
    """The controller's reference: knots (time, pos, vel, acc) and the interpolation between them."""

    def __init__(self, times: List[float], states: np.ndarray, linear: bool):
        self.times = times  # absolute, increasing
        self.states = states  # (k, 3, 2): [pos, vel, acc] x [pitch, yaw]
        self.linear = linear

    @property
    def end_s(self) -> float:
        return self.times[-1]

    def at(self, t_s: float) -> np.ndarray:
        """Desired [pos, vel, acc] (3, 2) at ``t_s``; holds the last knot after the end."""
        if t_s >= self.times[-1] or len(self.times) == 1:
            final = self.states[-1].copy()
            final[1:] = 0.0
            return final
        if t_s <= self.times[0]:
            return self.states[0].copy()
        k = bisect.bisect_right(self.times, t_s) - 1
        t0, t1 = self.times[k], self.times[k + 1]
        s0, s1 = self.states[k], self.states[k + 1]
        duration = t1 - t0
        tau = (t_s - t0) / duration
        if self.linear:
            pos = s0[0] + tau * (s1[0] - s0[0])
            return np.stack([pos, (s1[0] - s0[0]) / duration, np.zeros(2)])
        c = quintic_coefficients(s0[0], s0[1], s0[2], s1[0], s1[1], s1[2], duration)
        q, qd, qdd = evaluate_quintic(c, duration, np.array([tau]))
        return np.stack([q[0], qd[0], qdd[0]])


class HeadPlant:
    """Pepper's head behind a ``JointTrajectoryController`` over [HeadPitch, HeadYaw]."""

    def __init__(
        self,
        limits: HeadLimits = PEPPER_HEAD_LIMITS,
        initial: HeadPose = HeadPose(-0.2, 0.0),
        *,
        max_substep_s: float = 0.005,
    ) -> None:
        if not max_substep_s > 0.0:
            raise ValueError(f"`max_substep_s` must be > 0; got {max_substep_s!r}")
        if not limits.contains(initial):
            raise ValueError(f"`initial` must lie inside the head envelope; got {initial}")
        self.limits = limits
        self.max_substep_s = max_substep_s
        self._pos = np.array([initial.pitch_rad, initial.yaw_rad], dtype=float)
        self._vel = np.zeros(2)
        self._now_s: Optional[float] = None
        self._reference: Optional[_Reference] = None
        self._pending: Optional[Tuple[HeadTrajectory, bool]] = None
        self._vmax = np.array([limits.pitch_vel_max_rad_s, limits.yaw_vel_max_rad_s])

    # -- commands ------------------------------------------------------------------------------
    def set_trajectory(self, traj: HeadTrajectory, *, interpolation: str = "auto") -> None:
        """Replace any running goal with ``traj`` from ``traj.start_s`` on (pre-emption).

        ``interpolation``: ``auto`` (linear when every point is position-only, i.e. all velocities
        and accelerations are zero, else quintic), ``quintic`` or ``linear``.
        """
        if interpolation not in INTERPOLATIONS:
            raise ValueError(f"`interpolation` must be one of {', '.join(INTERPOLATIONS)}; got {interpolation!r}")
        if not traj.points:
            LOGGER.warning("empty head trajectory ignored")
            return
        if interpolation == "auto":
            linear = all(
                p.pitch_vel_rad_s == 0.0 and p.yaw_vel_rad_s == 0.0 and p.pitch_acc_rad_s2 == 0.0 and p.yaw_acc_rad_s2 == 0.0
                for p in traj.points
            )
        else:
            linear = interpolation == "linear"
        self._pending = (traj, linear)
        if self._now_s is not None and traj.start_s <= self._now_s:
            self._activate(self._now_s)

    def cancel(self, now_s: float) -> None:
        """Advance to ``now_s``, then hold where the head is (the controller's cancel)."""
        self.step(now_s)
        self._reference = None
        self._pending = None
        self._vel = np.zeros(2)

    # -- state ---------------------------------------------------------------------------------
    @property
    def pose(self) -> HeadPose:
        return HeadPose(float(self._pos[PITCH]), float(self._pos[YAW]))

    def is_active(self, now_s: float) -> bool:
        """True while a goal is pending or its reference has not reached its last point."""
        if self._pending is not None:
            return True
        return self._reference is not None and now_s < self._reference.end_s

    def desired(self, now_s: float) -> np.ndarray:
        """The controller's desired [pos, vel, acc] (3, 2) at ``now_s`` (holding: the head at rest)."""
        if self._reference is None:
            return np.stack([self._pos, np.zeros(2), np.zeros(2)])
        return self._reference.at(now_s)

    def step(self, now_s: float) -> JointStateSample:
        """Advance to ``now_s`` and return the joint state measured there."""
        if self._now_s is None or now_s < self._now_s:
            if self._now_s is not None:
                LOGGER.warning("head plant: time went backwards (%.3f s -> %.3f s); holding", self._now_s, now_s)
                self._reference = None
            self._now_s = float(now_s)
            if self._pending is not None and self._pending[0].start_s <= now_s:
                self._activate(now_s)
            return self._sample()
        while self._now_s < now_s - 1e-12:
            target = min(now_s, self._now_s + self.max_substep_s)
            if self._pending is not None and self._now_s < self._pending[0].start_s <= target:
                target = self._pending[0].start_s
            self._advance(target)
            if self._pending is not None and self._pending[0].start_s <= self._now_s:
                self._activate(self._now_s)
        return self._sample()

    # -- internals -----------------------------------------------------------------------------
    def _activate(self, t_s: float) -> None:
        traj, linear = self._pending
        self._pending = None
        origin = self.desired(t_s)
        times: List[float] = [t_s]
        states = [origin]
        for p in traj.points:
            t = traj.start_s + p.time_from_start_s
            if t < t_s:
                continue  # a point in the past: the controller drops it
            state = np.array([
                [p.pitch_rad, p.yaw_rad],
                [p.pitch_vel_rad_s, p.yaw_vel_rad_s],
                [p.pitch_acc_rad_s2, p.yaw_acc_rad_s2],
            ])
            if t <= times[-1] + 1e-12:
                times[-1], states[-1] = t, state  # a point at the start replaces the current state
            else:
                times.append(t)
                states.append(state)
        self._reference = _Reference(times, np.array(states), linear)

    def _advance(self, t_s: float) -> None:
        dt = t_s - self._now_s
        desired = self.desired(t_s)[0]
        move = np.clip(desired - self._pos, -self._vmax * dt, self._vmax * dt)
        new = self._pos + move
        safe = self.limits.clamp(HeadPose(float(new[PITCH]), float(new[YAW])))
        new = np.array([safe.pitch_rad, safe.yaw_rad])
        self._vel = (new - self._pos) / dt if dt > 0 else np.zeros(2)
        self._pos = new
        self._now_s = t_s

    def _sample(self) -> JointStateSample:
        return JointStateSample(
            stamp_s=float(self._now_s),
            pitch_rad=float(self._pos[PITCH]),
            yaw_rad=float(self._pos[YAW]),
            pitch_vel_rad_s=float(self._vel[PITCH]),
            yaw_vel_rad_s=float(self._vel[YAW]),
        )


class BasePlant:
    """Pepper's base rotating in place under ``BaseRotation`` commands, within ``BaseLimits``."""

    def __init__(
        self,
        limits: BaseLimits = PEPPER_BASE_LIMITS,
        pose: RobotPose = RobotPose(0.0, 0.0, 0.0, 0.0),
        watchdog_s: float = 0.5,
        *,
        max_substep_s: float = 0.002,
        max_commands: int = 10000,
    ) -> None:
        if not (isinstance(max_commands, int) and max_commands >= 1):
            raise ValueError(f"`max_commands` must be an integer >= 1; got {max_commands!r}")
        if not (math.isfinite(watchdog_s) and watchdog_s > 0.0):
            raise ValueError(f"`watchdog_s` must be a finite number > 0; got {watchdog_s!r}")
        if not max_substep_s > 0.0:
            raise ValueError(f"`max_substep_s` must be > 0; got {max_substep_s!r}")
        self.limits = limits
        self.watchdog_s = float(watchdog_s)
        self.max_substep_s = max_substep_s
        self._x_m, self._y_m = pose.x_m, pose.y_m
        self._heading_rad = float(pose.theta_rad)  # unwrapped
        self._vel = 0.0
        self._now_s = float(pose.stamp_s)
        self._started = False
        self._mode = "idle"  # idle | displacement | velocity | stop
        self._target_rad = 0.0
        self._cmd_vel = 0.0
        self._last_vel_cmd_s = -math.inf
        self._segments: List[List[float]] = []  # [duration_s, acceleration] of a displacement
        self.commands: Deque[Tuple[float, BaseRotation]] = deque(maxlen=max_commands)
        """The last ``max_commands`` commands received, with their times (for tests counting base turns)."""

    @property
    def heading_unwrapped_rad(self) -> float:
        """Heading without wrapping (the total turned from the start plus the initial heading)."""
        return self._heading_rad

    @property
    def angular_vel_rad_s(self) -> float:
        return self._vel

    @property
    def pose(self) -> RobotPose:
        return RobotPose(self._now_s, self._x_m, self._y_m, wrap_angle_rad(self._heading_rad))

    def is_moving(self) -> bool:
        return self._vel != 0.0 or self._mode in ("displacement", "velocity")

    def command(self, cmd: BaseRotation, now_s: float) -> None:
        """Advance to ``now_s`` and take ``cmd``; a new command replaces the running one."""
        self.step(now_s)
        self.commands.append((float(now_s), cmd))
        if cmd.stop:
            self._mode = "stop"
        elif cmd.angle_rad is not None and cmd.angular_vel_rad_s is None and math.isfinite(cmd.angle_rad):
            self._mode = "displacement"
            self._target_rad = self._heading_rad + cmd.angle_rad
            self._segments = _displacement_segments(cmd.angle_rad, self._vel, self.limits)
        elif cmd.angular_vel_rad_s is not None and cmd.angle_rad is None and math.isfinite(cmd.angular_vel_rad_s):
            self._mode = "velocity"
            self._cmd_vel = float(np.clip(cmd.angular_vel_rad_s, -self.limits.max_vel_rad_s, self.limits.max_vel_rad_s))
            self._last_vel_cmd_s = float(now_s)
        else:
            LOGGER.warning("base plant: malformed command %s treated as a stop", cmd)
            self._mode = "stop"

    def step(self, now_s: float) -> RobotPose:
        """Advance to ``now_s`` and return the pose there."""
        if not self._started or now_s < self._now_s:
            if self._started:
                LOGGER.warning("base plant: time went backwards (%.3f s -> %.3f s); stopping", self._now_s, now_s)
                self._vel, self._mode = 0.0, "idle"
            self._started = True
            self._now_s = float(now_s)
            return self.pose
        while self._now_s < now_s - 1e-12:
            dt = min(self.max_substep_s, now_s - self._now_s)
            self._advance(dt)
        return self.pose

    def _advance(self, dt: float) -> None:
        a_max, v_max = self.limits.max_acc_rad_s2, self.limits.max_vel_rad_s
        if self._mode == "velocity" and self._now_s + dt - self._last_vel_cmd_s > self.watchdog_s:
            LOGGER.debug("base plant: no velocity command for %.2f s; braking", self.watchdog_s)
            self._mode = "stop"
        self._now_s += dt
        if self._mode == "displacement":
            # Exact integration of the planned constant-acceleration segments.
            while dt > 1e-15 and self._segments:
                segment = self._segments[0]
                h = min(dt, segment[0])
                self._heading_rad += self._vel * h + 0.5 * segment[1] * h * h
                self._vel += segment[1] * h
                segment[0] -= h
                dt -= h
                if segment[0] <= 1e-15:
                    self._segments.pop(0)
            if not self._segments:
                self._heading_rad, self._vel, self._mode = self._target_rad, 0.0, "idle"
            return
        desired = self._cmd_vel if self._mode == "velocity" else 0.0
        new_vel = self._vel + float(np.clip(desired - self._vel, -a_max * dt, a_max * dt))
        new_vel = float(np.clip(new_vel, -v_max, v_max))
        self._heading_rad += 0.5 * (self._vel + new_vel) * dt
        self._vel = new_vel
        if self._mode == "stop" and self._vel == 0.0:
            self._mode = "idle"


def apply_action(action: Action, head: HeadPlant, base: BasePlant, now_s: float) -> None:
    """Do what the controller handed the shell, as the ROS node does: cancel the running head goal
    (when no new one replaces it), start the new head goal, send the base command."""
    if action.cancel_head and action.head is None:
        head.cancel(now_s)
    if action.head is not None:
        head.set_trajectory(action.head)
    if action.base is not None:
        base.command(action.base, now_s)


def _displacement_segments(angle_rad: float, vel_rad_s: float, limits: BaseLimits) -> List[List[float]]:
    """Time-optimal constant-acceleration segments that turn by ``angle_rad`` from speed ``vel_rad_s``.

    From rest this is the trapezoid (or triangle) inside MaxVelTheta / MaxAccTheta; a base already
    turning first brakes (or keeps part of its speed) as needed, and comes back if it cannot stop
    before the target.
    """
    a, v_max = limits.max_acc_rad_s2, limits.max_vel_rad_s
    sign = 1.0 if angle_rad > 0.0 or (angle_rad == 0.0 and vel_rad_s < 0.0) else -1.0
    distance, u0 = abs(angle_rad), vel_rad_s * sign  # speed toward the target
    segments: List[List[float]] = []
    if u0 < 0.0:  # turning away: brake first, the distance grows by the braking distance
        segments.append([-u0 / a, sign * a])
        distance += u0 * u0 / (2.0 * a)
        u0 = 0.0
    elif u0 * u0 / (2.0 * a) > distance:  # cannot stop in time: brake, then come back
        segments.append([u0 / a, -sign * a])
        return segments + _displacement_segments(-sign * (u0 * u0 / (2.0 * a) - distance), 0.0, limits)
    if u0 > v_max:
        peak = v_max
        segments.append([(u0 - v_max) / a, -sign * a])
        d1 = (u0 * u0 - v_max * v_max) / (2.0 * a)
    else:
        peak = min(v_max, math.sqrt(a * distance + 0.5 * u0 * u0))
        segments.append([(peak - u0) / a, sign * a])
        d1 = (peak * peak - u0 * u0) / (2.0 * a)
    d3 = peak * peak / (2.0 * a)
    if peak > 0.0:
        segments.append([max(distance - d1 - d3, 0.0) / peak, 0.0])
    segments.append([peak / a, -sign * a])
    return [s for s in segments if s[0] > 0.0]
