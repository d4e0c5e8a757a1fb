"""The observer: the focus kept as a world direction and drawn where the core aimed, in any later image."""

import math

import numpy as np
import pytest

from overt_attention.explanation.debug_images import FOCUS_RGB, render_camera
from overt_attention.explanation.events import EventKind, ScoredTarget, TargetChoice, TickRecord, gaze_direction_world
from overt_attention.explanation.explain import AttentionObserver, camera_angles_of, target_point_world
from overt_attention.perception.geometry import CAMERAS, CameraModel
from overt_attention.types import (
    Action, CameraFrame, Face, FaceFrame, GazeRequest, HeadPose, ModeName, ModeStatus, SoundDirection,
)

CAMERA = CameraModel.for_camera(CAMERAS["FrontCamera"], 320, 240)


@pytest.mark.parametrize("seed", range(10))
def test_camera_angles_invert_the_gaze_direction(seed):
    rng = np.random.default_rng(seed)
    head = HeadPose(float(rng.uniform(-0.6, 0.4)), float(rng.uniform(-2.0, 2.0)))
    heading = float(rng.uniform(-math.pi, math.pi))
    assert camera_angles_of(gaze_direction_world(head, heading), head, heading) == pytest.approx((0.0, 0.0), abs=1e-9)
    # yaw only: the offset is the difference of yaws, whatever the heading
    target = HeadPose(0.0, head.yaw_rad + 0.2)
    level = HeadPose(0.0, head.yaw_rad)
    assert camera_angles_of(gaze_direction_world(target, heading), level, heading) == pytest.approx((0.2, 0.0), abs=1e-9)
    # a base turn of +0.1 rad since the decision moves the target 0.1 rad right in the image
    turned = camera_angles_of(gaze_direction_world(target, heading), level, heading + 0.1)
    assert turned == pytest.approx((0.1, 0.0), abs=1e-9)


def _tick(now, decision, mode=ModeName.SOCIAL, choice=None):
    return TickRecord(now, mode, decision.status, decision, choice=choice)


def test_the_focus_is_drawn_where_the_core_aimed():
    observer = AttentionObserver()
    aim = HeadPose(-0.05, 0.25)
    choice = TargetChoice(ScoredTarget("alice", 0.8, distance_m=1.6), ScoredTarget("bob", 0.3), "nearest")
    result = observer.observe(_tick(1.0, Action(ModeStatus.DEFAULT, gaze=GazeRequest(aim)), choice=choice), 0.3)
    assert [e.kind for e in result.events] == [EventKind.MODE_CHANGED, EventKind.TARGET_CHANGED]
    assert result.focus.target_id == "alice" and result.focus.distance_m == 1.6
    # an image taken with the head halfway there and the base 0.05 rad further left
    head_at_capture, heading_at_capture = HeadPose(-0.1, 0.1), 0.35
    frame = CameraFrame(1.2, np.full((240, 320, 3), 60, dtype=np.uint8))
    overlay = observer.camera_overlay(frame, CAMERA, head_at_capture, heading_at_capture,
                                      mode=ModeName.SOCIAL, status=ModeStatus.DEFAULT)
    dyaw, dpitch = camera_angles_of(gaze_direction_world(aim, 0.3), head_at_capture, heading_at_capture)
    assert dyaw == pytest.approx(0.25 - 0.1 - 0.05, abs=0.01) and dpitch == pytest.approx(0.05, abs=0.01)
    expected = CAMERA.angles_to_pixel(dyaw, dpitch)
    assert overlay.focus_px == pytest.approx(expected)
    assert overlay.focus_px[0] < 160 and overlay.focus_px[1] > 120  # left of centre and below it
    image = render_camera(frame.pixels, overlay)
    rows, cols = np.nonzero(np.all(image == FOCUS_RGB, axis=2))
    assert abs(np.median(cols) - expected[0]) < 2 and abs(np.median(rows) - expected[1]) < 2


def test_faces_get_the_choice_scores_scaled_to_the_camera():
    observer = AttentionObserver()
    choice = TargetChoice(ScoredTarget("face 2", 0.9), ScoredTarget("7", 0.4), "")  # social's ids, or labels
    observer.observe(_tick(0.0, Action(ModeStatus.DEFAULT, gaze=GazeRequest(HeadPose(0.0, 0.0))), choice=choice), 0.0)
    faces = FaceFrame(0.95, (Face("2", 100, 50, 1.5, 20, 24), Face("7", 500, 200, 2.0, 18, 20), Face("9", 10, 10, 3.0)))
    frame = CameraFrame(1.0, np.zeros((240, 320, 3), dtype=np.uint8))
    overlay = observer.camera_overlay(frame, CAMERA, HeadPose(0.0, 0.0), 0.0, mode=ModeName.SOCIAL,
                                      status=ModeStatus.SUCCESS, faces=faces, face_image_size=(640, 480),
                                      sound=SoundDirection(0.9, math.radians(10.0)))
    marks = {m.label: m for m in overlay.faces}
    assert (marks["2"].x_px, marks["2"].y_px, marks["2"].width_px) == (50.0, 25.0, 10.0)
    assert marks["2"].chosen and not marks["7"].chosen and marks["7"].score == 0.4
    assert math.isnan(marks["9"].score)
    assert overlay.voice_x_px == pytest.approx(CAMERA.angles_to_pixel(math.radians(10.0), 0.0)[0])
    assert overlay.voice_x_px < 160 and overlay.voice_azimuth_deg == pytest.approx(10.0)
    assert overlay.focus_px == pytest.approx(CAMERA.centre_px)
    stale = observer.camera_overlay(CameraFrame(5.0, frame.pixels), CAMERA, HeadPose(0.0, 0.0), 0.0,
                                    mode=ModeName.SOCIAL, status=ModeStatus.SUCCESS, faces=faces, sound=None)
    assert stale.faces == ()


def test_a_mode_change_forgets_the_focus_and_the_target_point_is_along_it():
    observer = AttentionObserver()
    observer.observe(_tick(0.0, Action(ModeStatus.DEFAULT, gaze=GazeRequest(HeadPose(0.0, 0.5)))), 0.0)
    assert observer.focus is not None
    point = target_point_world(observer.focus, (1.0, 2.0, 1.2))
    assert point == pytest.approx((1.0 + 2.0 * math.cos(0.5), 2.0 + 2.0 * math.sin(0.5), 1.2))
    observer.observe(_tick(0.1, Action(ModeStatus.WORKING), mode=ModeName.SCANNING), 0.0)
    assert observer.focus is None
    frame = CameraFrame(0.1, np.zeros((24, 32, 3), dtype=np.uint8))
    assert observer.camera_overlay(frame, CameraModel.for_camera(CAMERAS["FrontCamera"], 32, 24), HeadPose(0, 0), 0.0,
                                   mode=ModeName.SCANNING, status=ModeStatus.WORKING).focus_px is None


def test_the_decision_line_says_candidates_winner_motion_and_ages():
    from overt_attention.explanation.explain import decision_line
    from overt_attention.types import BaseRotation, HeadTrajectory, TrajectoryPoint

    choice = TargetChoice.ranked([ScoredTarget("bob", 0.42), ScoredTarget("alice", 0.91), ScoredTarget("x", math.nan)],
                                 "the voice's face")
    assert (choice.winner.target_id, choice.runner_up.target_id) == ("alice", "bob")
    head = HeadTrajectory(1.0, (TrajectoryPoint(0.0, -0.2, 0.0), TrajectoryPoint(0.5, -0.1, math.radians(20.0))))
    decision = Action(ModeStatus.DEFAULT, head=head, base=BaseRotation(angle_rad=math.radians(-30.0)),
                        reason="social: the voice's face")
    line = decision_line(1.0, ModeName.SOCIAL, decision, choice, {"joints": 0.012, "faces": 0.134, "sound": None})
    assert line == ("1.000 social | candidates alice 0.91, bob 0.42, x nan | winner alice | social: the voice's face | "
                    "head -> pitch -5.7 yaw 20.0 deg in 0.50 s, base turn -30.0 deg | "
                    "ages joints 0.01s, faces 0.13s, sound -")
    bare = decision_line(2.0, ModeName.SCANNING, Action(ModeStatus.WORKING, reason="dwell"), None, {})
    assert bare == "2.000 scanning | dwell | no motion"
