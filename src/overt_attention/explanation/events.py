"""Attention events as plain data: what the core decided or noticed, tick by tick, and why.

The kinds are the union of what Pepper's ALBasicAwareness and ALTracker and iCub's gaze controller
report: the mode changed, the target changed (with the winner's and the runner-up's scores), a
gaze shift started and ended, the target was lost, a base turn started and ended, seeking found
someone or gave up, an input went stale or came back.

:class:`EventTracker` derives them from what every tick already produces (the mode, its status,
the decision, whether a base turn runs, the ages of the inputs, and the mode's choice of target), so
no mode needs code of its own for them. It is deterministic and reads no clock: replaying the same
ticks gives the same events. The ROS shell publishes them on ``/overtAttention/events``.

Ordering guarantees (what a listener may rely on): every head goal is preceded by ``shift_started``
in the tick that sent it, and every ``shift_started`` is followed by exactly one ``shift_done``
(the goal reached its end time, or it was replaced or cancelled, said in the reason) before the
next ``shift_started``. ``base_turn_started`` and ``base_turn_done`` pair the same way.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass, field
from typing import Dict, List, Mapping, Optional, Tuple

import numpy as np

from ..perception.geometry import head_rotation
from ..types import Action, BaseRotation, HeadPose, HeadTrajectory, ModeName, ModeStatus

Vector3 = Tuple[float, float, float]
#: A velocity command slower than this counts as no base motion (rad/s).
BASE_STILL_RAD_S = 1e-3


class EventKind(str, enum.Enum):
    """What happened; the value is the wire string of ``AttentionEvent.kind``."""

    MODE_CHANGED = "mode_changed"
    TARGET_CHANGED = "target_changed"
    SHIFT_STARTED = "shift_started"
    SHIFT_DONE = "shift_done"
    TARGET_LOST = "target_lost"
    BASE_TURN_STARTED = "base_turn_started"
    BASE_TURN_DONE = "base_turn_done"
    SEEKING_RESULT = "seeking_result"
    INPUT_STALE = "input_stale"
    INPUT_BACK = "input_back"


@dataclass(frozen=True)
class AttentionEvent:
    """One event. ``direction_world`` is a unit vector in the world frame, or None without a target."""

    stamp_s: float
    kind: EventKind
    mode: ModeName
    target_id: str = ""
    direction_world: Optional[Vector3] = None
    score: float = math.nan
    runner_up_id: str = ""
    runner_up_score: float = math.nan
    reason: str = ""

    def describe(self) -> str:
        """One line for a terminal: kind, mode, target, scores, reason."""
        parts = [f"{self.stamp_s:.3f}", self.kind.value, f"[{self.mode.value}]"]
        if self.target_id:
            parts.append(f"target={self.target_id}")
        if math.isfinite(self.score):
            parts.append(f"score={self.score:.3f}")
        if self.runner_up_id:
            parts.append(f"runner_up={self.runner_up_id}({self.runner_up_score:.3f})")
        if self.reason:
            parts.append(f"- {self.reason}")
        return " ".join(parts)


@dataclass(frozen=True)
class ScoredTarget:
    """A candidate a mode scored: its id, its score and its direction in the world frame."""

    target_id: str
    score: float = math.nan
    direction_world: Optional[Vector3] = None
    distance_m: Optional[float] = None


@dataclass(frozen=True)
class TargetChoice:
    """What a mode chose this tick and what came second; ``winner`` None: the mode has no target.

    ``candidates`` are all the scored candidates, best first (for the verbose lines).
    """

    winner: Optional[ScoredTarget] = None
    runner_up: Optional[ScoredTarget] = None
    reason: str = ""
    candidates: Tuple[ScoredTarget, ...] = ()

    @classmethod
    def ranked(cls, candidates, reason: str = "") -> "TargetChoice":
        """The choice of the best-scored of ``candidates`` (NaN scores last)."""
        order = tuple(sorted(candidates, key=lambda c: -c.score if math.isfinite(c.score) else math.inf))
        return cls(order[0] if order else None, order[1] if len(order) > 1 else None, reason, order)


@dataclass(frozen=True)
class TickRecord:
    """What one tick produced, as the tracker needs it.

    ``input_ages_s`` maps an input name to the age of its latest message at ``now_s`` (None: never
    received); ``base_turning`` says whether the motion layer still turns the base after this tick.
    ``choice`` is the mode's target choice, or None when the mode reports none this tick (the
    previous target stands). ``heading_rad`` is the base heading the decision's head angles are
    relative to (a shift's direction in the world is its final pose turned by it).
    """

    now_s: float
    mode: ModeName
    status: ModeStatus
    decision: Action
    base_turning: bool = False
    input_ages_s: Mapping[str, Optional[float]] = field(default_factory=dict)
    choice: Optional[TargetChoice] = None
    heading_rad: float = 0.0


def gaze_direction_world(pose: HeadPose, heading_rad: float) -> Vector3:
    """Unit vector of the head's axis at ``pose`` in the world frame, the base heading ``heading_rad``."""
    in_base = head_rotation(pose) @ np.array([1.0, 0.0, 0.0])
    c, s = math.cos(heading_rad), math.sin(heading_rad)
    x, y, z = in_base
    return (float(c * x - s * y), float(s * x + c * y), float(z))


def _base_moves(command: Optional[BaseRotation]) -> Optional[bool]:
    """True for a command that turns the base, False for a stop, None for no command."""
    if command is None:
        return None
    if command.stop:
        return False
    if command.angle_rad is not None:
        return abs(command.angle_rad) > 0.0
    return command.angular_vel_rad_s is not None and abs(command.angular_vel_rad_s) > BASE_STILL_RAD_S


class EventTracker:
    """Turns the ticks' records into events (see the module docstring for the guarantees).

    ``stale_after_s`` maps an input name to the age beyond which it counts as stale; inputs not
    listed are not watched. An input never received is not reported stale (the node's heartbeat
    reports inputs that never came).
    """

    def __init__(self, stale_after_s: Optional[Mapping[str, float]] = None) -> None:
        self._stale_after_s = dict(stale_after_s or {})
        self._mode: Optional[ModeName] = None
        self._status: Optional[ModeStatus] = None
        self._shift: Optional[HeadTrajectory] = None
        self._shift_target: Optional[ScoredTarget] = None
        self._base_turning = False
        self._target: Optional[ScoredTarget] = None
        self._stale: Dict[str, bool] = {}

    def observe(self, tick: TickRecord) -> List[AttentionEvent]:
        """The events of one tick, in the order they happened."""
        events: List[AttentionEvent] = []
        self._inputs(tick, events)
        self._mode_change(tick, events)
        self._target_change(tick, events)
        self._head(tick, events)
        self._base(tick, events)
        self._seeking(tick, events)
        return events

    # -- the parts of a tick ---------------------------------------------------------------------
    def _event(self, tick: TickRecord, kind: EventKind, target: Optional[ScoredTarget] = None,
               reason: str = "", runner_up: Optional[ScoredTarget] = None) -> AttentionEvent:
        return AttentionEvent(
            stamp_s=tick.now_s, kind=kind, mode=tick.mode,
            target_id=target.target_id if target else "",
            direction_world=target.direction_world if target else None,
            score=target.score if target else math.nan,
            runner_up_id=runner_up.target_id if runner_up else "",
            runner_up_score=runner_up.score if runner_up else math.nan,
            reason=reason,
        )

    def _inputs(self, tick: TickRecord, events: List[AttentionEvent]) -> None:
        for name, limit_s in self._stale_after_s.items():
            age_s = tick.input_ages_s.get(name)
            if age_s is None:
                continue
            stale = age_s > limit_s
            was = self._stale.get(name, False)
            self._stale[name] = stale
            if stale and not was:
                events.append(self._event(tick, EventKind.INPUT_STALE,
                                          reason=f"{name}: no message for {age_s:.2f} s (limit {limit_s:.2f} s)"))
            elif was and not stale:
                events.append(self._event(tick, EventKind.INPUT_BACK, reason=f"{name}: messages again"))

    def _mode_change(self, tick: TickRecord, events: List[AttentionEvent]) -> None:
        if tick.mode is self._mode:
            return
        previous = self._mode.value if self._mode else "none"
        self._mode, self._status = tick.mode, None
        self._target = None
        events.append(self._event(tick, EventKind.MODE_CHANGED, reason=f"from {previous}"))

    def _target_change(self, tick: TickRecord, events: List[AttentionEvent]) -> None:
        choice = tick.choice
        if choice is None:
            return
        winner = choice.winner
        if winner is None:
            if self._target is not None:
                reason = choice.reason or tick.decision.reason or "no target"
                events.append(self._event(tick, EventKind.TARGET_LOST, self._target, reason))
            self._target = None
            return
        if self._target is None or winner.target_id != self._target.target_id:
            reason = choice.reason or tick.decision.reason
            events.append(self._event(tick, EventKind.TARGET_CHANGED, winner, reason, choice.runner_up))
        self._target = winner

    def _head(self, tick: TickRecord, events: List[AttentionEvent]) -> None:
        decision = tick.decision
        if self._shift is not None:
            end_s = self._shift.start_s + self._shift.duration_s
            if decision.head is not None:
                self._end_shift(tick, events, "replaced by a new goal")
            elif decision.cancel_head:
                self._end_shift(tick, events, "cancelled")
            elif tick.now_s >= end_s:
                self._end_shift(tick, events, "reached")
        if decision.head is not None:
            goal = decision.head
            final = goal.final
            aim = ScoredTarget(self._target.target_id if self._target else "",
                               self._target.score if self._target else math.nan,
                               gaze_direction_world(final, tick.heading_rad))
            self._shift, self._shift_target = goal, aim
            reason = (f"to pitch {math.degrees(final.pitch_rad):.1f} deg, yaw {math.degrees(final.yaw_rad):.1f} deg "
                      f"in {goal.duration_s:.2f} s")
            events.append(self._event(tick, EventKind.SHIFT_STARTED, aim, reason))

    def _end_shift(self, tick: TickRecord, events: List[AttentionEvent], how: str) -> None:
        events.append(self._event(tick, EventKind.SHIFT_DONE, self._shift_target, how))
        self._shift, self._shift_target = None, None

    def _base(self, tick: TickRecord, events: List[AttentionEvent]) -> None:
        moves = _base_moves(tick.decision.base)
        turning = tick.base_turning if moves is None else moves
        if turning and not self._base_turning:
            command = tick.decision.base
            what = ""
            if command is not None and command.angle_rad is not None:
                what = f"by {math.degrees(command.angle_rad):.1f} deg"
            elif command is not None and command.angular_vel_rad_s is not None:
                what = f"at {math.degrees(command.angular_vel_rad_s):.1f} deg/s"
            events.append(self._event(tick, EventKind.BASE_TURN_STARTED, self._target, what))
        elif self._base_turning and not turning:
            events.append(self._event(tick, EventKind.BASE_TURN_DONE, self._target,
                                      "stopped" if moves is False else "done"))
        self._base_turning = turning

    def _seeking(self, tick: TickRecord, events: List[AttentionEvent]) -> None:
        status = tick.status
        if tick.mode is ModeName.SEEKING and status is not self._status and status in (ModeStatus.SUCCESS,
                                                                                       ModeStatus.FAILURE):
            reason = "found a person with mutual gaze" if status is ModeStatus.SUCCESS else "covered the circle, nobody found"
            events.append(self._event(tick, EventKind.SEEKING_RESULT, self._target, f"{status.value}: {reason}"))
        self._status = status

    def close(self, now_s: float, mode: ModeName) -> List[AttentionEvent]:
        """The events that end what is still open (a shift, a base turn), e.g. when the node stops."""
        tick = TickRecord(now_s=now_s, mode=mode, status=self._status or ModeStatus.IDLE, decision=Action(ModeStatus.IDLE))
        events: List[AttentionEvent] = []
        if self._shift is not None:
            self._end_shift(tick, events, "stopped")
        if self._base_turning:
            events.append(self._event(tick, EventKind.BASE_TURN_DONE, self._target, "stopped"))
            self._base_turning = False
        return events
