"""Scanning in the simulated busy room, in-process: SimWorld renders, the controller decides.

One 27-second run (module fixture) of the ``busy_room`` scenario at a 50 Hz control rate with the
camera at its 15 Hz, shared by the tests: people are visited before objects, the visitor who
looks at the robot (grace, 20-26 s, about 1.5 m away) is reported as ``("scanning", 2)`` within
0.5 s of the first qualifying face message, and the head never leaves the scan range.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import List, Optional, Tuple

import pytest

from overt_attention.config import DEFAULT_CONFIG_PATH, load_config
from overt_attention.controller import AttentionController
from overt_attention.modes.scanning import ScanConfig
from overt_attention.targets import depth_from_box_m
from overt_attention.types import ModeStatus, Percepts

sim_world = pytest.importorskip("overt_attention.sim.world", reason="the simulator needs pybullet")

CONTROL_PERIOD_S = 0.02
RUN_S = 27.0


@dataclass
class Run:
    statuses: List[Tuple[float, ModeStatus]] = field(default_factory=list)
    joints: List[Tuple[float, float, float]] = field(default_factory=list)  # (t, pitch, yaw)
    qualifying_face_s: Optional[float] = None
    qualifying_label: str = ""
    fixations: List[Tuple[float, str, Optional[str]]] = field(default_factory=list)  # (t, focus label, centre)
    settings: Optional[ScanConfig] = None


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
    radius_m = float(config.value("engagementRadius"))
    try:
        controller.step(Percepts(joints=world.joint_state(), pose=world.robot_pose()), 0.0)
        assert controller.set_mode("scanning").success
        mode = controller._modes[controller.mode]  # the scanning mode object, for its shift log
        result.settings = mode.settings
        shifts_seen = 0
        pending: List[Tuple[float, str]] = []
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
            if decision.cancel_head:
                world.cancel_head(now)
            if decision.head is not None:
                world.apply_head_goal(decision.head)
            if decision.base is not None:
                world.apply_base_command(decision.base, now)
            result.statuses.append((now, decision.status))
            result.joints.append((now, joints.pitch_rad, joints.yaw_rad))
            while shifts_seen < len(mode.shifts):
                pending.append((now + 0.7, mode.shifts[shifts_seen].label))  # look once the shift is done
                shifts_seen += 1
            while pending and pending[0][0] <= now:
                t, label = pending.pop(0)
                result.fixations.append((t, label, world.ground_truth(now).centre_person))
    finally:
        world.close()
    return result


def test_people_are_visited_before_objects(run):
    assert len(run.fixations) >= 10
    first_three = run.fixations[:3]
    # amara stands in view at the start: the first shift goes to her face and lands on her.
    assert first_three[0][1].startswith("face"), run.fixations[:5]
    assert first_three[0][2] == "amara", run.fixations[:5]
    face_shifts = [f for f in run.fixations if f[1].startswith("face")]
    people_hit = {f[2] for f in run.fixations if f[2] is not None}
    assert len(face_shifts) >= 2 and people_hit >= {"amara"}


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
