"""Seeking mode, tick by tick in simulated time: schedule, detection, results, pre-emption.

The rig closes the loop through the controller with the head and base plants; a scripted face
detector reports a person at a fixed world direction whenever the camera sees it, with the face
node's latency, so following the person can be checked with numbers.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import List, Optional, Tuple

import pytest

from overt_attention.settings.config import DEFAULT_CONFIG_PATH, ConfigError, load_config
from overt_attention.control.controller import AttentionController
from overt_attention.perception.geometry import CAMERAS, CameraModel, wrap_angle_rad
from overt_attention.modes.seeking import SeekingMode
from overt_attention.sim.plants import BasePlant, HeadPlant
from overt_attention.types import Face, FaceFrame, HeadPose, ModeStatus, Percepts

DT_S = 0.02
FACE_PERIOD_S = 1.0 / 15.0
FACE_LATENCY_S = 0.1
MODEL = CameraModel.for_camera(CAMERAS["FrontCamera"], 640, 480)


@dataclass
class Person:
    """A face at a world azimuth (rad, from the start heading), seen in [from_s, until_s)."""

    azimuth_rad: float
    depth_m: float = 1.5
    mutual_gaze: bool = True
    from_s: float = 0.0
    until_s: float = math.inf
    width_px: float = 0.0
    label: str = "p"


class Rig:
    """Controller + head and base plants + a scripted face detector, stepped at 50 Hz."""

    def __init__(self, people: Tuple[Person, ...] = (), **overrides: str) -> None:
        config = load_config(DEFAULT_CONFIG_PATH, dict(overrides)) if overrides else load_config(DEFAULT_CONFIG_PATH)
        self.controller = AttentionController(config)
        self.head = HeadPlant(initial=HeadPose(-0.2, 0.0))
        self.base = BasePlant()
        self.people = people
        self.now_s = 0.0
        self._next_capture_s = 0.0
        self._in_flight: List[Tuple[float, FaceFrame]] = []
        self.faces: Optional[FaceFrame] = None
        self.log: List[Tuple[float, ModeStatus, float, float]] = []  # (t, status, heading, head yaw)
        self.decisions = []
        self.tick()

    @property
    def mode(self) -> SeekingMode:
        return self.controller.active_mode

    def gaze_rad(self) -> float:
        return self.base.heading_unwrapped_rad + self.head.pose.yaw_rad

    def _capture(self, t_s: float) -> None:
        faces = []
        head = self.head.pose
        for person in self.people:
            if not person.from_s <= t_s < person.until_s:
                continue
            dyaw = wrap_angle_rad(person.azimuth_rad - self.gaze_rad())
            x_px, y_px = MODEL.angles_to_pixel(dyaw, -0.2 - head.pitch_rad)
            if not MODEL.contains(x_px, y_px):
                continue
            faces.append(Face(person.label, float(x_px), float(y_px), person.depth_m, person.width_px, person.width_px,
                              person.mutual_gaze))
        if faces:
            self._in_flight.append((t_s + FACE_LATENCY_S, FaceFrame(t_s, tuple(faces))))

    def tick(self):
        t = self.now_s
        while self._next_capture_s <= t + 1e-9:
            self._capture(self._next_capture_s)
            self._next_capture_s += FACE_PERIOD_S
        while self._in_flight and self._in_flight[0][0] <= t + 1e-9:
            self.faces = self._in_flight.pop(0)[1]
        decision = self.controller.step(Percepts(joints=self.head.step(t), pose=self.base.step(t), faces=self.faces), t)
        if decision.cancel_head:
            self.head.cancel(t)
        if decision.head is not None:
            self.head.set_trajectory(decision.head)
        if decision.base is not None:
            self.base.command(decision.base, t)
        self.decisions.append((t, decision))
        self.log.append((t, decision.status, self.base.heading_unwrapped_rad, self.head.pose.yaw_rad))
        return decision

    def run(self, duration_s: float, *, until: Optional[ModeStatus] = None) -> Optional[float]:
        """Tick for ``duration_s``; returns the first time the status equals ``until`` (None if never)."""
        end = self.now_s + duration_s
        while self.now_s < end - 1e-9:
            self.now_s = round(self.now_s + DT_S, 9)
            decision = self.tick()
            if until is not None and decision.status is until:
                return self.now_s
        return None

    def seek(self) -> None:
        assert self.controller.set_mode("seek").success

    def turns_deg(self) -> List[float]:
        return [math.degrees(cmd.angle_rad) for _, cmd in self.base.commands if cmd.angle_rad is not None]

    def fixations(self) -> List[Tuple[float, float]]:
        """(start, end) of every fixation the mode planned (gaze arrival to the next shift)."""
        visits = self.mode.visits
        arrivals = self.mode.arrivals
        return [(arrivals[i], visits[i + 1][0]) for i in range(len(visits) - 1)]


# -- the schedule ------------------------------------------------------------------------------


@pytest.mark.parametrize("interface", ["moveto", "velocity"])
def test_empty_room_visits_the_yaws_turns_four_times_and_fails_back_at_the_start(interface):
    rig = Rig(baseInterface=interface)
    rig.seek()
    assert rig.controller.status is ModeStatus.WORKING  # reported from the request on
    failed_at = rig.run(40.0, until=ModeStatus.FAILURE)
    # Expect: 4 sweeps of -40, 0, 40, 0 deg, then the head centres during the last turn.
    yaws = [round(math.degrees(v[3]), 6) for v in rig.mode.visits]
    assert yaws == [-40.0, 0.0, 40.0, 0.0] * 4 + [0.0]
    assert [v[1] for v in list(rig.mode.visits)[:16]] == [s for s in range(4) for _ in range(4)]
    assert rig.mode.turns_started == 4
    if interface == "moveto":
        assert rig.turns_deg() == pytest.approx([90.0] * 4, abs=1e-6)
    else:  # a velocity stream per turn, each ended by a stop
        assert sum(1 for t, cmd in rig.base.commands if cmd.stop and t > 0.0) == 4  # t = 0: disabled's stop
    statuses = {status for t, status, _, _ in rig.log[1:] if t < failed_at}  # log[0]: disabled, before the request
    assert statuses == {ModeStatus.WORKING}
    assert failed_at is not None and failed_at <= 30.0  # the original: >= 84 s
    heading_error_deg = math.degrees(wrap_angle_rad(rig.base.heading_unwrapped_rad))
    assert abs(heading_error_deg) < 1.0
    assert abs(rig.head.pose.yaw_rad) < 1e-3 and rig.head.pose.pitch_rad == pytest.approx(-0.2, abs=1e-3)
    assert not rig.base.is_moving()


def test_gaze_rests_in_the_world_during_every_fixation_even_while_the_base_turns():
    rig = Rig()
    rig.seek()
    rig.run(30.0, until=ModeStatus.FAILURE)
    fixations = rig.fixations()
    assert len(fixations) == 16
    for start, end in fixations:
        gazes = [heading + yaw for t, _, heading, yaw in rig.log if start + DT_S <= t <= end - DT_S]
        assert end - start >= 1.0 - 1e-6
        assert math.degrees(max(gazes) - min(gazes)) < 0.5
    # The overlap: the first fixation of sweeps 2-4 starts while the base is still turning.
    turn_starts = [t for t, cmd in rig.base.commands if cmd.angle_rad is not None]
    turn_s = 2.9  # 90 deg within 1 rad/s and 0.75 rad/s2
    for sweep, turn_start in zip((1, 2, 3), turn_starts):
        assert fixations[4 * sweep][0] < turn_start + turn_s - 1.0


# -- success -----------------------------------------------------------------------------------


@pytest.mark.parametrize("fraction", [0.0, 0.5, 0.9])
def test_success_on_the_first_qualifying_face_at_any_point_of_a_fixation(fraction):
    plan = Rig()
    plan.seek()
    plan.run(30.0, until=ModeStatus.FAILURE)
    start, end = plan.fixations()[5]  # sweep 2, yaw 0: world 90 deg
    appears_s = start + fraction * (end - start)
    rig = Rig(people=(Person(math.radians(90.0), from_s=appears_s),))
    rig.seek()
    found_s = rig.run(30.0, until=ModeStatus.SUCCESS)
    assert found_s is not None
    # Confirmation 0.3 s, latency 0.1 s, a frame period and a tick of slack.
    assert appears_s < found_s <= appears_s + 0.3 + FACE_LATENCY_S + FACE_PERIOD_S + 2 * DT_S
    rig.run(3.0)
    assert all(status is ModeStatus.SUCCESS for t, status, _, _ in rig.log if t >= found_s)
    # Centred on the person: within seeking's 1 deg dead zone and the rig's 0.2 deg parallax.
    assert abs(math.degrees(wrap_angle_rad(rig.gaze_rad() - math.radians(90.0)))) < 1.5


def test_the_found_person_is_followed_when_they_move():
    moving = (Person(math.radians(10.0), until_s=6.0, label="a"), Person(math.radians(25.0), from_s=6.0, label="a"))
    rig = Rig(people=moving)
    rig.seek()
    found_s = rig.run(5.0, until=ModeStatus.SUCCESS)
    assert found_s is not None
    rig.run(6.0 - found_s)
    assert abs(math.degrees(wrap_angle_rad(rig.gaze_rad() - math.radians(10.0)))) < 1.5
    rig.run(2.0)  # the person stepped to 25 deg at 6 s
    assert abs(math.degrees(wrap_angle_rad(rig.gaze_rad() - math.radians(25.0)))) < 1.5


def test_a_glance_shorter_than_the_confirmation_time_is_not_success():
    plan = Rig()
    plan.seek()
    plan.run(30.0, until=ModeStatus.FAILURE)
    start, _ = plan.fixations()[1]
    glance = Person(math.radians(0.0), from_s=start + 0.2, until_s=start + 0.4)  # 3 frames over 0.2 s
    rig = Rig(people=(glance,), seekConfirmation="0.3")
    rig.seek()
    assert rig.run(30.0, until=ModeStatus.SUCCESS) is None
    assert rig.log[-1][1] is ModeStatus.FAILURE
    quick = Rig(people=(glance,), seekConfirmation="0.1")
    quick.seek()
    found_s = quick.run(30.0, until=ModeStatus.SUCCESS)
    assert found_s is not None and found_s < start + 0.4 + FACE_LATENCY_S + DT_S


def test_a_face_at_the_end_of_a_fixation_holds_the_gaze_until_confirmed():
    plan = Rig()
    plan.seek()
    plan.run(30.0, until=ModeStatus.FAILURE)
    start, end = plan.fixations()[1]
    rig = Rig(people=(Person(0.0, from_s=end - 0.15),), seekConfirmation="0.5")
    rig.seek()
    found_s = rig.run(30.0, until=ModeStatus.SUCCESS)
    assert found_s is not None and found_s > end  # the fixation was extended for the confirmation


@pytest.mark.parametrize(
    "person, found",
    [
        (Person(math.radians(90.0), depth_m=1.5), True),
        (Person(math.radians(90.0), depth_m=3.0), False),  # mutual gaze beyond engagementRadius
        (Person(math.radians(90.0), depth_m=1.5, mutual_gaze=False), False),  # a face not looking
        (Person(math.radians(90.0), depth_m=0.0, width_px=MODEL.fx_px * 0.16 / 1.5), True),  # box: 1.5 m
        (Person(math.radians(90.0), depth_m=0.0, width_px=MODEL.fx_px * 0.16 / 3.0), False),  # box: 3 m
    ],
    ids=["near", "beyond-radius", "not-looking", "box-near", "box-far"],
)
def test_only_mutual_gaze_within_the_engagement_radius_counts(person, found):
    rig = Rig(people=(person,))
    rig.seek()
    result = rig.run(32.0, until=ModeStatus.SUCCESS if found else ModeStatus.FAILURE)
    assert result is not None
    assert rig.log[-1][1] is (ModeStatus.SUCCESS if found else ModeStatus.FAILURE)


def test_the_engagement_radius_key_moves_the_threshold():
    rig = Rig(people=(Person(math.radians(90.0), depth_m=3.0),), engagementRadius="3.5")
    rig.seek()
    assert rig.run(30.0, until=ModeStatus.SUCCESS) is not None


# -- failure, timeout, pre-emption -------------------------------------------------------------


def test_a_face_after_failure_does_not_turn_3_into_2():
    rig = Rig()
    rig.seek()
    failed_at = rig.run(30.0, until=ModeStatus.FAILURE)
    rig.people = (Person(0.0, from_s=failed_at),)
    rig.run(5.0)
    assert rig.faces is not None and rig.faces.faces[0].mutual_gaze  # the face is seen ...
    assert {status for t, status, _, _ in rig.log if t >= failed_at} == {ModeStatus.FAILURE}  # ... and ignored
    assert rig.controller.idle


def test_the_timeout_ends_the_search_with_failure_and_stops_everything():
    rig = Rig(seekTimeout="7")
    rig.seek()
    failed_at = rig.run(20.0, until=ModeStatus.FAILURE)
    assert failed_at == pytest.approx(7.0, abs=2 * DT_S)
    rig.run(4.0)
    assert not rig.base.is_moving() and abs(rig.head.pose.yaw_rad) < 1e-3


@pytest.mark.parametrize("interface", ["moveto", "velocity"])
def test_a_new_mode_pre_empts_a_turn_and_the_base_stops(interface):
    rig = Rig(baseInterface=interface)
    rig.seek()
    rig.run(6.6)  # the first turn started at about 6.3 s
    assert rig.base.is_moving()
    assert rig.controller.set_mode("disabled").success
    switch = rig.tick()
    assert switch.base is not None and switch.base.stop
    assert switch.status is ModeStatus.IDLE
    rig.run(3.0)
    assert not rig.base.is_moving()


def test_a_switch_during_a_turn_sends_one_stop_and_after_it_nothing():
    rig = Rig(baseInterface="velocity")
    rig.seek()
    rig.run(6.6)
    assert rig.controller.planner.base_active(rig.now_s)  # the first turn is under way
    assert rig.controller.set_mode("disabled").success
    switch_s = rig.now_s + DT_S
    rig.run(1.0)
    after = [d.base for t, d in rig.decisions if t >= switch_s - 1e-9 and d.base is not None]
    assert after and after[0].stop  # the switch tick stops the base
    assert all(cmd.stop for cmd in after)  # and no velocity command follows
    assert not rig.base.is_moving()


def test_seeking_again_restarts_from_the_first_yaw():
    rig = Rig()
    rig.seek()
    rig.run(8.0)
    rig.seek()
    rig.run(0.1)
    assert [round(math.degrees(v[3])) for v in rig.mode.visits] == [-40]
    assert rig.mode.turns_started == 0
    assert rig.base.commands[-1][1].stop  # the turn under way was stopped


def test_bad_seeking_keys_are_named():
    with pytest.raises(ConfigError, match="seekYawAngles"):
        load_config(DEFAULT_CONFIG_PATH, {"seekYawAngles": "-40 zero 40"})
    with pytest.raises(ConfigError, match="seekRotations"):
        load_config(DEFAULT_CONFIG_PATH, {"seekRotations": "2.5"})
