"""Seeking in the simulated room: found behind, empty room, a face turned away, a person too far.

In-process, in simulation time: ``SimWorld`` (pybullet scene, face-detector stand-in with its
latency) closed through the ``AttentionController`` at 50 Hz, judged against the world's ground
truth. No ROS master is needed; the simulator node carries the same world over ROS.
"""

from __future__ import annotations

import math
from typing import List, Optional, Tuple

import numpy as np
import pytest

from overt_attention.settings.config import DEFAULT_CONFIG_PATH, load_config
from overt_attention.control.controller import AttentionController
from overt_attention.perception.geometry import wrap_angle_rad
from overt_attention.sim.world import SimModelMissingError, SimWorld
from overt_attention.types import CameraFrame, FaceFrame, ModeStatus, Percepts

TICK_S = 0.02


def seek(scenario: str, *, settle_s: float = 2.0, max_s: float = 40.0):
    """Seek until a result plus ``settle_s``; returns (status, result time, world truth, base commands, frames)."""
    controller = AttentionController(load_config(DEFAULT_CONFIG_PATH))
    try:
        world = SimWorld.from_scenario(scenario, seed=0)
    except SimModelMissingError as error:
        pytest.skip(str(error))
    with world:
        size = world.scenario.camera
        image = CameraFrame(0.0, np.zeros((size.height_px, size.width_px, 3), dtype=np.uint8))
        faces: Optional[FaceFrame] = None
        frames: List[FaceFrame] = []
        result: Optional[Tuple[ModeStatus, float]] = None
        statuses = []
        step = 0
        assert controller.set_mode("seek").success
        while True:
            t = round(step * TICK_S, 9)
            if t > max_s or (result is not None and t >= result[1] + settle_s):
                break
            world.step(t)
            for frame in world.poll_faces(t):
                faces = frame
                frames.append(frame)
            decision = controller.step(Percepts(joints=world.joint_state(), pose=world.robot_pose(), faces=faces,
                                                image=image), t)
            world.apply_decision(decision, t)
            statuses.append(decision.status)
            if result is None and decision.status in (ModeStatus.SUCCESS, ModeStatus.FAILURE):
                result = (decision.status, t)
            step += 1
        truth = world.ground_truth(world.now_s)
        turns = [(t, cmd) for t, cmd in world.base.commands if cmd.angle_rad is not None]
    return result, statuses, truth, turns, frames


def test_a_person_behind_left_is_found_after_the_first_turn_and_centred():
    result, statuses, truth, turns, _ = seek("person_behind")
    assert result is not None and result[0] is ModeStatus.SUCCESS
    assert statuses[0] is ModeStatus.WORKING
    assert len(turns) == 1 and result[1] > turns[0][0]  # found after the first base turn, before the second
    assert statuses[-1] is ModeStatus.SUCCESS
    amara = truth.person("amara")
    assert math.degrees(amara.angle_from_axis_rad) < 3.0  # centred on the person (ground truth)
    assert amara.mutual_gaze


def test_an_empty_room_fails_within_30_s_back_at_the_start_heading():
    result, statuses, truth, turns, _ = seek("empty_room")
    assert result is not None and result[0] is ModeStatus.FAILURE
    assert result[1] <= 30.0  # the original: >= 84 s
    assert len(turns) == 4
    assert abs(math.degrees(wrap_angle_rad(truth.robot.theta_rad))) < 5.0
    assert abs(truth.head.yaw_rad) < math.radians(1.0)
    assert set(statuses[:-1]) <= {ModeStatus.WORKING, ModeStatus.FAILURE}


@pytest.mark.parametrize("scenario", ["seeking_facing_away", "seeking_far_person"])
def test_a_face_turned_away_or_too_far_gives_failure(scenario):
    result, statuses, _, _, frames = seek(scenario)
    assert frames, "the person's face must be detected at some point for the test to mean anything"
    assert result is not None and result[0] is ModeStatus.FAILURE and result[1] <= 30.0
    assert ModeStatus.SUCCESS not in statuses
    if scenario == "seeking_far_person":
        assert any(face.mutual_gaze for frame in frames for face in frame.faces)  # looking, but from 3 m
    else:
        assert not any(face.mutual_gaze for frame in frames for face in frame.faces)
