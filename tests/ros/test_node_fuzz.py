"""A ROS-level fuzz of the running node with the stand-in robot (guarantees 1-4 over the wire).

For a few seconds every input topic gets adversarial messages at about ten times its normal
rate (NaN, inf, wrong lengths, missing joints, 0x0 and 4K images, a wrong ``step``, 1,000 faces,
labels changing every message, stamps far in the future) while a second thread switches modes up
to 100 times a second. Asserted: the node stays alive, its loop keeps ticking (``/diagnostics``),
its status keeps coming, the service answers every call, no head goal leaves the envelope, no
base command exceeds its bound, the base is still after ``disabled``, and a location request
afterwards is served to within 0.5 deg. The figures are printed for the closing note.
"""

from __future__ import annotations

import math
import random
import threading
import time

import pytest

from overt_attention.config import DEFAULT_CONFIG_PATH, load_config
from overt_attention.safety import SafetyEnvelope

from conftest import Process, TopicWatcher, overt_attention, wait_until
from test_node_standin import miss_deg, wait_settled

pytestmark = pytest.mark.ros

TOPICS = load_config(DEFAULT_CONFIG_PATH).topics
FUZZ_S = 6.0
SEED = 11
NAN, INF = math.nan, math.inf
WILD = (NAN, INF, -INF, 1e308, -1e308, 0.0, -0.0, 1e-320, 7.0, -7.0, 400.0)
WILD32 = (NAN, INF, -INF, 3e38, -3e38, 0.0, -0.0, 1e-44, 7.0, -7.0, 400.0)  # what a float32 field carries


def wild(rng: random.Random, sane: float, *, f32: bool = False) -> float:
    return rng.choice(WILD32 if f32 else WILD) if rng.random() < 0.5 else sane * rng.uniform(-2, 2)


def fuzz_joint_state(rng, JointState, rospy):
    names = rng.choice([["HeadPitch", "HeadYaw"], ["HeadYaw", "HeadPitch"], ["HeadYaw"], [], ["A", "HeadYaw", "HeadPitch"]])
    count = len(names) + rng.choice([0, 0, -1, 1])
    msg = JointState(name=names, position=[wild(rng, 1.0) for _ in range(max(count, 0))],
                     velocity=[wild(rng, 1.0) for _ in range(rng.choice([0, len(names), 1]))])
    if rng.random() < 0.2:
        msg.header.stamp = rospy.Time.from_sec(rng.choice([1e9, 0.5, rospy.get_time() + rng.uniform(-10, 10)]))
    return msg


def fuzz_faces(rng, FaceMsg, Point):
    count = rng.choice([0, 1, 3, 1000])
    msg = FaceMsg()
    msg.centroids = [Point(wild(rng, 300), wild(rng, 200), wild(rng, 2)) for _ in range(count)]
    msg.face_label_id = [str(rng.randrange(10**9)) for _ in range(rng.choice([count, count, 0, count + 1]))]
    msg.width = [wild(rng, 50, f32=True) for _ in range(rng.choice([count, 0, max(count - 1, 0)]))]
    msg.height = [abs(wild(rng, 50, f32=True)) for _ in range(rng.choice([count, 0]))]
    msg.mutualGaze = [rng.random() < 0.5 for _ in range(rng.choice([count, 0]))]
    return msg


def fuzz_image(rng, Image, big):
    kind = rng.choice(["zero", "odd", "step", "short", "encoding", "ok", "ok2", "big"])
    width, height = {"zero": (0, 0), "odd": (3, 7), "ok2": (64, 48), "big": (3840, 2160)}.get(kind, (32, 24))
    encoding = "yuv422" if kind == "encoding" else rng.choice(["rgb8", "bgr8", "mono8"])
    channels = 1 if encoding == "mono8" else 3
    step = width * channels + (rng.choice([-1, 5]) if kind == "step" else 0)
    if kind == "big":
        return big
    length = step * height - (7 if kind == "short" else 0)
    return Image(width=width, height=height, encoding=encoding, step=step, data=bytes(max(length, 0)))


def test_fuzzed_inputs_and_mode_storm_leave_the_node_alive_safe_and_serving(ros_client):
    import rospy
    from control_msgs.msg import FollowJointTrajectoryActionGoal
    from diagnostic_msgs.msg import DiagnosticArray
    from geometry_msgs.msg import Point, Pose2D, Twist
    from sensor_msgs.msg import Image, JointState
    from std_msgs.msg import Float32

    from overt_attention.ros import conversions as conv
    from overt_attention.ros.messages import Status, face_detection_msg_file, setMode

    robot = Process("fuzz-standin", overt_attention("standin-robot"))
    node = Process("fuzz-node", overt_attention("node"))
    joints = TopicWatcher(rospy, "/joint_states", JointState)
    poses = TopicWatcher(rospy, TOPICS.robot_pose, Pose2D)
    status = TopicWatcher(rospy, "/overtAttention/mode", Status)
    goals = TopicWatcher(rospy, TOPICS.head + "/goal", FollowJointTrajectoryActionGoal)
    base = TopicWatcher(rospy, TOPICS.wheels, Twist)
    diagnostics = TopicWatcher(rospy, "/diagnostics", DiagnosticArray)
    publishers = {
        "joints": rospy.Publisher(TOPICS.joint_states, JointState, queue_size=100),
        "faces": rospy.Publisher(TOPICS.face_detection, face_detection_msg_file, queue_size=100),
        "sound": rospy.Publisher(TOPICS.sound_localization, Float32, queue_size=100),
        "pose": rospy.Publisher(TOPICS.robot_pose, Pose2D, queue_size=100),
        "image": rospy.Publisher(TOPICS.camera, Image, queue_size=5),
    }
    # Normal rates: joints 30 Hz, pose 20 Hz, faces, sound and images 10 Hz; ten times that here.
    period_s = {"joints": 1 / 300, "pose": 1 / 200, "faces": 1 / 100, "sound": 1 / 100, "image": 1 / 100}
    big = Image(width=3840, height=2160, encoding="rgb8", step=3840 * 3, data=bytes(3840 * 2160 * 3))
    rng = random.Random(SEED)
    tried = {name: 0 for name in publishers}
    calls = {"answered": 0, "failed": 0}
    try:
        rospy.wait_for_service("/overtAttention/set_mode", timeout=30)
        set_mode = rospy.ServiceProxy("/overtAttention/set_mode", setMode, persistent=True)
        wait_until(lambda: diagnostics.latest() is not None and joints.latest() is not None, 20, "node not up")
        stop = threading.Event()

        def storm(seed: int) -> None:
            storm_rng = random.Random(seed)
            proxy = rospy.ServiceProxy("/overtAttention/set_mode", setMode, persistent=True)
            while not stop.is_set():
                state = storm_rng.choice(["social", "scanning", "seeking", "seek", "location", "disabled", "x", ""])
                location = [wild(storm_rng, 3.0) for _ in range(3)]
                try:
                    proxy(state, *location)
                    calls["answered"] += 1
                except rospy.ServiceException:
                    calls["failed"] += 1
                time.sleep(0.02)  # two callers: at most 100 requests a second
            proxy.close()

        stormers = [threading.Thread(target=storm, args=(SEED + i,), daemon=True) for i in (1, 2)]
        start = time.monotonic()
        ticks_before = diagnostics_ticks(diagnostics.latest())
        for stormer in stormers:
            stormer.start()
        due = {name: start for name in publishers}
        while time.monotonic() - start < FUZZ_S:
            now = time.monotonic()
            for name, when in due.items():
                if now < when:
                    continue
                due[name] = when + period_s[name]
                if name == "image" and tried[name] % 20 != 7:
                    msg = fuzz_image(rng, Image, None) or fuzz_image(rng, Image, None)
                    msg = msg if msg is not None else Image()
                else:
                    msg = {
                        "joints": lambda: fuzz_joint_state(rng, JointState, rospy),
                        "faces": lambda: fuzz_faces(rng, face_detection_msg_file, Point),
                        "sound": lambda: Float32(wild(rng, 90.0, f32=True)),
                        "pose": lambda: Pose2D(wild(rng, 5.0), wild(rng, 5.0), wild(rng, 180.0)),
                        "image": lambda: big,
                    }[name]()
                publishers[name].publish(msg)
                tried[name] += 1
            time.sleep(0.0005)
        stop.set()
        for stormer in stormers:
            stormer.join(5)
        fuzz_end = time.monotonic()
        print(f"\nfuzz: inputs tried {tried} (total {sum(tried.values())}); service calls {calls}")

        # Alive, ticking, publishing, serving.
        assert node.popen.poll() is None, node.log()
        time.sleep(1.5)
        assert diagnostics_ticks(diagnostics.latest()) > ticks_before
        assert len(status.since(fuzz_end)) >= 10
        assert calls["failed"] == 0 and calls["answered"] > 100
        stalls = node.log().count("STALLED")
        # The envelope: every head goal and base command the node sent during the whole run.
        envelope = SafetyEnvelope()
        sent = goals.since(start)
        violations = sum(bool(envelope.violations(conv.trajectory_from_goal_msg(g.goal, 0.0))) for g in sent)
        commands = base.since(start)
        base_over = sum(abs(t.angular.z) > math.pi + 1e-9 or not math.isfinite(t.angular.z)
                        or any((t.linear.x, t.linear.y, t.linear.z)) for t in commands)
        print(f"fuzz: head goals {len(sent)}, envelope violations {violations}; base commands {len(commands)}, "
              f"over the bound {base_over}; loop stalls {stalls}; crashes 0")
        assert violations == 0 and base_over == 0 and stalls == 0

        # Afterwards: disabled leaves the base still; a location request is served.
        assert set_mode("disabled", 0, 0, 0).mode_set_success == 1
        time.sleep(0.3)
        wait_settled(_System(joints, poses))
        still_start = time.monotonic()
        time.sleep(1.0)
        thetas = [m.theta for m in poses.since(still_start)]
        assert len(thetas) > 5 and max(thetas) - min(thetas) < 1e-6, "base left moving"
        target = (3.0, 0.2, 1.2)
        assert set_mode("location", *target).mode_set_success == 1
        time.sleep(0.3)
        wait_settled(_System(joints, poses))
        assert miss_deg(_System(joints, poses), target) < 0.5
        assert "refused" in node.log() and "image of 0x0 px has no pixels" in node.log()
        set_mode.close()
    finally:
        for watcher in (joints, poses, status, goals, base, diagnostics):
            watcher.close()
        for publisher in publishers.values():
            publisher.unregister()
        node_code = node.stop()
        robot.stop()
    assert node_code == 0, node.log()[-5000:]


class _System:
    def __init__(self, joints, poses) -> None:
        self.joints, self.poses = joints, poses


def diagnostics_ticks(msg) -> int:
    loop = next(s for s in msg.status if s.name.endswith("control loop"))
    return int(dict((v.key, v.value) for v in loop.values)["ticks"])
