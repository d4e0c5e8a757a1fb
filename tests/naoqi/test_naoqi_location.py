"""The NAOqi shell over the real protocol: location, disabled, the service and its signal, the exit.

One stand-in NAOqi (``one_person``, real time) and one ``overt-attention naoqi`` for the module,
driven through the ``OvertAttention`` service from a qi client and judged on the world's ground truth.
"""

from __future__ import annotations

import math
import time

import numpy as np
import pytest

from overt_attention.modes.base import CENTRE_POSE
from overt_attention.naoqi import conversions as conv
from overt_attention.naoqi.shell import DIAGNOSTICS_KEY, SUMMARY_KEY

from naoqi_harness import NaoqiRun, axis_miss_deg, person, wait_until

GREEN_BOX_M = (3.2, -1.6, 0.35)  # one_person.yaml's box, at its centre


@pytest.fixture(scope="module")
def run():
    r = NaoqiRun("one_person")
    r.start_world()
    yield r
    r.close()


def head_of(truth: dict):
    return truth["head"]["pitch_rad"], truth["head"]["yaw_rad"]


def settle(run: NaoqiRun, timeout_s: float = 6.0, window_s: float = 0.4) -> dict:
    """Wait until the head has not moved (1e-4 rad) for ``window_s``; the ground truth then."""
    history = []

    def still() -> bool:
        truth = run.truth()
        history.append((time.monotonic(), head_of(truth), truth))
        recent = [h for t, h, _ in history if t >= history[-1][0] - window_s]
        return history[-1][0] - history[0][0] >= window_s and len(recent) >= 3 and \
            np.ptp(np.array(recent), axis=0).max() < 1e-4
    wait_until(still, timeout_s, "the head did not settle\n" + run.logs(), period_s=0.05)
    return history[-1][2]


def random_points(seed: int, count: int):
    """Points in front of the robot in the room, within the head's reach without a base turn."""
    rng = np.random.default_rng(seed)
    return [(float(rng.uniform(1.5, 3.5)), float(rng.uniform(-1.2, 1.2)), float(rng.uniform(0.6, 1.8)))
            for _ in range(count)]


def test_location_puts_the_camera_axis_through_the_point_within_half_a_degree(run):
    face = tuple(person(run.truth(), "amara")["face_centre_m"])
    targets = [("face", face), ("green box", GREEN_BOX_M)] + [(f"point {i}", p) for i, p in enumerate(random_points(17, 3))]
    misses = []
    for name, point in targets:
        assert run.oa.setMode("location", *point) == 1
        truth = settle(run)
        miss = axis_miss_deg(truth, point)
        misses.append(miss)
        print(f"location {name} {tuple(round(v, 3) for v in point)}: axis {miss:.3f} deg from it "
              f"(head pitch {math.degrees(truth['head']['pitch_rad']):.2f}, yaw {math.degrees(truth['head']['yaw_rad']):.2f} deg)")
    assert max(misses) < 0.5, run.logs()
    assert run.mode() == ("location", -1)


def test_basic_awareness_is_paused_while_the_shell_drives_the_head(run):
    truth = run.truth()
    assert truth["awareness_head_moves"] == 0
    methods = [c["method"] for c in run.calls("ALBasicAwareness")]
    assert "pauseAwareness" in methods and "resumeAwareness" not in methods


def test_disabled_centres_the_head_and_keeps_it_still(run):
    assert run.oa.setMode("location", *GREEN_BOX_M) == 1
    settle(run)
    assert run.oa.setMode("disabled", 0.0, 0.0, 0.0) == 1
    truth = settle(run)
    pitch, yaw = head_of(truth)
    print(f"disabled: head at pitch {math.degrees(pitch):.3f}, yaw {math.degrees(yaw):.3f} deg")
    assert abs(pitch - CENTRE_POSE.pitch_rad) < math.radians(0.5) and abs(yaw - CENTRE_POSE.yaw_rad) < math.radians(0.5)
    assert run.mode() == ("disabled", 0)
    before = len([c for c in run.calls("ALMotion") if c["method"] in ("angleInterpolation", "setAngles", "moveTo", "move")])
    time.sleep(1.5)
    after = len([c for c in run.calls("ALMotion") if c["method"] in ("angleInterpolation", "setAngles", "moveTo", "move")])
    assert after == before, "disabled mode sent motion commands"
    assert head_of(run.truth()) == pytest.approx((pitch, yaw), abs=1e-4)


def test_set_mode_answers_like_the_ros_service_and_get_mode_reports_the_pair(run):
    assert run.oa.setMode("disabled", 0.0, 0.0, 0.0) == 1
    wait_until(lambda: run.mode() == ("disabled", 0), 2.0, "not disabled")
    assert run.oa.setMode("nonsense", 0.0, 0.0, 0.0) == 0
    assert run.oa.setMode("location", math.nan, 0.0, 1.0) == 0
    assert run.oa.setMode("location", math.inf, 0.0, 1.0) == 0
    assert run.oa.setMode("", 0.0, 0.0, 0.0) == 0
    assert run.mode() == ("disabled", 0), "a refused request changed the mode"
    assert run.oa.setMode("seek", 0.0, 0.0, 0.0) == 1  # the design's alias
    wait_until(lambda: run.mode() == ("seeking", 1), 2.0, f"seeking not reported: {run.mode()}")
    assert run.oa.setMode("disabled", 0.0, 0.0, 0.0) == 1
    wait_until(lambda: run.mode() == ("disabled", 0), 3.0, "not disabled again")


def test_mode_changed_is_raised_for_every_change_in_order(run):
    start = time.monotonic()
    assert run.oa.setMode("location", *GREEN_BOX_M) == 1
    wait_until(lambda: any(s[1:] == ("location", -1) for s in run.signals if s[0] >= start), 2.0, "no signal")
    assert run.oa.setMode("disabled", 0.0, 0.0, 0.0) == 1
    wait_until(lambda: any(s[1:] == ("disabled", 0) for s in run.signals if s[0] >= start), 2.0, "no signal")
    seen = [(state, value) for t, state, value in run.signals if t >= start]
    print(f"modeChanged: {seen}")
    assert seen == [("location", -1), ("disabled", 0)]
    assert all(isinstance(v, int) for _, v in seen)


def diagnostics(run: NaoqiRun) -> dict:
    """The shell's health report in ALMemory, by entry name: (level, message, values)."""
    memory = run.session.service("ALMemory")
    return {name: (level, message, dict(values)) for level, name, message, values in memory.getData(DIAGNOSTICS_KEY)}


def test_the_health_report_is_in_almemory(run):
    wait_until(lambda: DIAGNOSTICS_KEY in run.session.service("ALMemory").getDataListName(), 3.0, "no health report")
    report = diagnostics(run)
    level, message, values = report["overtAttention: control loop"]
    print(f"health: {run.session.service('ALMemory').getData(SUMMARY_KEY)}")
    assert level == 0 and message == "running" and float(values["loop rate achieved (Hz)"]) > 3.0
    assert report["overtAttention: input JointStates"][0] == 0
    assert float(report["overtAttention: input JointStates"][2]["rate (Hz)"]) > 20.0


def test_faces_nobody_could_see_are_refused_and_the_shell_goes_on(run):
    """Values written into FaceDetected by another client (ALMemory lets any client write) are checked."""
    assert run.oa.setMode("location", *GREEN_BOX_M) == 1  # amara out of view: the detector writes nothing
    settle(run)
    memory = run.session.service("ALMemory")

    def refused() -> int:
        return int(diagnostics(run)["overtAttention: input FaceDetection"][2]["refused"])

    outside = [[[0, 1.2, 0.0, 0.1, 0.1], [9]], []]  # 69 deg off the axis: outside the camera's image
    many = [[[0, 0.01 * i, 0.0, 0.1, 0.1], [i]] for i in range(60)] + [[]]
    problems = []
    for n, (infos, expected) in enumerate(((outside, "outside"), (many, "60 faces"))):
        before = refused()
        memory.insertData(conv.FACE_DETECTED_KEY, [[1000 + n, 0], infos, [0.0] * 6, [0.0] * 6, 0])
        wait_until(lambda: refused() > before, 3.0, f"not refused: {diagnostics(run)['overtAttention: input FaceDetection']}")
        problems.append(diagnostics(run)["overtAttention: input FaceDetection"][2]["last problem"])
        assert expected in problems[-1]
    memory.insertData(conv.FACE_DETECTED_KEY, "not a face")
    print(f"refused: {problems}")
    time.sleep(0.5)
    assert run.shell.popen.poll() is None
    assert run.oa.setMode("location", *random_points(5, 1)[0]) == 1
    assert axis_miss_deg(settle(run), random_points(5, 1)[0]) < 0.5, "the shell no longer works after the refusals"


def test_on_exit_the_base_stops_the_head_centres_and_awareness_resumes(run):
    assert run.oa.setMode("location", *GREEN_BOX_M) == 1
    settle(run)
    stop_s = time.monotonic()
    code = run.stop_shell()
    assert code == 0, run.logs()
    motion = run.calls("ALMotion")
    resumed = [c for c in run.calls("ALBasicAwareness") if c["method"] == "resumeAwareness"]
    assert len(resumed) == 1, "ALBasicAwareness was not resumed once"
    centring = [c for c in motion if c["method"] == "angleInterpolation"][-1]
    final = (centring["args"][1][0][-1], centring["args"][1][1][-1])  # angleLists' last pitch, yaw
    assert final == pytest.approx((CENTRE_POSE.pitch_rad, CENTRE_POSE.yaw_rad), abs=1e-6)
    assert any(c["method"] == "stopMove" for c in motion)
    assert centring["t"] < resumed[0]["t"], "awareness resumed before the head was centred"
    # The head reached the centre before ALBasicAwareness took it over again (it looks around then).
    wait_until(lambda: run.truth()["awareness_head_moves"] > 0, 5.0, "awareness did not move the head after resuming")
    during = [head_of(t) for t in run.truths if t["wall_s"] >= stop_s]
    centred = [h for h in during if abs(h[0] - CENTRE_POSE.pitch_rad) < math.radians(0.5) and abs(h[1]) < math.radians(0.5)]
    assert centred, f"the head was never centred on exit: {during[:: max(1, len(during) // 10)]}"
    for service in ("ALFaceDetection", "ALPeoplePerception", "ALGazeAnalysis", "ALSoundLocalization", "ALVideoDevice"):
        methods = [c["method"] for c in run.calls(service)]
        assert "unsubscribe" in methods, f"{service} was not unsubscribed: {methods}"
    assert "OvertAttention" not in [s["name"] for s in run.session.services()]


def test_location_with_the_head_streamed_by_set_angles():
    run = NaoqiRun("one_person", "--head-command", "stream")
    try:
        run.start_world()
        face = tuple(person(run.truth(), "amara")["face_centre_m"])
        misses = []
        for point in (GREEN_BOX_M, face):
            assert run.oa.setMode("location", *point) == 1
            misses.append(axis_miss_deg(settle(run), point))
        methods = [c["method"] for c in run.calls("ALMotion")]
        print(f"streamed: misses {[round(m, 3) for m in misses]} deg; {methods.count('setAngles')} setAngles calls, "
              f"{methods.count('angleInterpolation')} angleInterpolation")
        assert max(misses) < 0.5, run.logs()
        assert methods.count("setAngles") >= 10 and methods.count("angleInterpolation") == 0
    finally:
        run.close()
