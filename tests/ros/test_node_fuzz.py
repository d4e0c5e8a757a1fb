"""A ROS-level fuzz of the running node with the stand-in robot (guarantees 1-4 over the wire).

For ``FUZZ_S`` seconds every input topic gets adversarial messages (NaN, inf, huge values, wrong
lengths, missing joints, 0x0 and 4K images, a wrong ``step``, 1,000 faces, labels changing every
message, stamps far in the future) at ten times its normal rate, each input from a process of its
own (``fuzz_publisher.py``), while a fifth process switches modes with wild requests at 100 a
second from four threads with persistent service connections. The rates reached are measured at
the publishers and at the node (its ``/diagnostics``) and printed; on a shared, loaded machine they
are asserted only loosely (a fuzz, not a benchmark). Asserted: the node stays alive, its loop keeps
ticking (``/diagnostics``), its status keeps coming, the service answers every call, no head goal
leaves the envelope, no base command exceeds its bound, the base is still after ``disabled``, and
a location request afterwards is served to within 0.5 deg. The figures are printed for the
closing note.
"""

from __future__ import annotations

import json
import math
import time

import pytest

from overt_attention.settings.config import DEFAULT_CONFIG_PATH, load_config
from overt_attention.control.safety import SafetyEnvelope

from conftest import REPO, VENV_BIN, Process, TopicWatcher, overt_attention, wait_until
from test_node_standin import miss_deg, wait_settled

pytestmark = pytest.mark.ros

TOPICS = load_config(DEFAULT_CONFIG_PATH).topics
FUZZ_S = 10.0
SEED = 11
PUBLISHER = str(REPO / "tests" / "ros" / "fuzz_publisher.py")
#: Normal rates (Hz): naoqi_driver's joint states, localisation, face detection, sound, the camera.
NORMAL_HZ = {"joints": 50.0, "pose": 20.0, "faces": 15.0, "sound": 10.0, "image": 30.0}
MODE_REQUESTS_HZ = 100.0
#: Roles on /diagnostics of each input.
ROLE = {"joints": "JointStates", "pose": "RobotPose", "faces": "FaceDetection", "sound": "SoundLocalization",
        "image": "Camera"}
#: A rate reached below this share of its target fails the test (the machine is shared: loose).
LOOSE_SHARE = 0.3


def count_violations(goals, commands) -> tuple:
    """(head goals outside the envelope, base commands beyond their bound or not a pure rotation)."""
    from overt_attention.ros import conversions as conv

    envelope = SafetyEnvelope()
    head = sum(bool(envelope.violations(conv.trajectory_from_goal_msg(g.goal, 0.0))) for g in goals)
    base = sum(abs(t.angular.z) > math.pi + 1e-9 or not math.isfinite(t.angular.z)
               or any((t.linear.x, t.linear.y, t.linear.z)) for t in commands)
    return head, base


def run_fuzzers() -> dict:
    """Start one publisher process per input and the mode storm; their JSON results by input."""
    targets = {name: 10 * hz for name, hz in NORMAL_HZ.items()}
    targets["storm"] = MODE_REQUESTS_HZ
    processes = {name: Process(f"fuzz-{name}", [str(VENV_BIN / "python"), PUBLISHER, name, str(rate), str(FUZZ_S),
                                               str(SEED + i)])
                 for i, (name, rate) in enumerate(targets.items())}
    results = {}
    for name, process in processes.items():
        try:
            process.popen.wait(FUZZ_S + 60)
        finally:
            code = process.stop()
        assert code == 0, process.log()[-3000:]
        results[name] = json.loads(process.log().strip().splitlines()[-1])
    return results


def node_input_rates(diagnostics, start: float, end: float) -> dict:
    """The highest rate the node reported for each input during the fuzz (its own measure)."""
    best = {name: 0.0 for name in ROLE}
    for msg in diagnostics.since(start):
        for status in msg.status:
            for name, role in ROLE.items():
                if status.name.endswith(f"input {role}"):
                    best[name] = max(best[name], float(dict((v.key, v.value) for v in status.values)["rate (Hz)"]))
    return best


def report_rates(results: dict, node_rates: dict) -> None:
    for name, result in results.items():
        normal = NORMAL_HZ.get(name, MODE_REQUESTS_HZ / 10)
        at_node = f", at the node up to {node_rates[name]:.0f} Hz" if name in node_rates else ""
        print(f"fuzz: {name:6s} target {result['target_hz']:5.0f} Hz, sent {result.get('sent', result.get('answered'))}"
              f" at {result['rate_hz']:6.1f} Hz ({result['rate_hz'] / normal:4.1f}x normal){at_node}")
    for name, result in results.items():
        assert result["rate_hz"] >= LOOSE_SHARE * result["target_hz"], (name, result)


def test_fuzzed_inputs_and_mode_storm_leave_the_node_alive_safe_and_serving(ros_client):
    import rospy
    from control_msgs.msg import FollowJointTrajectoryActionGoal
    from diagnostic_msgs.msg import DiagnosticArray
    from geometry_msgs.msg import Pose2D, Twist
    from sensor_msgs.msg import JointState

    from overt_attention.ros.messages import Status

    robot = Process("fuzz-standin", overt_attention("standin-robot"))
    node = Process("fuzz-node", overt_attention("node"))
    system = _System(TopicWatcher(rospy, "/joint_states", JointState), TopicWatcher(rospy, TOPICS.robot_pose, Pose2D))
    status = TopicWatcher(rospy, "/overtAttention/mode", Status)
    goals = TopicWatcher(rospy, TOPICS.head + "/goal", FollowJointTrajectoryActionGoal)
    base = TopicWatcher(rospy, TOPICS.wheels, Twist)
    diagnostics = TopicWatcher(rospy, "/diagnostics", DiagnosticArray)
    try:
        set_mode = set_mode_proxy(rospy)
        wait_until(lambda: diagnostics.latest() is not None and system.joints.latest() is not None, 20, "node not up")
        start = time.monotonic()
        ticks_before = diagnostics_ticks(diagnostics.latest())
        results = run_fuzzers()
        fuzz_end = time.monotonic()
        storm = results["storm"]
        tried = {name: r["sent"] for name, r in results.items() if name != "storm"}
        print(f"\nfuzz: inputs tried {tried} (total {sum(tried.values())}) in {FUZZ_S:.0f} s; service calls {storm}")
        report_rates(results, node_input_rates(diagnostics, start, fuzz_end))

        # Alive, ticking, publishing, serving.
        assert node.popen.poll() is None, node.log()
        time.sleep(1.5)
        assert diagnostics_ticks(diagnostics.latest()) > ticks_before
        assert len(status.since(fuzz_end)) >= 10
        assert storm["failed"] == 0 and storm["answered"] > 100
        stalls = node.log().count("STALLED")
        head_over, base_over = count_violations(goals.since(start), base.since(start))
        print(f"fuzz: head goals {len(goals.since(start))}, envelope violations {head_over}; base commands "
              f"{len(base.since(start))}, over the bound {base_over}; loop stalls {stalls}; crashes 0")
        assert head_over == 0 and base_over == 0 and stalls == 0
        assert "refused" in node.log() and "image of 0x0 px has no pixels" in node.log()
        after_the_fuzz_disabled_is_still_and_location_is_served(set_mode, system)
        set_mode.close()
    finally:
        for watcher in (system.joints, system.poses, status, goals, base, diagnostics):
            watcher.close()
        node_code = node.stop()
        robot.stop()
    assert node_code == 0, node.log()[-5000:]


def after_the_fuzz_disabled_is_still_and_location_is_served(set_mode, system) -> None:
    assert set_mode("disabled", 0, 0, 0).mode_set_success == 1
    time.sleep(0.3)
    wait_settled(system)
    still_start = time.monotonic()
    time.sleep(1.0)
    thetas = [m.theta for m in system.poses.since(still_start)]
    assert len(thetas) > 5 and max(thetas) - min(thetas) < 1e-6, "base left moving"
    target = (3.0, 0.2, 1.2)
    assert set_mode("location", *target).mode_set_success == 1
    time.sleep(0.3)
    wait_settled(system)
    miss = miss_deg(system, target)
    print(f"fuzz: base still after disabled (theta spread {max(thetas) - min(thetas):.2e} deg); "
          f"location served to {miss:.3f} deg")
    assert miss < 0.5


def set_mode_proxy(rospy):
    from overt_attention.ros.messages import setMode

    rospy.wait_for_service("/overtAttention/set_mode", timeout=30)
    return rospy.ServiceProxy("/overtAttention/set_mode", setMode, persistent=True)


class _System:
    def __init__(self, joints, poses) -> None:
        self.joints, self.poses = joints, poses


def diagnostics_ticks(msg) -> int:
    loop = next(s for s in msg.status if s.name.endswith("control loop"))
    return int(dict((v.key, v.value) for v in loop.values)["ticks"])
