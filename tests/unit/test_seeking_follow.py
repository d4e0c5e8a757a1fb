"""Seeking's follow after success while the base is still turning: the base turn is taken out once.

The face message was captured during the turn, before the tick that reads it; the person stands
still in the world. The turn is the motion layer's (a scheduled request of the search); the
mode's gaze request goes to the same planner, as the controller sends it. Where the head must end
(relative to the base when the turn is over) is worked out here from the person's world bearing
and the turn's end heading, not from ``resolve``.
"""

from __future__ import annotations

import math

import pytest

from overt_attention.settings.config import DEFAULT_CONFIG_PATH, load_config
from overt_attention.control.controller import AttentionController
from overt_attention.perception.geometry import CAMERAS, CameraModel, wrap_angle_rad
from overt_attention.modes.base import ModeRequest
from overt_attention.modes.seeking import SeekingMode, SeekState
from overt_attention.motion import BaseTurnPlan
from overt_attention.types import (
    Face, FaceFrame, GazeRequest, HeadPose, JointStateSample, ModeName, Percepts, RobotPose,
)

FAR_M = 60.0  # far enough that the camera's offset from the head axes changes the yaw by < 0.1 deg
START_HEADING_RAD = math.radians(10.0)
LEVEL_PITCH_RAD = 0.0  # the camera axis level: a pixel column's angle is its bearing from the axis


def _setup(turn_deg: float):
    config = load_config(DEFAULT_CONFIG_PATH)
    controller = AttentionController(config)
    context = controller.context
    mode = SeekingMode(context)
    mode.enter(0.0, ModeRequest(ModeName.SEEKING))
    planner = controller.planner
    planner.observe_joints(JointStateSample(0.0, LEVEL_PITCH_RAD, 0.0))
    planner.schedule(GazeRequest(HeadPose(LEVEL_PITCH_RAD, 0.0), scheduled=True, base_turn_rad=math.radians(turn_deg)),
                     0.0)
    turn = planner.base_plan
    expected = BaseTurnPlan.within(0.0, math.radians(turn_deg), context.envelope.base, config.motion)
    assert turn.end_s == pytest.approx(expected.end_s)
    return config, controller, mode, turn


def _heading(turn: BaseTurnPlan, t_s: float) -> float:
    return START_HEADING_RAD + float(turn.heading_at(t_s)[0])


def _follow_goal_yaw(bearing_deg: float, capture_s: float, now_s: float, turn_deg: float = 60.0) -> float:
    config, controller, mode, turn = _setup(turn_deg)
    assert capture_s < now_s < turn.end_s  # the base is still turning when the message is read
    t = 0.0
    while t <= now_s + 1e-9:  # joints and poses recorded along the turn, as the shell would
        controller.resolver.history.add_joints(JointStateSample(t, LEVEL_PITCH_RAD, 0.0))
        controller.resolver.history.add_pose(RobotPose(t, 0.0, 0.0, _heading(turn, t)))
        t = round(t + 0.02, 9)
    # The mode has found the person and the turn of its last sweep is under way.
    mode._state, mode._found_label = SeekState.FOUND, "v"
    camera = CAMERAS[config.camera]
    model = CameraModel.for_camera(camera, camera.nominal_width_px, camera.nominal_height_px)
    relative = wrap_angle_rad(math.radians(bearing_deg) - _heading(turn, capture_s))  # head yaw 0 at capture
    x_px, y_px = model.angles_to_pixel(relative, 0.0)
    frame = FaceFrame(capture_s, (Face("v", float(x_px), float(y_px), FAR_M, mutual_gaze=True),))
    percepts = Percepts(joints=JointStateSample(now_s, LEVEL_PITCH_RAD, 0.0),
                        pose=RobotPose(now_s, 0.0, 0.0, _heading(turn, now_s)), faces=frame)
    decision = mode.step(controller.resolver.resolve(percepts, now_s), now_s)
    assert decision.gaze is not None and not decision.gaze.scheduled, decision.reason
    head = controller.planner.retarget(decision.gaze.pose, now_s, allow_base=decision.gaze.allow_base,
                                       dead_zone_deg=mode.gaze_dead_zone_deg)
    assert head is not None, controller.planner.last_reason
    assert controller.planner.base_active(now_s)  # the search's turn goes on
    return head.final.yaw_rad, turn


@pytest.mark.parametrize("capture_s, now_s", [(0.8, 1.0), (0.5, 1.2), (1.0, 1.05)])
def test_follow_during_a_turn_ends_on_the_person(capture_s, now_s):
    bearing_deg = 40.0
    final_yaw, turn = _follow_goal_yaw(bearing_deg, capture_s, now_s)
    end_heading = _heading(turn, turn.end_s)  # = START_HEADING_RAD + 60 deg
    expected = wrap_angle_rad(math.radians(bearing_deg) - end_heading)  # -30 deg
    assert math.degrees(final_yaw) == pytest.approx(math.degrees(expected), abs=0.1)


def test_the_turn_between_capture_and_now_matters():
    # The same person read later in the turn: the answer must not move (the world does not).
    early, _ = _follow_goal_yaw(40.0, 0.5, 0.6)
    late, _ = _follow_goal_yaw(40.0, 0.5, 1.3)
    assert math.degrees(late) == pytest.approx(math.degrees(early), abs=0.1)
