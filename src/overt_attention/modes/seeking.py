"""Seeking mode: look all around the robot for a person near it who looks back, and say so truthfully.

Why it looks the way it does: the original visited a fixed yaw list with a 1 s move and a 3 s
sleep per yaw, turned the base open loop with a 4 s sleep, sampled the face stream once per step
and needed at least 84 s to report failure; a late face could turn its failure into a success
(``original-node.md`` §3.8, D6, D7, H3). Here the head visits the yaw list with minimum-jerk
shifts and rests on each yaw for ``seekFixation``; the base turn after a sweep overlaps the next
sweep (the head counter-rotates, so the gaze rests still in the world while the base turns);
every face message is examined; success needs mutual gaze within ``engagementRadius`` held for
``seekConfirmation``; a reported failure is final.

The schedule (which yaw, when, which turn) is the mode's; the motion is the motion layer's: each
shift is a *scheduled* gaze request (no dead zone or oscillation guard, no realignment of the
motion layer's own), the turn after a sweep rides on the first shift of the next sweep
(``base_turn_rad``), and the motion layer reports back when the gaze arrives
(``MotionView.arrival_s``), which starts the fixation. After success the mode follows the person
with ordinary gaze requests.
"""

from __future__ import annotations

import enum
import logging
import math
from collections import deque
from typing import Deque, Dict, Optional, Tuple


from ..perception.geometry import wrap_angle_rad
from ..perception.resolve import Resolved, ResolvedFace, ResolvedFaces
from ..types import Decision, GazeRequest, HeadPose, ModeName, ModeStatus, Percepts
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
        self.settings = context.config.seeking
        self._engagement_radius_m = context.config.social.engagement_radius_m  # shared with social
        self._state = SeekState.START
        self._start_s = 0.0
        self._start_heading_rad: Optional[float] = None
        self._sweep = 0
        self._index = 0
        self._arrive_s = math.inf
        self._arrival_owed = False
        self._turn_goal_rad: Optional[float] = None
        self.turns_started = 0
        """How many base turns this search has started."""
        self._last_face_stamp_s: Optional[float] = None
        self._runs: Dict[str, Tuple[float, float]] = {}
        self._found_label: Optional[str] = None
        self.visits: Deque[Tuple[float, int, int, float]] = deque(maxlen=VISITS_KEPT)
        """(time, sweep, yaw index, head yaw goal) of every shift requested (for tests and the log)."""
        self.arrivals: Deque[float] = deque(maxlen=VISITS_KEPT)
        """When the gaze of each shift in :attr:`visits` arrives (its fixation starts), as the motion layer reports."""
        self.result_s: Optional[float] = None
        """When SUCCESS or FAILURE was decided."""

    # -- lifecycle -----------------------------------------------------------------------------
    def enter(self, now_s: float, request: ModeRequest) -> None:
        # The controller has stopped any motion of the previous request (a turn included).
        self.__init__(self.context)
        self._start_s = now_s

    def exit(self, now_s: float) -> None:
        """Pre-empted: forget the search (the controller stops the motion it asked for)."""
        self._arrival_owed = False

    @property
    def idle(self) -> bool:
        return self._state is SeekState.FAILED

    @property
    def state(self) -> "SeekState":
        return self._state

    def _turn_running(self, now_s: float) -> bool:
        return self.context.motion.base_busy(now_s)

    # -- the tick ------------------------------------------------------------------------------
    def step(self, seen: Resolved, now_s: float) -> Decision:
        percepts = seen.percepts
        self._take_arrival()
        if self._state is SeekState.FAILED:
            return Decision(ModeStatus.FAILURE)
        if self._state is SeekState.FOUND:
            return self._follow(seen, now_s)
        if self._start_heading_rad is None and percepts.pose is not None:
            self._start_heading_rad = percepts.pose.theta_rad
        if self._examine_faces(seen.faces):
            return self._succeed(seen, now_s)
        if self.settings.timeout_s is not None and now_s - self._start_s >= self.settings.timeout_s:
            return self._fail(now_s, f"seeking: no mutual gaze within seekTimeout {self.settings.timeout_s:g} s", percepts)
        if self._state is SeekState.START:
            if percepts.joints is None:
                self.waiting_for = ("JointStates",)
                return Decision(ModeStatus.WORKING, reason="seeking: waiting for the head's joint state")
            self.waiting_for = ()
            self._state = SeekState.SWEEP
            return Decision(ModeStatus.WORKING, gaze=self._shift(self._target_pose(0), now_s), reason=self._visit_reason())
        if self._state is SeekState.RETURN:
            return self._returning(percepts, now_s)
        return self._sweeping(percepts, now_s)

    def _sweeping(self, percepts: Percepts, now_s: float) -> Decision:
        if now_s < self._arrive_s + self.settings.fixation_s or self._confirming(now_s):
            return Decision(ModeStatus.WORKING)
        if self._index + 1 < len(self.settings.yaws_rad):
            self._index += 1
            return Decision(ModeStatus.WORKING, gaze=self._shift(self._target_pose(self._index), now_s),
                            reason=self._visit_reason())
        # The sweep is done: turn to the next heading (or back to the start after the last one).
        last_sweep = self._sweep + 1 >= max(self.settings.rotations, 1)
        if self.settings.rotations > 0 and self._turn_running(now_s):
            return Decision(ModeStatus.WORKING)  # a turn is still under way
        if last_sweep:
            return self._begin_return(percepts, now_s)
        angle = self._turn_angle(self._sweep + 1, percepts)
        self._sweep += 1
        self._index = 0
        gaze = self._shift(self._target_pose(0), now_s, base_turn_rad=angle)
        return Decision(ModeStatus.WORKING, gaze=gaze,
                        reason=f"seeking: turning the base by {math.degrees(angle):.1f} deg; " + self._visit_reason())

    def _begin_return(self, percepts: Percepts, now_s: float) -> Decision:
        if self.settings.rotations == 0:
            return self._fail(now_s, "seeking: the sweep found no mutual gaze (no base turns configured)", percepts)
        angle = self._turn_angle(0, percepts)
        self._state = SeekState.RETURN
        gaze = self._shift(CENTRE_POSE, now_s, base_turn_rad=angle, stabilise=False)
        return Decision(ModeStatus.WORKING, gaze=gaze,
                        reason=f"seeking: last turn ({math.degrees(angle):.1f} deg) back to the start heading, "
                               "head centring")

    def _returning(self, percepts: Percepts, now_s: float) -> Decision:
        if not self._turn_finished(percepts, now_s):
            return Decision(ModeStatus.WORKING)
        return self._fail(now_s, "seeking: the full circle without mutual gaze; back at the start heading", percepts,
                          returned=True)

    # -- the schedule --------------------------------------------------------------------------
    def _target_pose(self, index: int) -> HeadPose:
        pose = HeadPose(self.settings.pitch_rad, self.settings.yaws_rad[index])
        return self.context.envelope.head.clamp(pose)

    def _visit_reason(self) -> str:
        return (f"seeking: sweep {self._sweep + 1}, yaw {math.degrees(self.settings.yaws_rad[self._index]):.0f} deg "
                f"({self._index + 1}/{len(self.settings.yaws_rad)})")

    def _turn_angle(self, sweep: int, percepts: Percepts) -> float:
        """The base turn to the heading of ``sweep`` (0: the start heading), from the measured heading."""
        # Without a pose, the nominal turn: seekRotation, or back by what the sweeps turned.
        nominal = self.settings.rotation_rad if sweep else wrap_angle_rad(-self.settings.rotation_rad * self._sweep)
        self._turn_goal_rad = None
        angle = nominal
        if self._start_heading_rad is not None and percepts.pose is not None:
            self._turn_goal_rad = wrap_angle_rad(self._start_heading_rad + sweep * self.settings.rotation_rad)
            angle = wrap_angle_rad(self._turn_goal_rad - percepts.pose.theta_rad)
        limit = self.context.envelope.base.max_angle_per_command_rad
        self.turns_started += 1
        return float(min(max(angle, -limit), limit))

    def _turn_finished(self, percepts: Percepts, now_s: float) -> bool:
        turn = self.context.motion.last_turn()
        if turn is None:
            return True
        if self._turn_running(now_s):
            return False
        if now_s >= turn.end_s + TURN_TIMEOUT_MARGIN_S or self._turn_goal_rad is None or percepts.pose is None:
            return True
        return abs(wrap_angle_rad(self._turn_goal_rad - percepts.pose.theta_rad)) < TURN_DONE_TOLERANCE_RAD

    def _shift(self, goal: HeadPose, now_s: float, *, base_turn_rad: Optional[float] = None,
               stabilise: bool = True, stop_base: bool = False) -> GazeRequest:
        """The scheduled request for one shift; its arrival is read back on the next tick."""
        self.visits.append((now_s, self._sweep, self._index, goal.yaw_rad))
        self._arrive_s = math.inf
        self._arrival_owed = True
        return GazeRequest(goal, allow_base=False, scheduled=True, base_turn_rad=base_turn_rad, stabilise=stabilise,
                           stop_base=stop_base)

    def _take_arrival(self) -> None:
        """The motion layer's report of when the last requested shift's gaze arrives."""
        if not self._arrival_owed:
            return
        self._arrival_owed = False
        arrival = self.context.motion.arrival_s()
        self._arrive_s = arrival if arrival is not None else math.inf
        self.arrivals.append(self._arrive_s)

    # -- faces ---------------------------------------------------------------------------------
    def _examine_faces(self, frame: Optional[ResolvedFaces]) -> bool:
        """Examine the face message if it is new; True when one face's mutual gaze is confirmed."""
        if frame is None or frame.stamp_s == self._last_face_stamp_s:
            return False
        self._last_face_stamp_s = frame.stamp_s
        qualifying = {seen.face.label for seen in frame.faces if seen.engaged(self._engagement_radius_m)}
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
        if returned or percepts.joints is None:  # returned: the last turn has ended, the head centred during it
            return Decision(ModeStatus.FAILURE, reason=reason)
        # A turn still running is stopped and the head centres where the base stands.
        gaze = self._shift(CENTRE_POSE, now_s, stabilise=False, stop_base=self._turn_running(now_s))
        return Decision(ModeStatus.FAILURE, gaze=gaze, reason=reason)

    def _succeed(self, seen: Resolved, now_s: float) -> Decision:
        self._state = SeekState.FOUND
        self.result_s = now_s
        LOGGER.info("seeking: mutual gaze with face %s confirmed", self._found_label)
        return self._follow(seen, now_s, first=True)

    def _person(self, frame: ResolvedFaces) -> Optional[ResolvedFace]:
        for person in frame.faces:
            if person.face.label == self._found_label:
                return person
        return None

    def _follow(self, seen: Resolved, now_s: float, *, first: bool = False) -> Decision:
        """Centre on the person found and follow them with ordinary gaze requests.

        The target is relative to the base now (its world gaze turned by the heading now, once);
        while a turn of the search still runs, the motion layer keeps the gaze on the person in the world.
        """
        frame = seen.faces
        if frame is None or (not first and frame.stamp_s == self._last_face_stamp_s):
            return Decision(ModeStatus.SUCCESS)
        self._last_face_stamp_s = frame.stamp_s
        person = self._person(frame)
        if person is None:
            return Decision(ModeStatus.SUCCESS, reason="seeking: found; the person is out of view")
        if person.gaze is None:
            return Decision(ModeStatus.SUCCESS)
        reason = (f"seeking: following face {person.face.label} (mutual gaze, depth {person.depth_m:.2f} m"
                  f"{' estimated' if person.depth_estimated else ''})")
        return Decision(ModeStatus.SUCCESS, gaze=GazeRequest(seen.head_pose(person.gaze), allow_base=True),
                        reason=reason)
