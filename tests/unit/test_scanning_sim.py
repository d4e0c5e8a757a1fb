"""Scanning in the simulated busy room, in-process: SimWorld renders, the controller decides.

One 27-second run (module fixture) of the ``busy_room`` scenario at a 50 Hz control rate with the
camera at its 15 Hz, shared by the tests: every person in view is visited before any object is
(definitions in :func:`test_people_are_visited_before_objects`), the visitor who
looks at the robot (grace, 20-26 s, about 1.5 m away) is reported as ``("scanning", 2)`` within
0.5 s of the first qualifying face message, and the head never leaves the scan range.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Dict, FrozenSet, List, Optional, Set, Tuple

import pytest

from overt_attention.settings.config import DEFAULT_CONFIG_PATH, load_config
from overt_attention.control.controller import AttentionController
from overt_attention.settings.keys.scanning import ScanningSettings
from overt_attention.perception.resolve import depth_from_box_m
from overt_attention.types import HeadPose, ModeStatus, Percepts

sim_world = pytest.importorskip("overt_attention.sim.world", reason="the simulator needs pybullet")

CONTROL_PERIOD_S = 0.02
RUN_S = 27.0


SETTLE_S = 0.7
"""A shift is judged this long after it is decided: the head has arrived (0.8 s dwell)."""


@dataclass
class Shift:
    """One gaze shift with the ground truth around it."""

    decided_s: float
    label: str  # the mode's label: "face <detector label>" or "pixel (x, y)"
    in_view: FrozenSet[str]  # people in view when it was decided (see the people-first test)
    landed_on: Optional[str] = None  # the person the optical axis meets once settled, if any


@dataclass
class Run:
    statuses: List[Tuple[float, ModeStatus]] = field(default_factory=list)
    joints: List[Tuple[float, float, float]] = field(default_factory=list)  # (t, pitch, yaw)
    qualifying_face_s: Optional[float] = None
    qualifying_label: str = ""
    fixations: List[Tuple[float, str, Optional[str]]] = field(default_factory=list)  # (t, focus label, centre)
    shifts: List[Shift] = field(default_factory=list)
    labels: Dict[str, str] = field(default_factory=dict)  # detector label -> person
    settings: Optional[ScanningSettings] = None


@pytest.fixture(scope="module")
def run() -> Run:
    try:
        world = sim_world.SimWorld.from_scenario("busy_room", seed=3, render_images=True)
    except sim_world.SimModelMissingError as error:
        pytest.skip(str(error))
    config = load_config(DEFAULT_CONFIG_PATH)
    controller = AttentionController(config)
    result = Run()
    image = faces = None
    radius_m = config.social.engagement_radius_m
    try:
        controller.step(Percepts(joints=world.joint_state(), pose=world.robot_pose()), 0.0)
        assert controller.set_mode("scanning").success
        mode = controller._modes[controller.mode]  # the scanning mode object, for its shift log
        result.settings = mode.settings
        shifts_seen = 0
        pending: List[Tuple[float, Shift]] = []
        for k in range(1, int(RUN_S / CONTROL_PERIOD_S) + 1):
            now = k * CONTROL_PERIOD_S
            world.step(now)
            for frame in world.poll_images(now):
                image = frame
            for frame in world.poll_faces(now):
                faces = frame
                model = world.camera_model
                for face in frame.faces:
                    depth = face.depth_m if face.depth_m > 0 else depth_from_box_m(face, model)
                    if face.mutual_gaze and (depth is None or depth <= radius_m) and result.qualifying_face_s is None:
                        result.qualifying_face_s = now
                        result.qualifying_label = face.label
            joints = world.joint_state()
            decision = controller.step(Percepts(joints=joints, pose=world.robot_pose(), image=image, faces=faces), now)
            world.apply_decision(decision, now)
            result.statuses.append((now, decision.status))
            result.joints.append((now, joints.pitch_rad, joints.yaw_rad))
            while shifts_seen < len(mode.shifts):
                truth = world.ground_truth(now)
                result.labels.update({p.label: p.name for p in truth.people})
                shift = Shift(now, mode.shifts[shifts_seen].label, _in_view(truth, world.camera_model, mode.settings))
                result.shifts.append(shift)
                pending.append((now + SETTLE_S, shift))  # look once the shift is done
                shifts_seen += 1
            while pending and pending[0][0] <= now:
                t, shift = pending.pop(0)
                shift.landed_on = world.ground_truth(now).centre_person
                result.fixations.append((t, shift.label, shift.landed_on))
    finally:
        world.close()
    return result


def _in_view(truth, camera_model, settings: ScanningSettings) -> FrozenSet[str]:
    """People the scan can see and reach: the simulated detector sees their face (in the image,
    not turned away, not occluded) and the head pose that centres the face lies in the scan range."""
    names = set()
    for p in truth.people:
        if not p.face_visible or p.face_px is None:
            continue
        dyaw, dpitch = camera_model.pixel_to_angles(*p.face_px)
        centred = HeadPose(pitch_rad=truth.head.pitch_rad + dpitch, yaw_rad=truth.head.yaw_rad + dyaw)
        if settings.contains(centred, tolerance_rad=math.radians(1.0)):
            names.add(p.name)
    return frozenset(names)


def _visited(shift: Shift, labels: Dict[str, str]) -> Set[str]:
    """People a shift visits: the face it aims at (the detector's label, mapped to the person by the
    simulator's ground truth) and the person the optical axis meets once the head has settled."""
    people = {shift.landed_on} if shift.landed_on is not None else set()
    if shift.label.startswith("face "):
        people.add(labels[shift.label[len("face "):]])
    return people


def test_people_are_visited_before_objects(run):
    # A shift visits an object when it visits no person (:func:`_visited`). Every person in view
    # (:func:`_in_view`) when such a shift is decided must have been visited since they were last out
    # of view: faces outrank objects, and an object gets a turn only while the people in view are
    # habituated or inhibited.
    shifts = [s for s in run.shifts if s.decided_s + SETTLE_S <= RUN_S]
    assert len(shifts) >= 20
    visited_since: Dict[str, bool] = {}
    object_shifts_with_people = 0
    people_visited = set()
    for k, shift in enumerate(shifts):
        for name in list(visited_since):
            if name not in shift.in_view:
                del visited_since[name]  # out of view: must be visited again when back
        for name in shift.in_view:
            visited_since.setdefault(name, False)
        visits = _visited(shift, run.labels)
        if not visits:
            unvisited = sorted(n for n, seen in visited_since.items() if not seen)
            assert not unvisited, (k, shift, unvisited)
            object_shifts_with_people += bool(shift.in_view)
        for name in visits:
            people_visited.add(name)
            # A look at a face that the ground truth did not count in view when the shift was decided
            # (coming into view, or centred just outside the range) still lands after that moment.
            visited_since[name] = True
    # Not vacuous: both people who show their faces are visited, and objects do get turns while
    # people are in view (after the people have been seen).
    assert people_visited >= {"amara", "grace"}, people_visited
    assert object_shifts_with_people >= 5
    # amara stands in view at the start: the first shift goes to her face and lands on her.
    assert shifts[0].label == "face 1" and run.labels["1"] == "amara" and shifts[0].landed_on == "amara"


def test_visitor_found_within_half_a_second_of_the_first_qualifying_face(run):
    assert run.qualifying_face_s is not None, "nobody with mutual gaze came within the engagement radius"
    success = [t for t, status in run.statuses if status is ModeStatus.SUCCESS]
    assert success, "scanning never reported a visitor"
    assert all(t >= run.qualifying_face_s for t in success)  # never before the message
    assert success[0] - run.qualifying_face_s <= 0.5
    assert [s for t, s in run.statuses if t < run.qualifying_face_s] == [ModeStatus.WORKING] * len(
        [t for t, _ in run.statuses if t < run.qualifying_face_s])


def test_the_head_never_leaves_the_scan_range(run):
    settings = run.settings
    tolerance = math.radians(0.1)  # the head plant's tracking of a goal at the range's edge
    for t, pitch, yaw in run.joints:
        assert settings.yaw_range_rad[0] - tolerance <= yaw <= settings.yaw_range_rad[1] + tolerance, (t, yaw)
        assert settings.pitch_range_rad[0] - tolerance <= pitch <= settings.pitch_range_rad[1] + tolerance, (t, pitch)
