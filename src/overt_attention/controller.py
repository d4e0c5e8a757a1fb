"""The attention controller: the mode table, mode switching, and the safety gate on every command.

Mode switching lives here and nowhere else. ``set_mode`` answers at once; the new mode takes
effect on the next ``step``, which also pre-empts the running head goal. Every head goal and base
command a mode decides passes through :class:`~overt_attention.safety.SafetyEnvelope` here before
it reaches the shell.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass, replace
from typing import Callable, Dict, Optional, Tuple, Type

import numpy as np

from .config import Config
from .geometry import CAMERAS
from .modes.base import Mode, ModeContext, ModeRequest
from .modes.registry import MODE_TABLE
from .pose_history import PoseHistory
from .safety import SafetyEnvelope
from .types import (
    Decision,
    HeadPose,
    HeadTrajectory,
    JointStateSample,
    ModeName,
    ModeStatus,
    Percepts,
    TrajectoryPoint,
)

LOGGER = logging.getLogger(__name__)

#: Names the service accepts for each mode (the design document says "seek").
ALIASES: Dict[str, ModeName] = {"seek": ModeName.SEEKING}

#: Duration of a centring or location move when no motion planner is supplied.
DEFAULT_MOVE_DURATION_S = 1.0
#: Sample period of planned head trajectories (50 points a second).
TRAJECTORY_SAMPLE_PERIOD_S = 0.02


def validate_mode_table(table: Dict[ModeName, Type[Mode]]) -> None:
    """Check the table once at start-up: every entry's class must declare the mode it serves."""
    problems = [
        f"mode table entry {name.value!r} maps to {cls.__name__}, which serves {getattr(cls, 'name', None)!r}"
        for name, cls in table.items()
        if getattr(cls, "name", None) is not name
    ]
    if ModeName.DISABLED not in table:
        problems.append("the mode table needs 'disabled': it is the start and safe mode")
    if problems:
        raise ValueError("invalid mode table: " + "; ".join(problems))


@dataclass(frozen=True)
class SetModeResult:
    """The answer to a ``set_mode`` request."""

    success: bool
    message: str


def min_jerk_move(goal: HeadPose, now_s: float, joints: Optional[JointStateSample],
                  duration_s: float = DEFAULT_MOVE_DURATION_S) -> HeadTrajectory:
    """A rest-to-rest minimum-jerk head move from the measured joints to ``goal``.

    Without a joint measurement the goal is a single point reached in ``duration_s`` (the joint
    controller interpolates from wherever the head is).
    """
    if joints is None:
        return HeadTrajectory(now_s, (TrajectoryPoint(duration_s, goal.pitch_rad, goal.yaw_rad),))
    start = np.array([joints.pitch_rad, joints.yaw_rad])
    delta = np.array([goal.pitch_rad, goal.yaw_rad]) - start
    count = max(2, int(math.ceil(duration_s / TRAJECTORY_SAMPLE_PERIOD_S)) + 1)
    points = []
    for t in np.linspace(0.0, duration_s, count):
        tau = t / duration_s
        position = start + delta * (10 * tau**3 - 15 * tau**4 + 6 * tau**5)
        velocity = delta / duration_s * (30 * tau**2 - 60 * tau**3 + 30 * tau**4)
        acceleration = delta / duration_s**2 * (60 * tau - 180 * tau**2 + 120 * tau**3)
        points.append(
            TrajectoryPoint(
                time_from_start_s=float(t),
                pitch_rad=float(position[0]),
                yaw_rad=float(position[1]),
                pitch_vel_rad_s=float(velocity[0]),
                yaw_vel_rad_s=float(velocity[1]),
                pitch_acc_rad_s2=float(acceleration[0]),
                yaw_acc_rad_s2=float(acceleration[1]),
            )
        )
    return HeadTrajectory(now_s, tuple(points))


class AttentionController:
    """Owns the active mode; turns percepts into safe decisions, one tick at a time."""

    def __init__(
        self,
        config: Config,
        *,
        envelope: Optional[SafetyEnvelope] = None,
        plan_move: Optional[Callable[[HeadPose, float, Optional[JointStateSample]], HeadTrajectory]] = None,
        mode_table: Optional[Dict[ModeName, Type[Mode]]] = None,
    ) -> None:
        self.mode_table = dict(mode_table or MODE_TABLE)
        validate_mode_table(self.mode_table)
        self.envelope = envelope or SafetyEnvelope()
        self.context = ModeContext(
            config=config,
            camera=CAMERAS[config.camera],
            envelope=self.envelope,
            plan_move=plan_move or min_jerk_move,
            history=PoseHistory(),
        )
        self._modes: Dict[ModeName, Mode] = {name: cls(self.context) for name, cls in self.mode_table.items()}
        self._pending: Optional[ModeRequest] = ModeRequest(ModeName.DISABLED)
        self._active: Mode = self._modes[ModeName.DISABLED]
        self._last_now_s: Optional[float] = None
        self._status: ModeStatus = ModeStatus.IDLE
        self.last_reason = ""

    # -- requests ------------------------------------------------------------------------------
    @property
    def mode(self) -> ModeName:
        """The mode in force (a pending request counts: it is what the status reports)."""
        return self._pending.mode if self._pending else self._active.name

    @property
    def status(self) -> ModeStatus:
        """The status to publish; a request not yet ticked reports its mode's initial status."""
        if self._pending is not None:
            return self._modes[self._pending.mode].initial_status
        return self._status

    @property
    def active_mode(self) -> Mode:
        return self._active

    def valid_states(self) -> Tuple[str, ...]:
        return tuple(sorted(name.value for name in self.mode_table))

    def set_mode(self, state: str, location_m: Tuple[float, float, float] = (0.0, 0.0, 0.0)) -> SetModeResult:
        """Accept or refuse a mode request; never waits. A refused request leaves the mode unchanged."""
        name = ALIASES.get(state)
        if name is None:
            try:
                name = ModeName(state)
            except ValueError:
                name = None
        if name is None or name not in self.mode_table:
            known = ", ".join(self.valid_states())
            if name is None:
                message = f"unknown mode {state!r}; expected one of: {known}"
            else:
                message = f"mode {state!r} is not available in this version; available: {known}"
            return SetModeResult(False, message)
        if name is ModeName.LOCATION:
            if len(location_m) != 3 or not all(math.isfinite(float(v)) for v in location_m):
                return SetModeResult(False, f"location must be three finite numbers in metres; got {tuple(location_m)}")
        self._pending = ModeRequest(name, tuple(float(v) for v in location_m))  # type: ignore[arg-type]
        where = f" at ({location_m[0]:.2f}, {location_m[1]:.2f}, {location_m[2]:.2f}) m" if name is ModeName.LOCATION else ""
        return SetModeResult(True, f"mode set to {name.value}{where}")

    # -- the tick ------------------------------------------------------------------------------
    def step(self, percepts: Percepts, now_s: float) -> Decision:
        """Run one control tick: switch modes if requested, step the active mode, make it safe."""
        if self._last_now_s is not None and now_s < self._last_now_s:
            LOGGER.warning("time went backwards (%.3f s -> %.3f s); restarting the active mode", self._last_now_s, now_s)
            if self._pending is None:
                self._pending = ModeRequest(self._active.name)
        self._last_now_s = now_s
        if percepts.joints is not None:
            self.context.history.add_joints(percepts.joints)
        if percepts.pose is not None:
            self.context.history.add_pose(percepts.pose)
        switched = False
        if self._pending is not None:
            request, self._pending = self._pending, None
            if request.mode is not self._active.name:
                self._active.exit(now_s)
            self._active = self._modes[request.mode]
            self._active.enter(now_s, request)
            switched = True
        decision = self._active.step(percepts, now_s)
        if switched and decision.head is None:
            decision = replace(decision, cancel_head=True)
        decision = self._make_safe(decision)
        self._status = decision.status
        if decision.reason:
            self.last_reason = decision.reason
        return decision

    def _make_safe(self, decision: Decision) -> Decision:
        head = decision.head
        cancel = decision.cancel_head
        if head is not None:
            safe = self.envelope.enforce_head(head)
            if safe is None:
                LOGGER.error("the %s mode produced an unsafe head goal; it was not sent", self._active.name.value)
                cancel = True
            head = safe
        base = self.envelope.enforce_base(decision.base) if decision.base is not None else None
        return replace(decision, head=head, cancel_head=cancel, base=base)

    @property
    def idle(self) -> bool:
        """True when nothing will happen until a request or an input changes."""
        return self._pending is None and self._active.idle
