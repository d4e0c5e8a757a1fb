"""Seeking mode: look all around the robot for a person near it who looks back, and say so truthfully.

Why it looks the way it does: the original visited a fixed yaw list with a 1 s move and a 3 s
sleep per yaw, turned the base open loop with a 4 s sleep, sampled the face stream once per step
and needed at least 84 s to report failure; a late face could turn its failure into a success
(``original-node.md`` §3.8, D6, D7, H3). Here the head visits the yaw list with minimum-jerk
shifts and rests on each yaw for ``seekFixation``; the base turn after a sweep overlaps the next
sweep (the head counter-rotates, so the gaze rests still in the world while the base turns);
every face message is examined; success needs mutual gaze within ``engagementRadius`` held for
``seekConfirmation``; a reported failure is final.

The search is planned here, head and base together, and sent as explicit head goals and base
commands (the motion layer's own realignment must not add turns). After success the mode follows
the person with ordinary gaze requests.
"""

from __future__ import annotations

import enum
import logging
import math
from collections import deque
from dataclasses import dataclass
from typing import Deque, Dict, Optional, Tuple

import numpy as np

from ..geometry import wrap_angle_rad
from ..motion import (
    PITCH,
    YAW,
    BaseTurnPlan,
    MinJerkTrajectory,
    clamp_head_states,
    motion_config_from,
    sample_head_trajectory,
    shift_duration_s,
)
from ..targets import face_camera_model, face_target, is_engaged_visitor
from ..types import (
    BaseRotation,
    Decision,
    Face,
    FaceFrame,
    GazeRequest,
    HeadPose,
    HeadTrajectory,
    ModeName,
    ModeStatus,
    Percepts,
)
from .base import CENTRE_POSE, Mode, ModeContext, ModeRequest

LOGGER = logging.getLogger(__name__)

#: How many of the latest planned shifts the mode keeps in :attr:`SeekingMode.visits` (bounded memory).
VISITS_KEPT = 256

#: Heading error at which a base turn counts as done.
TURN_DONE_TOLERANCE_RAD = math.radians(3.0)
#: Extra time allowed beyond a planned turn before the mode goes on anyway.
TURN_TIMEOUT_MARGIN_S = 2.0
#: Two qualifying sightings of one face further apart than this start a new confirmation run
#: (the face node publishes nothing when it sees no face, so a gap means the face was lost).
CONFIRMATION_GAP_S = 0.5
#: Margin kept from the head's yaw limits when the head counter-rotates during a base turn.
YAW_MARGIN_RAD = math.radians(2.0)
#: Sample period of the head-range check of a planned motion.
CHECK_PERIOD_S = 0.02


class SeekState(str, enum.Enum):
    """The states of :class:`SeekingMode` (the value is the name used in logs and tests)."""

    START = "start"
    """Waiting for the first joint state; then the first shift is planned."""
    SWEEP = "sweep"
    """Visiting the yaw list, fixating each yaw; a base turn between sweeps."""
    RETURN = "return"
    """The last turn back to the start heading, the head centring."""
    FOUND = "found"
    """SUCCESS: following the person found."""
    FAILED = "failed"
    """FAILURE, final until the next request."""


@dataclass(frozen=True)
class SeekSettings:
    """The seeking keys, parsed once (radians, seconds, metres)."""

    yaws_rad: Tuple[float, ...]
    pitch_rad: float
    fixation_s: float
    rotation_rad: float
    rotations: int
    confirmation_s: float
    timeout_s: Optional[float]
    engagement_radius_m: float
    base_interface: str

    @classmethod
    def from_config(cls, config) -> "SeekSettings":
        timeout = float(config.value("seekTimeout"))
        return cls(
            yaws_rad=tuple(math.radians(v) for v in config.value("seekYawAngles")),
            pitch_rad=math.radians(float(config.value("seekPitch"))),
            fixation_s=float(config.value("seekFixation")),
            rotation_rad=math.radians(float(config.value("seekRotation"))),
            rotations=int(config.value("seekRotations")),
            confirmation_s=float(config.value("seekConfirmation")),
            timeout_s=timeout if timeout > 0.0 else None,
            engagement_radius_m=float(config.value("engagementRadius")),
            base_interface=config.base_interface,
        )


class _HeadMotion:
    """A gaze quintic in the frame of the base at its start, minus the base's turn since then.

    head(t) = gaze(t) − [0, φ(t) − φ(t0)]: while ``turn`` runs the gaze follows the quintic in the
    world and then rests there (the head counter-rotates); without a turn it is the head itself.
    """

    def __init__(self, gaze: MinJerkTrajectory, turn: Optional[BaseTurnPlan]) -> None:
        self.gaze = gaze
        self.turn = turn
        self.start_s = gaze.start_s
        self._phi0 = turn.heading_at(gaze.start_s)[0] if turn is not None else 0.0
        self.end_s = max(gaze.end_s, turn.end_s) if turn is not None else gaze.end_s

    def at(self, t_s):
        t = np.atleast_1d(np.asarray(t_s, dtype=float))
        q, qd, qdd = (np.array(x, dtype=float) for x in self.gaze.at(t))
        if self.turn is not None:
            phi, phid, phidd = self.turn.heading_at(t)
            q[:, YAW] -= np.asarray(phi) - self._phi0
            qd[:, YAW] -= phid
            qdd[:, YAW] -= phidd
        return q, qd, qdd

    def state(self, t_s: float) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
        q, qd, qdd = self.at(t_s)
        return q[0], qd[0], qdd[0]


class SeekingMode(Mode):
    """Searches the circle for mutual gaze; reports WORKING, then SUCCESS or FAILURE once.

    States:

    * ``start`` — waiting for the first joint state; then the first shift is planned.
    * ``sweep`` — the gaze travels to the current yaw of the list, then fixates it for
      ``seekFixation`` (longer while a face is being confirmed). After the last yaw of a sweep the
      base turns by ``seekRotation`` and the next sweep begins at once, overlapping the turn.
    * ``return`` — after the last sweep, the last turn brings the base back to the start heading
      while the head centres; when it is done the mode reports FAILURE.
    * ``found`` — SUCCESS: the head centres on the person and follows them.
    * ``failed`` — FAILURE (schedule done or ``seekTimeout``); final until the next request.
    """

    reads_faces = True

    name = ModeName.SEEKING
    initial_status = ModeStatus.WORKING
    #: Following the person found: a confirmed face at conversational distance is a steady target,
    #: so the head centres on it more precisely than the motion layer's default 2 degrees.
    gaze_dead_zone_deg = 1.0

    def __init__(self, context: ModeContext) -> None:
        super().__init__(context)
        self.settings = SeekSettings.from_config(context.config)
        self.motion_config = motion_config_from(context.config)
        self._state = SeekState.START
        self._start_s = 0.0
        self._start_heading_rad: Optional[float] = None
        self._sweep = 0
        self._index = 0
        self._arrive_s = math.inf
        self._motion: Optional[_HeadMotion] = None
        self._turn: Optional[BaseTurnPlan] = None
        self._turn_goal_rad: Optional[float] = None
        self.turns_started = 0
        """How many base turns this search has started."""
        self._streaming = False
        self._stop_pending = False
        self._last_face_stamp_s: Optional[float] = None
        self._runs: Dict[str, Tuple[float, float]] = {}
        self._found_label: Optional[str] = None
        self.visits: Deque[Tuple[float, int, int, float]] = deque(maxlen=VISITS_KEPT)
        """(time, sweep, yaw index, head yaw goal) of every shift planned (for tests and the log)."""
        self.arrivals: Deque[float] = deque(maxlen=VISITS_KEPT)
        """When the gaze of each shift in :attr:`visits` arrives (its fixation starts)."""
        self.result_s: Optional[float] = None
        """When SUCCESS or FAILURE was decided."""

    # -- lifecycle -----------------------------------------------------------------------------
    def enter(self, now_s: float, request: ModeRequest) -> None:
        # Seeking requested again during a turn (no exit in between): stop that turn first.
        stop = self._stop_pending or self._turn_running(now_s)
        self.__init__(self.context)
        self._start_s = now_s
        self._stop_pending = stop

    def exit(self, now_s: float) -> Optional[BaseRotation]:
        """Pre-empted: forget the search; a stop when a turn of ours may still be moving the base."""
        moving = self._stop_pending or self._turn_running(now_s)
        self._stop_pending = False
        self._streaming = False
        self._turn = None
        self._motion = None
        if moving:
            LOGGER.info("seeking: pre-empted during a base turn; stopping the base")
            return BaseRotation(stop=True)
        return None

    @property
    def idle(self) -> bool:
        return self._state is SeekState.FAILED and not self._stop_pending and not self._streaming

    @property
    def state(self) -> "SeekState":
        return self._state

    def _take_pending_stop(self) -> Optional[BaseRotation]:
        """The stop owed after a re-entry during a turn, once; else None."""
        if self._stop_pending:
            self._stop_pending = False
            return BaseRotation(stop=True)
        return None

    def _turn_running(self, now_s: float) -> bool:
        return self._turn is not None and (now_s < self._turn.end_s or self._streaming)

    # -- the tick ------------------------------------------------------------------------------
    def step(self, percepts: Percepts, now_s: float) -> Decision:
        if self._state is SeekState.FAILED:
            return self._with_base(Decision(ModeStatus.FAILURE), now_s)
        if self._state is SeekState.FOUND:
            return self._follow(percepts, now_s)
        if self._start_heading_rad is None and percepts.pose is not None:
            self._start_heading_rad = percepts.pose.theta_rad
        if self._examine_faces(percepts, now_s):
            return self._succeed(percepts, now_s)
        if self.settings.timeout_s is not None and now_s - self._start_s >= self.settings.timeout_s:
            return self._fail(now_s, f"seeking: no mutual gaze within seekTimeout {self.settings.timeout_s:g} s", percepts)
        if self._state is SeekState.START:
            if percepts.joints is None:
                self.waiting_for = ("JointStates",)
                return self._with_base(Decision(ModeStatus.WORKING, reason="seeking: waiting for the head's joint state"),
                                       now_s)
            self.waiting_for = ()
            self._motion = None
            self._state = SeekState.SWEEP
            head = self._plan_shift(self._target_pose(0), now_s, percepts)
            return self._with_base(Decision(ModeStatus.WORKING, head=head, reason=self._visit_reason()), now_s)
        if self._state is SeekState.RETURN:
            return self._returning(percepts, now_s)
        return self._sweeping(percepts, now_s)

    def _sweeping(self, percepts: Percepts, now_s: float) -> Decision:
        if now_s < self._arrive_s + self.settings.fixation_s or self._confirming(now_s):
            return self._with_base(Decision(ModeStatus.WORKING), now_s)
        if self._index + 1 < len(self.settings.yaws_rad):
            self._index += 1
            head = self._plan_shift(self._target_pose(self._index), now_s, percepts)
            return self._with_base(Decision(ModeStatus.WORKING, head=head, reason=self._visit_reason()), now_s)
        # The sweep is done: turn to the next heading (or back to the start after the last one).
        last_sweep = self._sweep + 1 >= max(self.settings.rotations, 1)
        if self.settings.rotations > 0 and self._turn_running(now_s):
            return self._with_base(Decision(ModeStatus.WORKING), now_s)  # a turn is still under way
        if last_sweep:
            return self._begin_return(percepts, now_s)
        base = self._begin_turn(self._sweep + 1, percepts, now_s)
        self._sweep += 1
        self._index = 0
        head = self._plan_shift(self._target_pose(0), now_s, percepts)
        decision = Decision(ModeStatus.WORKING, head=head, base=base,
                            reason=f"seeking: turning the base by {math.degrees(self._turn.angle_rad):.1f} deg; "
                                   + self._visit_reason())
        return self._with_base(decision, now_s)

    def _begin_return(self, percepts: Percepts, now_s: float) -> Decision:
        if self.settings.rotations == 0:
            return self._fail(now_s, "seeking: the sweep found no mutual gaze (no base turns configured)", percepts)
        base = self._begin_turn(0, percepts, now_s)
        self._state = SeekState.RETURN
        self._motion = None
        head = self._plan_shift(CENTRE_POSE, now_s, percepts, stabilise=False)
        decision = Decision(ModeStatus.WORKING, head=head, base=base,
                            reason=f"seeking: last turn ({math.degrees(self._turn.angle_rad):.1f} deg) back to the "
                                   "start heading, head centring")
        return self._with_base(decision, now_s)

    def _returning(self, percepts: Percepts, now_s: float) -> Decision:
        if not self._turn_finished(percepts, now_s):
            return self._with_base(Decision(ModeStatus.WORKING), now_s)
        return self._fail(now_s, "seeking: the full circle without mutual gaze; back at the start heading", percepts,
                          returned=True)

    # -- the schedule --------------------------------------------------------------------------
    def _target_pose(self, index: int) -> HeadPose:
        pose = HeadPose(self.settings.pitch_rad, self.settings.yaws_rad[index])
        return self.context.envelope.head.clamp(pose)

    def _visit_reason(self) -> str:
        return (f"seeking: sweep {self._sweep + 1}, yaw {math.degrees(self.settings.yaws_rad[self._index]):.0f} deg "
                f"({self._index + 1}/{len(self.settings.yaws_rad)})")

    def _begin_turn(self, sweep: int, percepts: Percepts, now_s: float) -> BaseRotation:
        """Start the base turn to the heading of ``sweep`` (0: the start heading) from the measured heading."""
        # Without a pose, the nominal turn: seekRotation, or back by what the sweeps turned.
        nominal = self.settings.rotation_rad if sweep else wrap_angle_rad(-self.settings.rotation_rad * self._sweep)
        self._turn_goal_rad = None
        angle = nominal
        if self._start_heading_rad is not None and percepts.pose is not None:
            self._turn_goal_rad = wrap_angle_rad(self._start_heading_rad + sweep * self.settings.rotation_rad)
            angle = wrap_angle_rad(self._turn_goal_rad - percepts.pose.theta_rad)
        limit = self.context.envelope.base.max_angle_per_command_rad
        angle = float(np.clip(angle, -limit, limit))
        self._turn = BaseTurnPlan.within(now_s, angle, self.context.envelope.base, self.motion_config)
        self.turns_started += 1
        if self.settings.base_interface == "moveto":
            return self._turn.displacement_command()
        self._streaming = True
        return self._turn.velocity_command(now_s, lookahead_s=self.motion_config.base_command_lookahead_s)

    def _turn_finished(self, percepts: Percepts, now_s: float) -> bool:
        turn = self._turn
        if turn is None:
            return True
        if now_s < turn.end_s or self._streaming:
            return False
        if now_s >= turn.end_s + TURN_TIMEOUT_MARGIN_S or self._turn_goal_rad is None or percepts.pose is None:
            return True
        return abs(wrap_angle_rad(self._turn_goal_rad - percepts.pose.theta_rad)) < TURN_DONE_TOLERANCE_RAD

    def _with_base(self, decision: Decision, now_s: float) -> Decision:
        """Add this tick's base command: a pending stop, the velocity stream of a turn, its final stop."""
        if decision.base is not None:
            return decision
        command = self._take_pending_stop()
        if command is None and self._streaming and self._turn is not None:
            if now_s < self._turn.end_s:
                command = self._turn.velocity_command(now_s, lookahead_s=self.motion_config.base_command_lookahead_s)
            else:
                command = BaseRotation(stop=True)
                self._streaming = False
        if command is None:
            return decision
        return Decision(decision.status, gaze=decision.gaze, head=decision.head, cancel_head=decision.cancel_head,
                        base=command, reason=decision.reason)

    # -- head motion ---------------------------------------------------------------------------
    def _head_state(self, now_s: float, percepts: Percepts) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
        if self._motion is not None:
            return self._motion.state(now_s)
        joints = percepts.joints
        if joints is None:
            return np.array([CENTRE_POSE.pitch_rad, CENTRE_POSE.yaw_rad]), np.zeros(2), np.zeros(2)
        return np.array([joints.pitch_rad, joints.yaw_rad]), np.zeros(2), np.zeros(2)

    def _plan_shift(self, goal: HeadPose, now_s: float, percepts: Percepts, *, stabilise: bool = True) -> HeadTrajectory:
        """Plan the head to ``goal`` (relative to the base once any turn has ended); set the arrival time.

        While a turn runs, the gaze goes to the goal's direction in the world and rests there, the
        head counter-rotating, so the fixation starts before the turn ends; if that would take the
        head out of its range (or ``stabilise`` is off) the head moves with the base and the
        fixation starts when the turn has ended.
        """
        q, qd, qdd = self._head_state(now_s, percepts)
        turn = self._turn if self._turn is not None and now_s < self._turn.end_s else None
        cfg = self.motion_config
        limits = self.context.envelope.head
        if turn is not None and stabilise:
            phi, rate, acc = turn.heading_at(now_s)
            remaining = turn.angle_rad - phi
            gaze_goal = np.array([goal.pitch_rad, goal.yaw_rad + remaining])
            gaze_vel = qd + np.array([0.0, rate])
            gaze_acc = qdd + np.array([0.0, acc])
            duration = shift_duration_s(q, gaze_goal, config=cfg, limits=limits, start_vel=gaze_vel, start_acc=gaze_acc)
            gaze = MinJerkTrajectory.plan(q, gaze_vel, gaze_acc, gaze_goal, duration, start_s=now_s)
            motion = _HeadMotion(gaze, turn)
            if self._inside_range(motion, now_s):
                self._adopt(motion, goal, now_s, arrive_s=gaze.end_s)
                return sample_head_trajectory(motion, start_s=now_s, rate_hz=cfg.sample_rate_hz, limits=limits)
            LOGGER.debug("seeking: a stabilised shift would leave the head's range; moving with the base instead")
        target = np.array([goal.pitch_rad, goal.yaw_rad])
        duration = shift_duration_s(q, target, config=cfg, limits=limits, start_vel=qd, start_acc=qdd)
        gaze = MinJerkTrajectory.plan(q, qd, qdd, target, duration, start_s=now_s)
        motion = _HeadMotion(gaze, None)
        arrive = max(gaze.end_s, turn.end_s) if turn is not None else gaze.end_s
        self._adopt(motion, goal, now_s, arrive_s=arrive)
        return sample_head_trajectory(motion, start_s=now_s, rate_hz=cfg.sample_rate_hz, limits=limits)

    def _adopt(self, motion: _HeadMotion, goal: HeadPose, now_s: float, *, arrive_s: float) -> None:
        self._motion = motion
        self._arrive_s = arrive_s
        self.visits.append((now_s, self._sweep, self._index, goal.yaw_rad))
        self.arrivals.append(arrive_s)

    def _inside_range(self, motion: _HeadMotion, now_s: float) -> bool:
        count = max(2, int(math.ceil((motion.end_s - now_s) / CHECK_PERIOD_S)) + 1)
        q, _, _ = motion.at(np.linspace(now_s, motion.end_s, count))
        limits = self.context.envelope.head
        if np.any(q[:, YAW] > limits.yaw_max_rad - YAW_MARGIN_RAD) or np.any(q[:, YAW] < limits.yaw_min_rad + YAW_MARGIN_RAD):
            return False
        clamped, _, _ = clamp_head_states(q, np.zeros_like(q), np.zeros_like(q), limits)
        return bool(np.allclose(clamped[:, PITCH], q[:, PITCH]))

    # -- faces ---------------------------------------------------------------------------------
    def _qualifies(self, face: Face, percepts: Percepts) -> bool:
        return is_engaged_visitor(face, face_camera_model(self.context, percepts), self.settings.engagement_radius_m)

    def _examine_faces(self, percepts: Percepts, now_s: float) -> bool:
        """Examine the face message if it is new; True when one face's mutual gaze is confirmed."""
        frame = percepts.faces
        if frame is None or frame.stamp_s == self._last_face_stamp_s:
            return False
        self._last_face_stamp_s = frame.stamp_s
        qualifying = {face.label for face in frame.faces if self._qualifies(face, percepts)}
        runs: Dict[str, Tuple[float, float]] = {}
        for label in qualifying:
            first, last = self._runs.get(label, (frame.stamp_s, frame.stamp_s))
            if frame.stamp_s - last > CONFIRMATION_GAP_S or frame.stamp_s < last:
                first = frame.stamp_s
            runs[label] = (first, frame.stamp_s)
        self._runs = runs
        confirmed = [label for label, (first, last) in runs.items() if last - first >= self.settings.confirmation_s - 1e-9]
        if not confirmed:
            return False
        self._found_label = min(confirmed, key=lambda label: runs[label][0])
        return True

    def _confirming(self, now_s: float) -> bool:
        """True while a qualifying face is being confirmed: the fixation waits for it (bounded)."""
        if not self._runs:
            return False
        deadline = self._arrive_s + self.settings.fixation_s + self.settings.confirmation_s + CONFIRMATION_GAP_S
        newest = max(last for _, last in self._runs.values())
        return now_s < deadline and now_s - newest <= CONFIRMATION_GAP_S

    # -- results -------------------------------------------------------------------------------
    def _fail(self, now_s: float, reason: str, percepts: Percepts, *, returned: bool = False) -> Decision:
        """Report FAILURE for good; unless ``returned`` (the last turn done, the head centred), stop and centre."""
        self._state = SeekState.FAILED
        self.result_s = now_s
        self._runs = {}
        LOGGER.info("%s", reason)
        if returned:  # the last turn has ended and the head was centred during it
            return self._with_base(Decision(ModeStatus.FAILURE, reason=reason), now_s)
        base = None
        if self._turn_running(now_s):
            base = BaseRotation(stop=True)
            self._streaming = False
        self._turn = None
        head = self._plan_shift(CENTRE_POSE, now_s, percepts, stabilise=False) if percepts.joints is not None else None
        return Decision(ModeStatus.FAILURE, head=head, base=base, reason=reason)

    def _succeed(self, percepts: Percepts, now_s: float) -> Decision:
        self._state = SeekState.FOUND
        self.result_s = now_s
        LOGGER.info("seeking: mutual gaze with face %s confirmed", self._found_label)
        return self._follow(percepts, now_s, first=True)

    def _person(self, frame: FaceFrame) -> Optional[Face]:
        for face in frame.faces:
            if face.label == self._found_label:
                return face
        return None

    def _follow(self, percepts: Percepts, now_s: float, *, first: bool = False) -> Decision:
        """Centre on the person found and follow them (gaze requests once the base is still)."""
        frame = percepts.faces
        if frame is None or (not first and frame.stamp_s == self._last_face_stamp_s):
            return self._with_base(Decision(ModeStatus.SUCCESS), now_s)
        self._last_face_stamp_s = frame.stamp_s
        face = self._person(frame)
        if face is None:
            return self._with_base(Decision(ModeStatus.SUCCESS, reason="seeking: found; the person is out of view"), now_s)
        target = face_target(face, frame.stamp_s, self.context, percepts, now_s=now_s)
        if target is None:
            return self._with_base(Decision(ModeStatus.SUCCESS), now_s)
        pose = target.pose  # relative to the base now: the turn since the capture is already taken out
        reason = (f"seeking: following face {face.label} (mutual gaze, depth {target.depth_m:.2f} m"
                  f"{' estimated' if target.depth_estimated else ''})")
        if self._turn is not None and now_s < self._turn.end_s:
            # The base is still turning: keep the gaze on the person in the world until it stops.
            remaining = self._turn.angle_rad - self._turn.heading_at(now_s)[0]
            final = self.context.envelope.head.clamp(HeadPose(pose.pitch_rad, pose.yaw_rad - remaining))
            head = self._plan_shift(final, now_s, percepts)
            return self._with_base(Decision(ModeStatus.SUCCESS, head=head, reason=reason), now_s)
        self._motion = None
        return self._with_base(Decision(ModeStatus.SUCCESS, gaze=GazeRequest(pose, allow_base=True), reason=reason), now_s)
