"""Table-driven checks of the shared input validation: each refusal names its problem."""

from __future__ import annotations

import math

import numpy as np
import pytest

from overt_attention.runtime.health import HealthMonitor, Level, summary_line
from overt_attention.runtime.throttle import Throttle
from overt_attention.runtime.validation import CONFIRMATIONS, MAX_FACES, InputValidator
from overt_attention.types import CameraFrame, Face, FaceFrame, JointStateSample, RobotPose, SoundDirection

NAN, INF = math.nan, math.inf


def face(x=100.0, y=80.0, label="1", **kw) -> Face:
    return Face(label=label, x_px=x, y_px=y, depth_m=kw.get("depth", 1.5), width_px=kw.get("width", 20.0),
                height_px=kw.get("height", 20.0))


@pytest.mark.parametrize("sample, problem", [
    (JointStateSample(1.0, -0.2, 0.3), None),
    (JointStateSample(1.0, NAN, 0.3), "not finite"),
    (JointStateSample(1.0, -0.2, INF), "not finite"),
    (JointStateSample(1.0, -0.2, 0.0, NAN, 0.0), "not finite"),
    (JointStateSample(1.0, -0.2, math.radians(130)), "HeadYaw 130.0 deg is outside"),
    (JointStateSample(1.0, math.radians(50), 0.0), "HeadPitch 50.0 deg is outside"),
])
def test_joint_states(sample, problem):
    checked = InputValidator().joints(sample, 1.0)
    assert checked.ok is (problem is None)
    assert (problem or "") in checked.problem


def test_joint_time_going_backwards_is_refused_until_the_clock_itself_goes_back():
    validator = InputValidator()
    assert validator.joints(JointStateSample(10.0, 0.0, 0.0), 10.0).ok
    refused = validator.joints(JointStateSample(9.0, 0.0, 0.0), 10.1)
    assert not refused.ok and "older than the previous" in refused.problem
    assert validator.joints(JointStateSample(1.0, 0.0, 0.0), 1.0).ok  # a restarted simulator's clock
    ahead = validator.joints(JointStateSample(1e9, 0.0, 0.0), 1.1)
    assert not ahead.ok and "ahead of the clock" in ahead.problem
    assert validator.joints(JointStateSample(1.2, 0.0, 0.0), 1.2).ok


@pytest.mark.parametrize("faces, problem", [
    ((face(),), None),
    ((), None),
    ((face(x=NAN),), "non-finite"),
    ((face(depth=INF),), "non-finite"),
    ((face(width=-3.0),), "negative"),
    ((face(x=700.0),), "outside the 640x480 image"),
    ((face(y=-10.0),), "outside the 640x480 image"),
    (tuple(face(label=str(i)) for i in range(MAX_FACES + 1)), f"{MAX_FACES + 1} faces"),
    ((face(label="x" * 100),), "label of 100 characters"),
])
def test_faces(faces, problem):
    checked = InputValidator(face_image_size=(640, 480)).faces(FaceFrame(1.0, faces), 1.0)
    assert checked.ok is (problem is None)
    assert (problem or "") in checked.problem


@pytest.mark.parametrize("azimuth, ok", [(0.5, True), (-math.pi, True), (NAN, False), (INF, False), (-INF, False),
                                         (math.radians(181), False)])
def test_sound(azimuth, ok):
    assert InputValidator().sound(SoundDirection(1.0, azimuth), 1.0).ok is ok


@pytest.mark.parametrize("theta, ok", [(0.0, True), (math.radians(359.9), True), (math.radians(-180), True),
                                       (math.radians(360), False), (math.radians(-200), False), (NAN, False)])
def test_pose_theta(theta, ok):
    assert InputValidator().pose(RobotPose(1.0, 0.0, 0.0, theta), 1.0).ok is ok


def test_a_pose_jump_is_refused_until_confirmed():
    validator = InputValidator()
    assert validator.pose(RobotPose(0.0, 0.0, 0.0, 0.0), 0.0).ok
    assert validator.pose(RobotPose(0.05, 0.02, 0.0, 0.0), 0.05).ok  # walking pace
    results = [validator.pose(RobotPose(0.1 + 0.05 * i, 5.0, 0.0, 0.0), 0.1 + 0.05 * i) for i in range(CONFIRMATIONS)]
    assert [r.ok for r in results] == [False] * (CONFIRMATIONS - 1) + [True]
    assert "jumped 4.98 m" in results[0].problem


def image(width, height, channels=3):
    shape = (height, width, channels) if channels else (height, width)
    return CameraFrame(1.0, np.zeros(shape, np.uint8))


@pytest.mark.parametrize("frame, problem", [
    (image(320, 240), None),
    (image(320, 240, channels=0), None),
    (image(0, 0), "smaller than 8 px"),
    (image(3, 7), "smaller than 8 px"),
    (image(3840, 2160), "larger than"),
    (image(32, 32, channels=4), "neither grey nor RGB"),
])
def test_images(frame, problem):
    checked = InputValidator().image(frame, 1.0)
    assert checked.ok is (problem is None)
    assert (problem or "") in checked.problem


def test_a_resolution_change_is_accepted_after_confirmation():
    validator = InputValidator()
    assert validator.image(image(320, 240), 1.0).ok
    results = [validator.image(image(640, 480), 1.0).ok for _ in range(CONFIRMATIONS)]
    assert results == [False] * (CONFIRMATIONS - 1) + [True]
    refused = validator.faces(FaceFrame(1.0, (face(x=600.0),)), 1.0)
    assert refused.ok, "faces are checked against the confirmed resolution"


def test_throttle_reports_first_then_counts():
    throttle = Throttle(period_s=5.0)
    assert throttle.report("a", 0.0) == 0
    assert [throttle.report("a", t) for t in (1.0, 2.0, 3.0)] == [None, None, None]
    assert throttle.report("a", 5.5) == 3
    assert throttle.report("b", 5.6) == 0


def test_health_reports_a_stalled_loop_never_as_running():
    health = HealthMonitor("n", 20.0, {"JointStates": ("/joint_states", 1.0)})
    for i in range(20):
        health.tick_done(i * 0.05, 0.002)
    health.input_received("JointStates", 0.9)
    fine = health.entries(1.0, 0.0, errors=0, failures_in_row=0, held=False, last_error="")
    assert fine[0].level is Level.OK and fine[0].message == "running"
    assert dict(fine[0].values)["loop rate achieved (Hz)"] == "20.0"
    stalled = health.entries(3.0, 0.0, errors=0, failures_in_row=0, held=False, last_error="")
    assert stalled[0].level is Level.ERROR and "STALLED" in stalled[0].message
    assert "running" not in summary_line(stalled).split(";")[0]
    assert stalled[2].level is Level.STALE and dict(stalled[2].values)["topic"] == "/joint_states"
