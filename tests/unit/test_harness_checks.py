"""The harness's pure parts: the test configuration, the verdicts, the drivers' plans, the report."""

from __future__ import annotations

import math
import random

import pytest

from overt_attention.perception.geometry import CAMERAS, point_to_head_angles, world_to_base
from overt_attention.ros.harness import checks
from overt_attention.ros.harness.application import stimuli_from
from overt_attention.ros.harness.drivers import SEEK_FACE, random_episode, scripted_stimulus
from overt_attention.ros.harness.report import append_block, finish_report, start_report
from overt_attention.ros.harness.settings import TestConfigurationError, parse_test_configuration
from overt_attention.ros.pose_driver import compose_from_start, yaw_from_quaternion
from overt_attention.types import HeadPose, RobotPose

GOOD = "scanning true\nsocial false\nseeking true\nlocation true\ndisabled false\nplatform robot\nverboseMode false\n"


def test_configuration_keeps_file_order_and_selection():
    config = parse_test_configuration(GOOD)
    assert [m for m, _ in config.modes] == ["scanning", "social", "seeking", "location", "disabled"]
    assert config.selected() == ["scanning", "seeking", "location"]
    assert config.platform == "robot" and config.verbose is False


@pytest.mark.parametrize("text, fragment", [
    (GOOD.replace("social false", "social maybe"), "true or false"),
    (GOOD.replace("platform robot", "platform moon"), "platform"),
    (GOOD.replace("disabled false\n", ""), "missing"),
    (GOOD + "social true\n", "twice"),
    (GOOD + "dance true\n", "unknown key"),
    (GOOD + "seeking\n", "expected 'key value'"),
])
def test_configuration_errors_name_the_problem(text, fragment):
    with pytest.raises(TestConfigurationError, match=fragment):
        parse_test_configuration(text)


def _still(pitch_deg, yaw_deg, start=0.0, end=4.0, rate=50.0):
    n = int((end - start) * rate)
    return [(start + i / rate, math.radians(pitch_deg), math.radians(yaw_deg)) for i in range(n)]


def test_disabled_passes_centred_and_still_and_fails_off_centre_or_moving():
    centre = HeadPose(-0.2, 0.0)
    assert checks.check_disabled(_still(math.degrees(-0.2), 0.0), centre, 2.5, 4.0).verdict == checks.PASSED
    assert checks.check_disabled(_still(math.degrees(-0.2), 5.0), centre, 2.5, 4.0).verdict == checks.FAILED
    moving = [(t, p, y + 0.02 * t) for t, p, y in _still(math.degrees(-0.2), 0.0)]
    assert checks.check_disabled(moving, centre, 2.5, 4.0).verdict == checks.FAILED
    assert checks.check_disabled([], centre, 2.5, 4.0).verdict == checks.FAILED


def test_location_passes_on_the_axis_and_fails_beside_it():
    rng = random.Random(3)
    camera = CAMERAS["FrontCamera"]
    for _ in range(20):
        robot = RobotPose(0.0, rng.uniform(-2, 2), rng.uniform(-2, 2), rng.uniform(-math.pi, math.pi))
        point = (robot.x_m + rng.uniform(1.5, 3) * math.cos(robot.theta_rad), robot.y_m + rng.uniform(1.5, 3) * math.sin(robot.theta_rad),
                 rng.uniform(0.5, 1.6))
        aim = point_to_head_angles(world_to_base(point, robot), camera)
        on_axis = _still(math.degrees(aim.pitch_rad), math.degrees(aim.yaw_rad))
        assert checks.check_location(on_axis, robot, point, camera, 3.0, 4.0).verdict == checks.PASSED
        beside = _still(math.degrees(aim.pitch_rad), math.degrees(aim.yaw_rad) + 4.0)
        result = checks.check_location(beside, robot, point, camera, 3.0, 4.0)
        assert result.verdict == checks.FAILED
        assert float(result.figures["largest axis miss after settling (deg)"]) > 3.0
    assert checks.check_location(on_axis, None, point, camera, 3.0, 4.0).verdict == checks.FAILED


def test_scanning_needs_a_sweep_inside_the_ranges():
    sweep = [(t / 50, math.radians(-10), math.radians(25 * math.sin(t / 50))) for t in range(400)]
    assert checks.check_scanning(sweep, (-33, 33), (-17, 0), 0.0, 8.0).verdict == checks.PASSED
    assert checks.check_scanning(_still(-10, 0, end=8), (-33, 33), (-17, 0), 0.0, 8.0).verdict == checks.FAILED
    wide = [(t, p, y * 2) for t, p, y in sweep]
    assert checks.check_scanning(wide, (-33, 33), (-17, 0), 0.0, 8.0).verdict == checks.FAILED
    # Arriving from outside the ranges (the previous mode's pose) is allowed for SCAN_ENTER_S.
    arriving = [(t / 50, math.radians(-10), math.radians(60 - t)) for t in range(30)] + [
        (t / 50 + 0.6, math.radians(-10), math.radians(25 * math.cos(t / 50))) for t in range(370)]
    result = checks.check_scanning(arriving, (-33, 33), (-17, 0), 0.0, 8.0)
    assert result.verdict == checks.PASSED, result


def test_social_counts_turns_toward_each_stimulus():
    stimuli = [checks.Stimulus(1.0, "face", 1), checks.Stimulus(4.0, "voice", -1)]
    toward = [(t / 50, -0.2, math.radians(10 if 1.3 < t / 50 < 4.2 else 0)) for t in range(350)]
    toward = [(t, p, y if t < 4.3 else math.radians(-5)) for t, p, y in toward]
    result = checks.check_social(toward, stimuli)
    assert result.verdict == checks.PASSED and result.figures["turned toward"] == "2"
    assert checks.check_social(_still(-11, 0, end=7), stimuli).verdict == checks.FAILED
    assert checks.check_social(toward, []).verdict == checks.FAILED


def test_stimuli_onsets_sides_and_the_sound_sign():
    faces = [(1.0 + i / 10, 100.0, True, 1.5) for i in range(10)] + [(5.0, 320.0, True, 1.5)]
    voices = [(3.0, 40.0), (3.1, 40.0)]
    found = stimuli_from(faces, voices, 0.0, 10.0, 640.0, sound_sign=-1.0)
    assert [(s.time_s, s.kind, s.side) for s in found] == [(1.0, "face", 1), (3.0, "voice", -1)]
    assert stimuli_from([], voices, 0.0, 10.0, 640.0, sound_sign=1.0)[0].side == 1


def test_seeking_expects_2_exactly_when_a_face_qualified():
    held = [(2.0 + i / 10, True, 1.2) for i in range(5)]
    assert checks.check_seeking(2, 2.5, held, 2.0, 0.3, 0.0).verdict == checks.PASSED
    assert checks.check_seeking(3, 2.5, held, 2.0, 0.3, 0.0).verdict == checks.FAILED
    far = [(2.0 + i / 10, True, 4.0) for i in range(30)]
    averted = [(2.0 + i / 10, False, 1.0) for i in range(30)]
    assert checks.check_seeking(3, 30.0, far + averted, 2.0, 0.3, 0.0).verdict == checks.PASSED
    assert checks.check_seeking(2, 30.0, far + averted, 2.0, 0.3, 0.0).verdict == checks.FAILED
    assert checks.check_seeking(None, None, [], 2.0, 0.3, 0.0).verdict == checks.FAILED
    # A face published after the result does not count for the search.
    assert checks.check_seeking(3, 1.0, held, 2.0, 0.3, 0.0).verdict == checks.PASSED


def test_random_faces_are_clearly_qualifying_or_clearly_not():
    rng = random.Random(5)
    episodes = [random_episode(rng, i) for i in range(500)]
    faces = [e.face for e in episodes if e.face]
    voices = [e.voice_left_deg for e in episodes if e.voice_left_deg is not None]
    assert len(faces) > 100 and len(voices) > 100
    engaged = [f for f in faces if f.mutual_gaze and f.depth_m <= 2.0]
    assert engaged and all(f.depth_m <= 1.5 for f in engaged)
    assert all(e.duration_s >= 1.0 for e in episodes)  # an engaged face is held past seekConfirmation
    assert any(v > 0 for v in voices) and any(v < 0 for v in voices)


def test_scripted_plan_per_mode():
    assert scripted_stimulus("seeking", 1.0) is None
    assert scripted_stimulus("seeking", 2.5).face == SEEK_FACE
    sides = {scripted_stimulus("social", t).face.x_frac < 0.5 for t in (0.5, 5.0)}
    assert sides == {True, False}
    assert scripted_stimulus("social", 2.7).voice_left_deg > 0 > scripted_stimulus("social", 7.2).voice_left_deg
    assert all(scripted_stimulus(m, 3.0) is None for m in ("disabled", "location", "scanning"))


def test_report_is_erased_and_holds_one_block_per_mode(tmp_path):
    path = tmp_path / "overtAttentionTestOutput.dat"
    path.write_text("old run\n")
    start_report(path, ["platform: simulator"])
    results = [checks.ModeResult("disabled", checks.PASSED, {"x": "1"}),
               checks.ModeResult("social", checks.SKIPPED, notes=["set to false"])]
    for result in results:
        append_block(path, result)
    finish_report(path, results)
    text = path.read_text()
    assert "old run" not in text
    assert "[disabled] PASSED\n  x: 1\n" in text and "[social] SKIPPED\n  note: set to false\n" in text
    assert text.rstrip().endswith("summary: 1 passed, 0 failed, 1 skipped")


def test_pose_from_odometry_and_the_initial_pose():
    rng = random.Random(8)
    for _ in range(50):
        initial = (rng.uniform(-5, 5), rng.uniform(-5, 5), rng.uniform(-math.pi, math.pi))
        odom_start = (rng.uniform(-5, 5), rng.uniform(-5, 5), rng.uniform(-math.pi, math.pi))
        assert compose_from_start(initial, odom_start, odom_start) == pytest.approx(initial)
        # One metre forward in the odometry frame's start heading is one metre along the initial heading.
        forward = (odom_start[0] + math.cos(odom_start[2]), odom_start[1] + math.sin(odom_start[2]), odom_start[2] + 0.5)
        x, y, theta = compose_from_start(initial, odom_start, forward)
        assert (x, y) == pytest.approx((initial[0] + math.cos(initial[2]), initial[1] + math.sin(initial[2])))
        assert math.cos(theta - initial[2] - 0.5) == pytest.approx(1.0)
    assert yaw_from_quaternion(0, 0, math.sin(0.4), math.cos(0.4)) == pytest.approx(0.8)
