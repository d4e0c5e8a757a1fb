"""Seeking over a real master: the node process and the simulator node, judged on the ground truth.

The same harness as ``test_social_ros.py`` (node first, then the simulator, in real time,
no camera rendering; every time is simulation time): a person behind-left found after the first
base turn and centred; an empty room reported as failure within 30 s, back at the start heading,
after a first search pre-empted by ``set_mode`` during its base turn; a face turned away, and a
person looking from 3 m who comes close only after the failure was reported (the 3 stays 3).
The in-process version is ``tests/unit/test_seeking_world.py``.
"""

from __future__ import annotations

import math
from typing import List, Optional, Tuple

import pytest

from test_social_ros import TOPICS, Recorder, SimRun, person, truth_at, wait_until

pytestmark = pytest.mark.ros

#: The longest a search may take (the original needed at least 84 s to fail).
MAX_SEARCH_S = 30.0
#: Simulation time a pre-emption may take to reach the wire (a few control ticks).
PREEMPT_S = 0.1


def from_result(values, result: int) -> list:
    """The status values from the first ``result`` on, in arrival order (a message sent just before
    it can carry the same clock value, so selecting by time would take it in)."""
    index = next(i for i, (t, v) in enumerate(values) if v == result)
    return [v for t, v in values[index:]]


@pytest.fixture(autouse=True, scope="module")
def wall_clock_afterwards(ros_client):
    yield
    ros_client.set_param("/use_sim_time", False)


def wait_for_result(run: SimRun, since_s: float, limit_s: float = 40.0) -> Tuple[int, float]:
    """The first seeking result (2 or 3) after ``since_s``: (value, simulation time of its arrival)."""
    def result() -> Optional[Tuple[int, float]]:
        return next(((v, t) for t, state, v in run.statuses() if t >= since_s and state == "seeking" and v in (2, 3)),
                    None)

    wait_until(lambda: result() is not None or run.clock.now_s > since_s + limit_s,
               limit_s / 0.5 + 30, "the search did not end")
    found = result()
    assert found is not None, f"no seeking result within {limit_s} s"
    return found


def seeking_values(run: SimRun, since_s: float) -> List[Tuple[float, int]]:
    return [(t, v) for t, state, v in run.statuses() if t >= since_s and state == "seeking"]


def turns(run: SimRun, since_s: float = 0.0) -> List[Tuple[float, float]]:
    """Base rotations the node sent (moveto: angle in rad) after ``since_s``."""
    return [(t, m.angular.z) for t, m in run.wheels.all() if t >= since_s and m.angular.z != 0.0]


class Search:
    """One finished run: the search's result, what the node sent, and the ground truth."""

    def __init__(self, rospy, scenario: str, *, settle_s: float = 2.0, after_s: float = 0.0) -> None:
        from overt_attention.ros.messages import face_detection_msg_file

        self.run = SimRun(rospy, scenario)
        self.faces = Recorder(rospy, TOPICS.face_detection, face_detection_msg_file, self.run.clock)
        try:
            self.mode_s = self.run.request("seek")
            self.result, self.result_s = wait_for_result(self.run, self.mode_s)
            self.run.run_until(max(self.result_s + settle_s, after_s))
        finally:
            self.faces.close()
            self.run.close()
        self.truths = self.run.truths()
        self.values = seeking_values(self.run, self.mode_s)
        print(f"{scenario}: ({'seeking'}, {self.result}) {self.result_s - self.mode_s:.2f} s after set_mode; "
              f"{len(turns(self.run))} base turn(s)")


@pytest.fixture(scope="module")
def behind(ros_client):
    return Search(ros_client, "person_behind")


@pytest.fixture(scope="module")
def facing_away(ros_client):
    return Search(ros_client, "seeking_facing_away")


@pytest.fixture(scope="module")
def late_visitor(ros_client):
    return Search(ros_client, "ros_seeking_late_visitor", after_s=38.0)


def test_a_person_behind_left_is_found_after_the_first_turn_and_centred(behind):
    assert behind.values[0][1] == 1
    assert behind.result == 2
    sent = turns(behind.run)
    assert len(sent) == 1 and sent[0][0] < behind.result_s  # found after the first base turn, before a second
    assert math.degrees(sent[0][1]) == pytest.approx(90.0, abs=1.0)
    assert set(from_result(behind.values, 2)) == {2}  # success is kept
    amara = person(behind.truths[-1], "amara")
    print(f"person behind: found {behind.result_s - sent[0][0]:.2f} s after the turn command; at the end "
          f"{amara['angle_from_axis_deg']:.2f} deg from the optical axis, heading "
          f"{behind.truths[-1]['robot']['theta_deg']:.1f} deg")
    assert amara["mutual_gaze"]
    assert amara["angle_from_axis_deg"] < 3.0  # centred on the person (ground truth)


def test_set_mode_pre_empts_the_search_then_an_empty_room_fails_within_30_s_at_the_start_heading(ros_client):
    from actionlib_msgs.msg import GoalID

    run = SimRun(ros_client, "empty_room")
    cancels = Recorder(ros_client, TOPICS.head + "/cancel", GoalID, run.clock)
    try:
        first_s = run.request("seek")
        wait_until(lambda: turns(run, first_s), 30, "the first search sent no base turn")
        turn_s = turns(run, first_s)[0][0]
        run.run_until(turn_s + 0.3)  # the base is turning, the head moves to the next sweep's first yaw
        moving = [g for g in run.truths() if g["stamp_s"] >= turn_s]
        assert abs(moving[-1]["robot"]["theta_deg"] - moving[0]["robot"]["theta_deg"]) > 1.0, "the base must be turning"
        preempt_s = run.request("social")
        run.run_until(preempt_s + 1.5)
        stops = [t for t, m in run.wheels.all() if t >= preempt_s and m.angular.z == 0.0]
        cancelled = [t for t, _ in cancels.all() if t >= preempt_s]
        social = [t for t, state, _ in run.statuses() if t >= preempt_s and state == "social"]
        after = [g for g in run.truths() if g["stamp_s"] >= preempt_s]
        still = [g for g in after if g["stamp_s"] >= preempt_s + 0.5]
        drift_deg = max(g["robot"]["theta_deg"] for g in still) - min(g["robot"]["theta_deg"] for g in still)
        head_drift_deg = max(g["head"]["yaw_deg"] for g in still) - min(g["head"]["yaw_deg"] for g in still)
        print(f"pre-empted {preempt_s - turn_s:.2f} s into the turn: stop sent after "
              f"{(stops[0] - preempt_s) if stops else math.nan:.3f} s, head goal cancelled after "
              f"{(cancelled[0] - preempt_s) if cancelled else math.nan:.3f} s, (social, -1) after "
              f"{(social[0] - preempt_s) if social else math.nan:.3f} s; base turned "
              f"{after[-1]['robot']['theta_deg'] - after[0]['robot']['theta_deg']:.2f} deg more, then drifted "
              f"{drift_deg:.3f} deg")
        assert stops and stops[0] - preempt_s <= PREEMPT_S, "the base was not stopped at once"
        assert cancelled and cancelled[0] - preempt_s <= PREEMPT_S, "the head goal was not cancelled at once"
        assert social and social[0] - preempt_s <= PREEMPT_S
        assert drift_deg < 0.2 and head_drift_deg < 0.2  # the robot stays where the pre-emption left it
        assert not turns(run, preempt_s), "no base turn after the pre-emption"

        # A new search from where the first one was stopped: the whole circle, and back.
        start = truth_at(run.truths(), run.clock.now_s)
        second_s = run.request("seek")
        result, result_s = wait_for_result(run, second_s)
        run.run_until(result_s + 1.0)
    finally:
        cancels.close()
        run.close()
    end = run.truths()[-1]
    values = seeking_values(run, second_s)
    sent = turns(run, second_s)
    heading_error = (end["robot"]["theta_deg"] - start["robot"]["theta_deg"] + 180.0) % 360.0 - 180.0
    print(f"empty room: (seeking, {result}) {result_s - second_s:.2f} s after set_mode (original: >= 84 s), "
          f"{len(sent)} base turns, {heading_error:+.2f} deg from the start heading, head yaw "
          f"{end['head']['yaw_deg']:+.2f} deg")
    assert result == 3
    assert result_s - second_s <= MAX_SEARCH_S
    assert len(sent) == 4
    assert abs(heading_error) < 5.0
    assert abs(end["head"]["yaw_deg"]) < 1.0
    assert {v for t, v in values if t < result_s} <= {1} and set(from_result(values, 3)) == {3}


def test_a_face_turned_away_gives_failure(facing_away):
    frames = [m for _, m in facing_away.faces.all()]
    assert frames, "the person's face must be detected at some point for the test to mean anything"
    assert not any(any(m.mutualGaze) for m in frames)
    assert facing_away.result == 3 and facing_away.result_s - facing_away.mode_s <= MAX_SEARCH_S
    assert 2 not in {v for _, v in facing_away.values}


def test_a_person_looking_from_3_m_gives_failure_and_coming_close_later_does_not_make_it_success(late_visitor):
    walk_s = late_visitor.run.scenario.person("amara").path.start_s
    before = [(t, m) for t, m in late_visitor.faces.all() if t < walk_s]
    assert any(any(m.mutualGaze) for _, m in before), "looking at the robot, but from 3 m"
    assert late_visitor.result == 3 and late_visitor.result_s - late_visitor.mode_s <= MAX_SEARCH_S
    assert late_visitor.result_s < walk_s
    # After the failure the person comes to 1.4 m in view, looking: a face that would qualify.
    close = [g for g in late_visitor.truths if g["stamp_s"] > late_visitor.result_s
             and person(g, "amara")["face_visible"] and person(g, "amara")["mutual_gaze"]
             and person(g, "amara")["distance_m"] < 2.0]
    late_faces = [m for t, m in late_visitor.faces.all() if t > walk_s and any(m.mutualGaze)]
    print(f"late visitor: {len(close)} ground-truth samples in view, looking, within 2 m after the failure; "
          f"{len(late_faces)} face messages with mutual gaze after {walk_s} s")
    assert len(close) >= 50 and late_faces
    assert set(from_result(late_visitor.values, 3)) == {3}
    assert late_visitor.values[-1][0] >= close[-1]["stamp_s"] - 0.2
