"""Social mode over a real master: the node process and the simulator node, judged on the ground truth.

Each test starts one ``overt-attention node`` (``_platform:=simulator`` on ``/use_sim_time``) and
then one ``overt-attention sim SCENARIO``, drives the node through ``/overtAttention/set_mode`` as
the behaviour controller does, and judges what happened in simulation time: the simulator's ground
truth (at 50 Hz) says where the head looked, the status and the head goals are stamped with the
simulation clock. The thresholds are those of the in-process version (``tests/unit/test_social_world.py``).

Social mode reads no camera image, so the node's camera topic is remapped to an unused name and
``faceImageSize`` gives the face node's image size: the simulator then renders nothing (the camera
path is checked in ``test_sim_e2e.py``).

The world runs in real time, as it does around the robot. The node computes in wall time, so a
faster world would shrink its budget per simulated second: at twice real time, with one core
kept busy by another process, the walker's largest error went above 3 degrees in 3 of 12 runs
(a node late by 0.2 s is 0.4 s of the person's walk); in real time it stayed below 1.9 degrees
in 7 of 7.
"""

from __future__ import annotations

import json
import math
import statistics
import threading
import time
from typing import List, Optional, Tuple

import pytest

from overt_attention.settings.config import load_config
from overt_attention.perception.geometry import CAMERAS, axis_miss_angle_rad, world_to_base
from overt_attention.sim.scenario import load_scenario
from overt_attention.types import HeadPose, RobotPose

from conftest import Process, overt_attention, wait_until

pytestmark = pytest.mark.ros

#: Simulation seconds per wall second: real time, the node's CPU budget on the robot.
REAL_TIME_FACTOR = 1.0
GROUND_TRUTH_RATE_HZ = 50.0
CONFIG = load_config(overrides={"platform": "simulator"})
TOPICS = CONFIG.topics
CAMERA = CAMERAS[CONFIG.camera]
NODE_ARGS = ("_platform:=simulator", "_verboseMode:=true", "_faceImageSize:=320x240",
             f"{TOPICS.camera}:=/overtAttention/sim/camera_not_read")
#: Median lag of the node's clock behind the simulator's at a head goal (four simulator steps).
#: The node's clock may trail the simulator's by a tick or two (50 Hz) on a loaded machine.
MAX_NODE_LAG_S = 0.05


class SimClock:
    """The latest ``/clock`` value seen by this process (the simulation time of an arrival)."""

    def __init__(self, rospy) -> None:
        from rosgraph_msgs.msg import Clock

        self.now_s = 0.0
        self._sub = rospy.Subscriber("/clock", Clock, self._on_clock, queue_size=10)

    def _on_clock(self, msg) -> None:
        self.now_s = max(self.now_s, msg.clock.to_sec())

    def close(self) -> None:
        self._sub.unregister()


class Recorder:
    """Every message of a topic with the simulation time it arrived at."""

    def __init__(self, rospy, topic: str, msg_type, clock: SimClock) -> None:
        self._lock = threading.Lock()
        self._clock = clock
        self.messages: List[Tuple[float, object]] = []
        self._sub = rospy.Subscriber(topic, msg_type, self._on_message, queue_size=100)

    def _on_message(self, msg) -> None:
        with self._lock:
            self.messages.append((self._clock.now_s, msg))

    def all(self) -> List[Tuple[float, object]]:
        with self._lock:
            return list(self.messages)

    def close(self) -> None:
        self._sub.unregister()


class SimRun:
    """One node and one simulator of ``scenario`` on a fresh simulation clock."""

    def __init__(self, rospy, scenario: str, *node_params: str) -> None:
        from geometry_msgs.msg import Twist
        from std_msgs.msg import String

        from control_msgs.msg import FollowJointTrajectoryActionGoal
        from overt_attention.ros.debug_topics import EVENTS_TOPIC
        from overt_attention.ros.messages import AttentionEvent, Status, setMode

        self.scenario = load_scenario(scenario)
        rospy.set_param("/use_sim_time", True)
        # The node first, so that it is in the requested mode from the first simulated instants.
        self.node = Process(f"node-{self.scenario.name}", overt_attention("node", *NODE_ARGS, *node_params))
        rospy.wait_for_service("/overtAttention/set_mode", timeout=30)
        self.clock = SimClock(rospy)
        self.truth = Recorder(rospy, "/overtAttention/sim/ground_truth", String, self.clock)
        self.status = Recorder(rospy, "/overtAttention/mode", Status, self.clock)
        self.goals = Recorder(rospy, TOPICS.head + "/goal", FollowJointTrajectoryActionGoal, self.clock)
        self.wheels = Recorder(rospy, TOPICS.wheels, Twist, self.clock)
        self.events = Recorder(rospy, EVENTS_TOPIC, AttentionEvent, self.clock)
        self.sim = Process(f"sim-{self.scenario.name}", overt_attention(
            "sim", scenario, "--real-time-factor", str(REAL_TIME_FACTOR),
            "--ground-truth-rate", str(GROUND_TRUTH_RATE_HZ)))
        self.set_mode = rospy.ServiceProxy("/overtAttention/set_mode", setMode)
        wait_until(lambda: self.truth.all(), 60, f"the simulator of {scenario} published no ground truth")
        self.wall_start_s, self.sim_start_s = time.monotonic(), self.clock.now_s
        self.factor = math.nan

    def request(self, state: str) -> float:
        """``set_mode(state)`` as the behaviour controller calls it; returns the simulation time of the call."""
        at_s = self.clock.now_s
        assert self.set_mode(state=state).mode_set_success == 1
        return at_s

    def run_until(self, t_s: float) -> None:
        """Wait until the simulation clock passes ``t_s`` (and the ground truth of that instant is in)."""
        wait_until(lambda: self.truths() and self.truths()[-1]["stamp_s"] >= t_s,
                   (t_s - self.clock.now_s) / (0.25 * REAL_TIME_FACTOR) + 30,
                   f"simulation time did not reach {t_s:.1f} s")

    def truths(self) -> List[dict]:
        return [json.loads(m.data) for _, m in self.truth.all()]

    def statuses(self) -> List[Tuple[float, str, int]]:
        return [(t, m.state, m.value) for t, m in self.status.all()]

    def goal_poses(self) -> List[Tuple[float, HeadPose]]:
        """Each head goal the node sent: its send time (simulation) and its final (pitch, yaw)."""
        out = []
        for _, msg in self.goals.all():
            names = list(msg.goal.trajectory.joint_names)
            final = msg.goal.trajectory.points[-1].positions
            out.append((msg.header.stamp.to_sec(),
                        HeadPose(final[names.index("HeadPitch")], final[names.index("HeadYaw")])))
        return out

    def target_changes(self) -> List[Tuple[float, str, str]]:
        """(simulation time of the decision, target id, reason) of the node's ``target_changed`` events."""
        return [(m.header.stamp.to_sec(), m.target_id, m.reason) for _, m in self.events.all()
                if m.kind == "target_changed"]

    def node_lag_s(self) -> List[float]:
        """How far the node's clock trailed the simulator's when each head goal arrived here."""
        return [arrived - msg.header.stamp.to_sec() for arrived, msg in self.goals.all()]

    def close(self) -> None:
        wall_s = time.monotonic() - self.wall_start_s
        self.factor = (self.clock.now_s - self.sim_start_s) / wall_s if wall_s > 0 else math.nan
        self.set_mode.close()
        for recorder in (self.truth, self.status, self.goals, self.wheels, self.events):
            recorder.close()
        self.clock.close()
        node_code, sim_code = self.node.stop(), self.sim.stop()
        lags = sorted(self.node_lag_s()) or [math.nan]
        print(f"\n{self.scenario.name}: {self.factor:.2f}x real time (asked {REAL_TIME_FACTOR}); at the {len(lags)} "
              f"head goals the node's clock was behind the simulator's by median {1000 * lags[len(lags) // 2]:.0f} ms, "
              f"95th percentile {1000 * lags[int(0.95 * (len(lags) - 1))]:.0f} ms (as seen from the test process)")
        assert node_code == 0, self.node.log()
        assert sim_code == 0, self.sim.log()
        assert lags[len(lags) // 2] <= MAX_NODE_LAG_S, "the node did not keep up with the simulation"


def finished_run(rospy, scenario: str, state: str, until_s: float, *node_params: str) -> SimRun:
    """Run ``scenario`` with the node in ``state`` (requested at once) until ``until_s`` of simulation time."""
    run = SimRun(rospy, scenario, *node_params)
    try:
        run.mode_s = run.request(state)
        run.run_until(until_s)
    finally:
        run.close()
    return run


@pytest.fixture(autouse=True, scope="module")
def wall_clock_afterwards(ros_client):
    yield
    ros_client.set_param("/use_sim_time", False)


def person(truth: dict, name: str) -> dict:
    return next(p for p in truth["people"] if p["name"] == name)


def aimed_at(truth: dict, pose: HeadPose, limit_deg: float = 4.0) -> Optional[str]:
    """The person whose face a head pose puts within ``limit_deg`` of the optical axis (ground truth)."""
    robot = truth["robot"]
    base = RobotPose(0.0, robot["x_m"], robot["y_m"], math.radians(robot["theta_deg"]))
    misses = {p["name"]: math.degrees(axis_miss_angle_rad(pose, CAMERA, world_to_base(p["face_centre_m"], base)))
              for p in truth["people"]}
    name = min(misses, key=misses.get)
    return name if misses[name] <= limit_deg else None


def truth_at(truths: List[dict], t_s: float) -> dict:
    """The last ground truth at or before ``t_s``."""
    before = [g for g in truths if g["stamp_s"] <= t_s]
    return before[-1] if before else truths[0]


@pytest.fixture(scope="module")
def group(ros_client):
    return finished_run(ros_client, "group_of_three", "social", 4.0)


@pytest.fixture(scope="module")
def walker(ros_client):
    return finished_run(ros_client, "walker", "social", 22.0)


@pytest.fixture(scope="module")
def behind(ros_client):
    return finished_run(ros_client, "person_behind", "social", 9.0)


@pytest.fixture(scope="module")
def visitor(ros_client):
    return finished_run(ros_client, "social_visitor", "social", 4.5)


@pytest.fixture(scope="module")
def quiet_group(ros_client):
    return finished_run(ros_client, "social_quiet_group", "social", 20.0)


def test_group_of_three_head_reaches_the_speaker_within_1s_of_speech_onset(group):
    onset_s = group.scenario.person("kofi").speaks[0][0]  # 1.0 s
    assert group.mode_s < onset_s - 0.3, f"social mode set at {group.mode_s:.2f} s, too late for the onset at {onset_s} s"
    truths = group.truths()
    at_onset = truth_at(truths, onset_s)
    assert person(at_onset, "kofi")["angle_from_axis_deg"] > 10.0, "the head must be elsewhere when kofi starts"
    reached = [g["stamp_s"] for g in truths
               if g["stamp_s"] >= onset_s and person(g, "kofi")["angle_from_axis_deg"] < 5.0]
    assert reached, "the head never reached the speaker"
    print(f"speaker reached {reached[0] - onset_s:.2f} s after speech onset "
          f"(was {person(at_onset, 'kofi')['angle_from_axis_deg']:.1f} deg away)")
    decisions = [f"{t:.3f} {target}: {reason}" for t, target, reason in group.target_changes() if t <= reached[0]]
    assert reached[0] - onset_s <= 1.0, "the node's decisions up to the reach:\n" + "\n".join(decisions)
    stays = [person(g, "kofi")["angle_from_axis_deg"] for g in truths if reached[0] + 0.2 <= g["stamp_s"] <= onset_s + 3.0]
    assert len(stays) >= 0.9 * GROUND_TRUTH_RATE_HZ * (onset_s + 2.8 - reached[0])
    assert max(stays) < 5.0, "the head left the speaker while they spoke"


def test_walker_stays_within_3_deg_of_the_image_centre(walker):
    visible_since = None
    errors = []
    for g in walker.truths():
        amara = person(g, "amara")
        if not amara["face_visible"]:
            visible_since = None
            continue
        visible_since = g["stamp_s"] if visible_since is None else visible_since
        if g["stamp_s"] - visible_since >= 1.0 and amara["walking"]:  # tracking, after (re)acquisition
            errors.append(amara["angle_from_axis_deg"])
    print(f"walker: {len(errors)} samples while tracked, median {statistics.median(errors):.2f} deg, "
          f"max {max(errors):.2f} deg from the optical axis")
    assert len(errors) >= 10.0 * GROUND_TRUTH_RATE_HZ  # ~10 s of tracking
    assert max(errors) <= 3.0
    assert statistics.median(errors) <= 1.5


def test_voice_from_behind_heard_once_turns_the_head_and_not_the_base(behind):
    # Issue 14 (D5.3's case 3): the head turns toward the voice as heard (45 deg: two microphones
    # cannot tell front from back) and stays; the back search is an option, off by default.
    onset_s = behind.scenario.person("amara").speaks[0][0]  # 3.0 s
    truths = behind.truths()
    assert not any(person(g, "amara")["face_visible"] for g in truths if g["stamp_s"] <= onset_s), \
        "the person behind must not be in view before they speak"
    turns = [(t, m.angular.z) for t, m in behind.wheels.all() if m.angular.z != 0.0]
    headings = [abs(g["robot"]["theta_deg"]) for g in truths]
    yaws = [g["head"]["yaw_deg"] for g in truths if onset_s + 1.5 <= g["stamp_s"] <= 8.5]
    print(f"person behind: {len(turns)} base turn commands, heading within {max(headings):.2f} deg, "
          f"head yaw {min(yaws):.1f}..{max(yaws):.1f} deg from {onset_s + 1.5:.1f} s")
    assert not turns and max(headings) < 0.5
    assert min(yaws) > 35.0 and max(yaws) < 60.0


def test_mutual_gaze_gives_success_within_half_a_second(visitor):
    gaze_from_s = visitor.scenario.person("amara").looks_at[0][0]  # 3.0 s
    statuses = [(t, value) for t, state, value in visitor.statuses() if state == "social"]
    assert statuses and statuses[0][0] < gaze_from_s - 1.0
    assert {value for t, value in statuses if t < gaze_from_s} == {-1}
    first_index = next(i for i, (t, value) in enumerate(statuses) if value == 2)
    first = statuses[first_index][0]
    print(f"(social, 2) {first - gaze_from_s:.3f} s after the visitor started to look (simulation time at arrival)")
    assert first - gaze_from_s <= 0.5
    # by arrival order: a -1 sent just before the first 2 can carry the same clock value
    after = [(round(t, 3), value) for t, value in statuses[first_index:]]
    assert all(value == 2 for t, value in after), f"the status left 2: {[sv for sv in after if sv[1] != 2][:5]} (first 2 at {first:.3f} s)"
    assert statuses[-1][0] >= gaze_from_s + 1.4
    assert person(visitor.truths()[-1], "amara")["mutual_gaze"]


def test_no_face_switch_faster_than_min_fixation(quiet_group):
    min_fixation_s = CONFIG.social.min_fixation_s
    assert min_fixation_s == pytest.approx(1.5)
    # (simulation time of the decision, face label), from the node's own target_changed events
    switches = [(t, target.split(" ", 1)[1]) for t, target, _ in quiet_group.target_changes()
                if target.startswith("face ")]
    gaps = [b[0] - a[0] for a, b in zip(switches, switches[1:])]
    print(f"quiet group: {len(switches)} switches {[(round(t, 2), n) for t, n in switches]}; "
          f"shortest fixation {min(gaps):.3f} s")
    assert len(switches) >= 5  # habituation keeps attention moving among the three
    assert min(gaps) >= min_fixation_s - 1e-6
    labels = {p.name: p.label for p in quiet_group.scenario.people}
    assert {label for _, label in switches} == set(labels.values())
    # ... and the head really went to each of them (ground truth of the camera, not only the decisions).
    centred = {p["name"] for g in quiet_group.truths() for p in g["people"] if p["angle_from_axis_deg"] < 3.0}
    assert centred == set(labels)
