"""The online gaze planner: one object owns head and base motion, so they cannot fight."""

from __future__ import annotations

import enum
import logging
import math
from collections import deque
from typing import Deque, Optional, Tuple

import numpy as np

from ..perception.geometry import wrap_angle_rad as _wrap
from ..control.safety import PEPPER_BASE_LIMITS, PEPPER_HEAD_LIMITS, BaseLimits, HeadLimits
from ..types import BaseRotation, GazeRequest, HeadPose, HeadTrajectory, JointStateSample, TrajectoryPoint
from .base_turn import BaseTurnPlan
from .duration import sample_head_trajectory, shift_duration_s
from .gaze_plan import GazePlan, plan_scheduled_shift
from .settings import MotionConfig, request_variant
from .trajectory import PITCH, YAW, MinJerkTrajectory

LOGGER = logging.getLogger(__name__)

class HeadSource(enum.Enum):
    """Where the planner takes the head's state from to plan the next shift."""

    MEASURED = "measured"
    """Nothing planned: the latest measured joint state, with its velocity."""
    PLANNED = "planned"
    """The planner's own plan, sampled at the tick's time (C² continuity)."""
    HELD = "held"
    """Cancelled: the head holds; a measurement from before the cancel counts as at rest."""


class BaseState(enum.Enum):
    """What the planner owes the base (the value is the name used in logs)."""

    IDLE = "idle"
    """Nothing to send (a finished turn may still be remembered as :attr:`GazeMotionPlanner.base_plan`)."""
    PLANNED = "planned"
    """A turn is planned; its first command is not sent yet."""
    SENT = "sent"
    """The turn's commands are going out (``moveto``: the displacement was sent; ``velocity``: the
    stream runs, and one stop is owed when it ends)."""
    STOP_OWED = "stop_owed"
    """One stop is to be sent (a cancel, a stop request, or a stream cut short)."""


#: How many base-turn start times the planner keeps (for tests and the log; bounded in a long run).
TURN_STARTS_KEPT = 64


class GazeMotionPlanner:
    """The online gaze planner: one object owns head and base motion, so they cannot fight.

    Each tick a mode may call :meth:`retarget` with where it wants to look (head angles relative to
    the base now). The planner continues from the state of its own plan at ``now_s`` (or from the
    last measured joint state when nothing is planned or after :meth:`cancel`), filters the goal
    (dead zone, oscillation guard), decides whether the base must turn, and returns the head goal
    to send — or ``None`` when nothing should be sent. Base commands for the tick come from
    :meth:`base_command`.
    """

    def __init__(
        self,
        config: MotionConfig = MotionConfig(),
        *,
        head_limits: HeadLimits = PEPPER_HEAD_LIMITS,
        base_limits: BaseLimits = PEPPER_BASE_LIMITS,
    ) -> None:
        if not isinstance(config, MotionConfig):
            raise TypeError(f"`config` must be a MotionConfig; got {type(config).__name__}")
        self.config = config
        self.head_limits = head_limits
        self.base_limits = base_limits
        self._reset()

    # -- state ---------------------------------------------------------------------------------
    def _reset(self) -> None:
        self._head = HeadSource.MEASURED
        self._plan: Optional[GazePlan] = None
        self._hold: Optional[TrajectoryPoint] = None
        self._measured: Optional[JointStateSample] = None
        self._cancelled_at_s: Optional[float] = None
        self._last_now_s: Optional[float] = None
        self._last_turn_end_s = -math.inf
        self._base_plan: Optional[BaseTurnPlan] = None
        self._base_state = BaseState.IDLE
        self._arrival_s: Optional[float] = None
        self._moves: Deque[Tuple[float, int, int]] = deque(maxlen=64)
        self.turn_starts_s: Deque[float] = deque(maxlen=TURN_STARTS_KEPT)
        """When the latest base turns started (the last ``TURN_STARTS_KEPT``; memory stays bounded)."""
        self.last_reason = ""
        """Why the last :meth:`retarget` did what it did."""

    def _check_time(self, now_s: float) -> None:
        if not math.isfinite(now_s):
            raise ValueError(f"`now_s` must be finite; got {now_s!r}")
        if self._last_now_s is not None and now_s < self._last_now_s - 1e-9:
            LOGGER.warning("time went backwards (%.3f s -> %.3f s); forgetting the planned motion", self._last_now_s, now_s)
            self._reset()
        self._last_now_s = now_s

    def observe_joints(self, sample: JointStateSample) -> None:
        """Record the latest measured head joint state (used when nothing is planned)."""
        if self._measured is not None and sample.stamp_s < self._measured.stamp_s - 1e-9:
            LOGGER.warning("joint state time went backwards (%.3f s -> %.3f s)", self._measured.stamp_s, sample.stamp_s)
        self._measured = sample

    @property
    def base_state(self) -> BaseState:
        """What the planner owes the base now."""
        return self._base_state

    @property
    def base_plan(self) -> Optional[BaseTurnPlan]:
        """The base turn in force (or last planned), ``None`` when none was planned or it was cancelled."""
        return self._base_plan

    def base_active(self, now_s: float) -> bool:
        return self._base_plan is not None and now_s < self._base_plan.end_s

    def planned_end_s(self) -> Optional[float]:
        return self._plan.end_s if self._plan is not None else None

    def state_at(self, now_s: float) -> Optional[TrajectoryPoint]:
        """Commanded head state at ``now_s``: from the plan, else the hold or the measurement."""
        if self._head is HeadSource.PLANNED:
            return self._plan.state(now_s)
        if self._measured is not None:
            m = self._measured
            moving = self._head is HeadSource.MEASURED or m.stamp_s >= self._cancelled_at_s
            vel = (m.pitch_vel_rad_s, m.yaw_vel_rad_s) if moving else (0.0, 0.0)
            return TrajectoryPoint(0.0, m.pitch_rad, m.yaw_rad, vel[0], vel[1])
        if self._head is HeadSource.HELD and self._hold is not None:
            return TrajectoryPoint(0.0, self._hold.pitch_rad, self._hold.yaw_rad)
        return None

    @property
    def head_source(self) -> HeadSource:
        """Where the next shift starts from."""
        return self._head

    def _adopt(self, plan: GazePlan, arrival_s: float) -> None:
        self._head = HeadSource.PLANNED
        self._plan = plan
        self._arrival_s = arrival_s
        self._cancelled_at_s = None

    def _follow_joints(self) -> None:
        self._head = HeadSource.MEASURED
        self._plan = None
        self._hold = None
        self._cancelled_at_s = None

    def cancel(self, now_s: float, *, keep_cooldown: bool = True) -> None:
        """Stop: the head holds where it is, a base turn in progress is stopped (see :meth:`base_command`).

        ``keep_cooldown=False`` (a new mode request, a deliberate command) lets the next goal turn
        the base at once; the cooldown only keeps one mode's own tracking from twitching the base.
        """
        self._check_time(now_s)
        state = self.state_at(now_s)
        self._hold = TrajectoryPoint(0.0, state.pitch_rad, state.yaw_rad) if state is not None else None
        self._head = HeadSource.HELD
        self._plan = None
        self._cancelled_at_s = float(now_s)
        self._stop_base(now_s)
        if not keep_cooldown:
            self._last_turn_end_s = -math.inf
        self.last_reason = "cancelled"

    def resync_head(self, now_s: float) -> None:
        """The last head goal was not executed (rejected, aborted): plan the next one from the joints.

        A base turn in progress keeps running.
        """
        self._check_time(now_s)
        self._follow_joints()
        self.last_reason = "head goal not executed; planning from the joints"

    def base_busy(self, now_s: float) -> bool:
        """True while a base turn runs or its final stop is still to be sent."""
        return self._base_state is BaseState.STOP_OWED or self.base_active(now_s) or self._stream_owes_stop()

    def base_commands_owed(self) -> bool:
        """True while the next tick owes the base a command: a planned turn's first one, a stop, or
        (``velocity``) the stream's next rate. A ``moveto`` turn under way owes nothing more."""
        return self._base_state in (BaseState.PLANNED, BaseState.STOP_OWED) or self._stream_owes_stop()

    def _stream_owes_stop(self) -> bool:
        """A velocity stream was sent: its stop is owed even after the planned end."""
        return self._base_state is BaseState.SENT and self.config.base_interface == "velocity"

    @property
    def arrival_s(self) -> Optional[float]:
        """When the gaze of the last planned shift reaches its goal (after a turn it waits for)."""
        return self._arrival_s

    def active(self, now_s: float) -> bool:
        """True while something is planned or still to be sent: a head move, a base turn or a stop."""
        if self.base_busy(now_s):
            return True  # a turn, or the stop at the end of its stream, is still to come
        return self._plan is not None and now_s < self._plan.end_s

    # -- base ----------------------------------------------------------------------------------
    def base_command(self, now_s: float) -> Optional[BaseRotation]:
        """What to send to the base this tick, or ``None``.

        ``moveto``: the displacement once, when a turn starts. ``velocity``: the planned rate every
        tick during the turn, then one stop. After :meth:`cancel` during a turn: one stop.
        """
        if self._base_state is BaseState.STOP_OWED:
            self._base_state = BaseState.IDLE
            return BaseRotation(stop=True)
        plan = self._base_plan
        if plan is None or now_s < plan.start_s:
            return None
        if self.config.base_interface == "moveto":
            if self._base_state is not BaseState.PLANNED:
                return None
            self._base_state = BaseState.SENT
            return plan.displacement_command()
        if now_s < plan.end_s:
            self._base_state = BaseState.SENT
            return plan.velocity_command(now_s, lookahead_s=self.config.base_command_lookahead_s)
        if self._base_state is BaseState.SENT:
            self._base_state = BaseState.IDLE
            self._base_plan = None
            return BaseRotation(stop=True)
        return None

    # -- retarget ------------------------------------------------------------------------------
    def retarget(
        self,
        goal: HeadPose,
        now_s: float,
        *,
        allow_base: bool = True,
        duration_s: Optional[float] = None,
        dead_zone_deg: Optional[float] = None,
    ) -> Optional[HeadTrajectory]:
        """Aim the gaze at ``goal`` (head angles relative to the base at ``now_s``).

        Returns the head goal to send (starting at ``now_s``, C²-continuous with the previous one),
        or ``None`` when nothing should be sent: the goal lies in the dead zone, the oscillation
        guard holds it, or the head's state is unknown. ``last_reason`` says which.

        Args:
            allow_base: the base may turn (a goal beyond the threshold or behind the robot);
                otherwise the goal is clamped into the head's range.
            duration_s: the shift's duration instead of the amplitude law (the speed cap still
                lengthens it when needed).
            dead_zone_deg: this request's dead zone instead of the configured one (a static,
                precise target such as a world point can use a smaller one).
        """
        self._check_time(now_s)
        cfg = self._request_config(duration_s, dead_zone_deg)
        if not (math.isfinite(goal.pitch_rad) and math.isfinite(goal.yaw_rad)):
            self.last_reason = f"rejected a non-finite goal {goal}"
            LOGGER.error(self.last_reason)
            return None
        self._maybe_resync(now_s)
        start = self.state_at(now_s)
        if start is None:
            self.last_reason = "no joint state yet: the head's position is unknown"
            LOGGER.warning(self.last_reason)
            return None
        goal_yaw = _wrap(goal.yaw_rad)
        if allow_base and self.wants_realignment(goal_yaw, now_s):
            return self._realign(HeadPose(goal.pitch_rad, goal_yaw), start, now_s, cfg)

        going = self._plan.gaze_goal_now(now_s) if self._plan is not None else start.position
        turn = self._running_turn(now_s)
        remaining = turn.angle_rad - float(turn.heading_at(now_s)[0]) if turn is not None else 0.0
        # The head ends at gaze goal − rest of the turn: clamp that into the envelope.
        head_final = self.head_limits.clamp(HeadPose(goal.pitch_rad, goal_yaw - remaining))
        target = np.array([head_final.pitch_rad, head_final.yaw_rad + remaining])
        step = target - going
        if float(np.max(np.abs(step))) < cfg.dead_zone_rad:
            self.last_reason = f"in the dead zone ({math.degrees(float(np.max(np.abs(step)))):.2f} deg < {cfg.dead_zone_deg:g} deg)"
            return None
        requested = step
        step, damped = self._guard(step, now_s, cfg)
        self._record_request(requested, now_s, cfg)  # held requests count too: an oscillating target stays held
        if float(np.max(np.abs(step))) < cfg.dead_zone_rad:
            self.last_reason = "oscillation guard: holding (repeated reversals)"
            LOGGER.debug(self.last_reason)
            return None
        return self._shift(start, going + step, now_s, cfg, damped=damped)

    def _request_config(self, duration_s: Optional[float], dead_zone_deg: Optional[float]) -> MotionConfig:
        """The configuration of one request: its own duration or dead zone, checked."""
        if duration_s is not None and not (math.isfinite(duration_s) and 0.0 < duration_s <= 5.0):
            raise ValueError(f"`duration_s` must be in (0, 5] s or None; got {duration_s!r}")
        if dead_zone_deg is not None and not (math.isfinite(dead_zone_deg) and 0.0 <= dead_zone_deg <= 20.0):
            raise ValueError(f"`dead_zone_deg` must be in [0, 20] degrees or None; got {dead_zone_deg!r}")
        return request_variant(self.config, duration_s, dead_zone_deg)

    def _shift(self, start: TrajectoryPoint, target: np.ndarray, now_s: float, cfg: MotionConfig, *,
               damped: bool) -> HeadTrajectory:
        """Plan the gaze from ``start`` to ``target`` (continuing a running base turn) and sample it."""
        base = self._running_turn(now_s)
        rate, acc = base.heading_at(now_s)[1:] if base is not None else (0.0, 0.0)
        gaze_vel = start.velocity + np.array([0.0, rate])
        gaze_acc = start.acceleration + np.array([0.0, acc])
        duration = shift_duration_s(start.position, target, config=cfg, limits=self.head_limits,
                                    start_vel=gaze_vel, start_acc=gaze_acc)
        gaze = MinJerkTrajectory.plan(start.position, gaze_vel, gaze_acc, target, duration, start_s=now_s)
        self._adopt(GazePlan(gaze, base, self.head_limits), gaze.end_s)
        self.last_reason = (
            f"shift to ({math.degrees(target[PITCH]):.1f}, {math.degrees(target[YAW]):.1f}) deg in {duration:.2f} s"
            + (" (damped by the oscillation guard)" if damped else "")
        )
        return sample_head_trajectory(self._plan, start_s=now_s, rate_hz=cfg.sample_rate_hz, limits=self.head_limits)

    def _stop_base(self, now_s: float) -> None:
        """Stop a base turn in progress (one stop is sent, see :meth:`base_command`) and forget it."""
        if self.base_active(now_s):
            self._last_turn_end_s = float(now_s)
            self._base_state = BaseState.STOP_OWED
        elif self._stream_owes_stop():
            self._base_state = BaseState.STOP_OWED  # the stream ended but its stop was not sent yet
        elif self._base_state is not BaseState.STOP_OWED:
            self._base_state = BaseState.IDLE
        self._base_plan = None

    def stop_base(self, now_s: float) -> None:
        """Stop the base now: one stop is sent (see :meth:`base_command`) whatever runs; a turn is forgotten."""
        self._check_time(now_s)
        if self.base_active(now_s):
            self._last_turn_end_s = float(now_s)
        self._base_plan = None
        self._base_state = BaseState.STOP_OWED

    def _running_turn(self, now_s: float) -> Optional[BaseTurnPlan]:
        return self._base_plan if self.base_active(now_s) else None

    def _start_turn(self, turn: BaseTurnPlan, now_s: float) -> None:
        self._base_plan = turn
        self._base_state = BaseState.PLANNED
        self._last_turn_end_s = turn.end_s
        self.turn_starts_s.append(float(now_s))

    def schedule(self, request: GazeRequest, now_s: float) -> Optional[HeadTrajectory]:
        """Execute a scheduled request as given (seeking's sweep): no dead zone, guard or realignment.

        ``request.base_turn_rad`` (clipped to one command's limit) starts a base turn now; the pose
        is relative to the base once the turn in force has ended. Returns the head goal, or
        ``None`` when the head's state is unknown; :attr:`arrival_s` says when the gaze arrives.
        """
        self._check_time(now_s)
        cfg = self._request_config(request.duration_s, None)
        goal = request.pose
        self._arrival_s = None
        if not (math.isfinite(goal.pitch_rad) and math.isfinite(goal.yaw_rad)):
            self.last_reason = f"rejected a non-finite goal {goal}"
            LOGGER.error(self.last_reason)
            return None
        start = self.state_at(now_s)
        if start is None:
            self.last_reason = "no joint state yet: the head's position is unknown"
            return None
        if request.base_turn_rad is not None:
            limit = self.base_limits.max_angle_per_command_rad
            angle = float(np.clip(request.base_turn_rad, -limit, limit))
            self._start_turn(BaseTurnPlan.within(now_s, angle, self.base_limits, cfg), now_s)
        self._adopt(*plan_scheduled_shift(
            start, self.head_limits.clamp(goal), self._running_turn(now_s), now_s,
            config=cfg, limits=self.head_limits, stabilise=request.stabilise))
        self.last_reason = (f"scheduled shift to ({math.degrees(goal.pitch_rad):.1f}, {math.degrees(goal.yaw_rad):.1f})"
                            f" deg, gaze arriving at {self._arrival_s:.2f} s")
        return sample_head_trajectory(self._plan, start_s=now_s, rate_hz=cfg.sample_rate_hz, limits=self.head_limits)

    def wants_realignment(self, goal_yaw_rad: float, now_s: float) -> bool:
        """True when a goal at this yaw (relative to the base now) would start a base turn now.

        The base turns for a goal beyond the realignment threshold or behind the robot (beyond
        90°), when realignment is enabled, no turn is running and the cooldown since the last
        turn's end has passed.
        """
        cfg = self.config
        yaw = abs(_wrap(goal_yaw_rad))
        far = yaw > cfg.realignment_threshold_rad or yaw > math.pi / 2
        return (cfg.realignment_enabled and far and not self.base_active(now_s)
                and now_s >= self._last_turn_end_s + cfg.realignment_cooldown_s)

    def _realign(self, goal: HeadPose, start: TrajectoryPoint, now_s: float, cfg: MotionConfig) -> HeadTrajectory:
        """Turn the base by the goal yaw while the gaze goes straight to the goal and stays there."""
        angle = float(np.clip(goal.yaw_rad, -self.base_limits.max_angle_per_command_rad,
                              self.base_limits.max_angle_per_command_rad))
        turn = BaseTurnPlan.within(now_s, angle, self.base_limits, cfg)
        final_head = self.head_limits.clamp(HeadPose(goal.pitch_rad, goal.yaw_rad - angle))
        target = np.array([final_head.pitch_rad, final_head.yaw_rad + angle])
        duration = shift_duration_s(start.position, target, config=cfg, limits=self.head_limits,
                                    start_vel=start.velocity, start_acc=start.acceleration)
        gaze = MinJerkTrajectory.plan(start.position, start.velocity, start.acceleration, target, duration, start_s=now_s)
        self._adopt(GazePlan(gaze, turn, self.head_limits), gaze.end_s)
        self._start_turn(turn, now_s)
        self._moves.clear()
        self.last_reason = (
            f"realignment: goal yaw {math.degrees(goal.yaw_rad):.1f} deg beyond {cfg.realignment_threshold_deg:g} deg; "
            f"base turns {math.degrees(angle):.1f} deg in {turn.duration_s:.2f} s while the head counter-rotates"
        )
        LOGGER.debug(self.last_reason)
        return sample_head_trajectory(self._plan, start_s=now_s, rate_hz=cfg.sample_rate_hz, limits=self.head_limits)

    def _maybe_resync(self, now_s: float) -> None:
        """Drop a finished plan when the measured head is elsewhere (moved by someone else, or stalled)."""
        plan, measured = self._plan, self._measured
        if plan is None or measured is None or now_s < plan.end_s or measured.stamp_s < plan.end_s:
            return
        final = plan.state(now_s)
        error = max(abs(measured.pitch_rad - final.pitch_rad), abs(measured.yaw_rad - final.yaw_rad))
        if error > math.radians(self.config.resync_tolerance_deg):
            LOGGER.info("the head is %.1f deg from the planned goal; planning from the measurement", math.degrees(error))
            self._follow_joints()

    # -- oscillation guard ---------------------------------------------------------------------
    def _reversals(self, joint: int, now_s: float) -> Tuple[int, int]:
        """(reversals in the window, last direction) for one joint."""
        window_start = now_s - self.config.oscillation_window_s
        signs = [move[1 + joint] for move in self._moves if move[0] >= window_start and move[1 + joint] != 0]
        last = next((move[1 + joint] for move in reversed(self._moves) if move[1 + joint] != 0), 0)
        return sum(1 for a, b in zip(signs, signs[1:]) if a != b), last

    def _guard(self, step: np.ndarray, now_s: float, cfg: MotionConfig) -> Tuple[np.ndarray, bool]:
        """Shorten a step that reverses a joint's direction once too often in the window."""
        step = step.copy()
        damped = False
        for joint in (PITCH, YAW):
            sign = _sign(step[joint], self._guard_step_rad(cfg))
            if sign == 0:
                continue
            reversals, last = self._reversals(joint, now_s)
            if last != 0 and sign != last and reversals >= cfg.oscillation_max_reversals:
                excess = reversals - cfg.oscillation_max_reversals + 1
                step[joint] *= cfg.oscillation_step_gain**excess
                damped = True
        return step, damped

    def _record_request(self, step: np.ndarray, now_s: float, cfg: MotionConfig) -> None:
        smallest = self._guard_step_rad(cfg)
        self._moves.append((float(now_s), _sign(step[PITCH], smallest), _sign(step[YAW], smallest)))

    @staticmethod
    def _guard_step_rad(cfg: MotionConfig) -> float:
        """The smallest step that counts as a direction for the oscillation guard."""
        return max(cfg.dead_zone_rad, math.radians(cfg.oscillation_min_step_deg))


def _sign(value: float, dead_zone_rad: float) -> int:
    """Direction of a step, 0 when it is too small to count as a move of that joint."""
    if abs(value) < max(dead_zone_rad, 1e-9):
        return 0
    return 1 if value > 0 else -1


class MotionView:
    """What a mode may know about the motion layer, read-only: the base turn and the planned gaze.

    Why: a mode that aims at a world point (location) re-expresses it in the frame the base will
    be in when the turn ends; it must not drive the planner itself (that is the controller's job).
    """

    def __init__(self, planner: GazeMotionPlanner) -> None:
        self._planner = planner

    def base_turn(self, now_s: float) -> Optional[BaseTurnPlan]:
        """The base turn running at ``now_s`` (planned by the motion layer), else ``None``."""
        return self._planner.base_plan if self._planner.base_active(now_s) else None

    def active(self, now_s: float) -> bool:
        """True while a head move or a base turn is under way (or a stop is still to be sent)."""
        return self._planner.active(now_s)

    def planned_end_s(self) -> Optional[float]:
        """When the planned head motion ends (``None`` when nothing is planned)."""
        return self._planner.planned_end_s()

    def base_busy(self, now_s: float) -> bool:
        """True while a base turn runs or its final stop is still to be sent."""
        return self._planner.base_busy(now_s)

    def arrival_s(self) -> Optional[float]:
        """When the gaze of the last planned shift reaches its goal (the report back to a mode)."""
        return self._planner.arrival_s

    def last_turn(self) -> Optional[BaseTurnPlan]:
        """The base turn in force or last planned (``None`` after a cancel)."""
        return self._planner.base_plan
