"""Social and seeking modes through the NAOqi shell over the real protocol, judged on the ground truth.

Faces reach the shell as ALFaceDetection's ``FaceDetected`` angles (distance and mutual gaze from
ALPeoplePerception and ALGazeAnalysis), voices as ``SoundLocated``; the world runs in real time
from the moment the mode is set. Thresholds are the ROS tests' (``tests/ros/test_social_ros.py``,
``tests/ros/test_seeking_ros.py``).
"""

from __future__ import annotations

import contextlib
import math
from typing import Iterator

import pytest

from naoqi_harness import NaoqiRun, person, wait_until


@contextlib.contextmanager
def scenario_run(scenario: str, mode: str, until_s: float) -> Iterator[NaoqiRun]:
    """The scenario started with ``mode`` set, run until ``until_s`` of simulation time."""
    run = NaoqiRun(scenario)
    try:
        assert run.oa.setMode(mode, 0.0, 0.0, 0.0) == 1
        run.start_world()
        run.wait_sim(until_s)
        yield run
    finally:
        run.close()


@pytest.fixture(scope="module")
def one_person():
    with scenario_run("one_person", "social", 6.0) as run:
        yield run


def test_social_attends_a_face_and_mutual_gaze_gives_success(one_person):
    truths = one_person.truths
    centred = [t["stamp_s"] for t in truths if person(t, "amara")["angle_from_axis_rad"] < math.radians(3.0)]
    assert centred, "the face was never within 3 deg of the optical axis\n" + one_person.logs()
    last_second = [math.degrees(person(t, "amara")["angle_from_axis_rad"]) for t in truths if t["stamp_s"] >= 5.0]
    print(f"one person: face within 3 deg from {centred[0]:.2f} s; last second within {max(last_second):.2f} deg")
    assert centred[0] < 3.0 and max(last_second) < 3.0
    assert one_person.mode() == ("social", 2)
    gaze = [c for c in one_person.calls("ALMemory") if c["method"] == "getListData"
            and any("IsLookingAtRobot" in k for k in c["args"][0])]
    assert gaze, "mutual gaze was not read from ALGazeAnalysis's IsLookingAtRobot"


@pytest.fixture(scope="module")
def behind():
    with scenario_run("person_behind", "social", 12.0) as run:
        yield run


def test_a_voice_from_behind_turns_the_head_toward_it_as_heard_and_not_the_base(behind):
    # As over ROS (tests/ros/test_social_ros.py), D5.3's case 3: the head turns toward the voice as
    # the two microphones hear it (45 deg: they cannot tell front from back) and stays; the base
    # does not move for a single burst (the back search is an option, off by default).
    onset_s = 3.0  # person_behind.yaml: amara speaks from 3 s on
    truths = behind.truths
    assert not any(person(t, "amara")["face_visible"] for t in truths if t["stamp_s"] <= onset_s)
    headings = [abs(math.degrees(t["base_heading_unwrapped_rad"])) for t in truths if t["stamp_s"] <= 9.0]
    yaws = [math.degrees(t["head"]["yaw_rad"]) for t in truths if onset_s + 1.5 <= t["stamp_s"] <= 8.5]
    print(f"person behind: heading within {max(headings):.2f} deg up to 9 s, "
          f"head yaw {min(yaws):.1f}..{max(yaws):.1f} deg from {onset_s + 1.5:.1f} s")
    assert max(headings) < 0.5, behind.logs()
    assert min(yaws) > 35.0 and max(yaws) < 60.0


def seek(scenario: str, request: str, limit_s: float):
    """Seek in a scenario started with the request: ((state, value), simulation time, final truth)."""
    run = NaoqiRun(scenario)
    try:
        assert run.oa.setMode(request, 0.0, 0.0, 0.0) == 1
        run.start_world()
        wait_until(lambda: run.mode()[1] in (2, 3), limit_s, f"no seeking result; mode {run.mode()}\n" + run.logs(), 0.1)
        return run.mode(), run.sim_now(), run.truth()
    finally:
        run.close()


def test_seeking_finds_a_person_behind():
    (state, value), at_s, truth = seek("person_behind", "seeking", 40.0)
    amara = person(truth, "amara")
    print(f"seeking, person behind: ({state}, {value}) at {at_s:.2f} s, face {math.degrees(amara['angle_from_axis_rad']):.2f} deg "
          f"from the axis")
    assert (state, value) == ("seeking", 2)
    assert amara["face_visible"]


def test_seeking_fails_in_an_empty_room():
    (state, value), at_s, truth = seek("empty_room", "seek", 45.0)
    heading_deg = math.degrees(truth["base_heading_unwrapped_rad"])
    print(f"seeking, empty room: ({state}, {value}) at {at_s:.2f} s; base turned {heading_deg:.1f} deg in all")
    assert (state, value) == ("seeking", 3)
    assert abs(heading_deg) >= 270.0  # it looked all round


def test_scanning_shifts_gaze_over_the_camera_images_and_reports_a_visitor():
    """Scanning reads ALVideoDevice's images: the head moves between salient places; amara looks at the robot."""
    with scenario_run("one_person", "scanning", 8.0) as run:
        heads = {(round(t["head"]["pitch_rad"], 2), round(t["head"]["yaw_rad"], 2)) for t in run.truths}
        images = [c for c in run.calls("ALVideoDevice") if c["method"] == "getImageRemote"]
        moves = [c for c in run.calls("ALMotion") if c["method"] == "angleInterpolation"]
        state = run.mode()
        print(f"scanning: {len(images)} images read, {len(moves)} head goals, {len(heads)} distinct head poses; {state}")
        assert len(images) >= 30 and len(moves) >= 2 and len(heads) >= 10
        assert state == ("scanning", 2)
