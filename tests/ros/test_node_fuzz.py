"""A ROS-level fuzz of the running node with the stand-in robot (guarantees 1-4 over the wire).

For a few seconds every input topic gets adversarial messages scheduled at ten times its normal rate
(one Python thread publishes them all: measured about 10x for faces, sound and images, 4-6x for
joint states and pose) (NaN, inf, wrong lengths, missing joints, 0x0 and 4K images, a wrong
``step``, 1,000 faces, labels changing every message, stamps far in the future) while two threads
switch modes (at most 100 requests a second; the service's round trip gives about 25-45). Asserted:
the node stays alive, its loop keeps ticking (``/diagnostics``), its status keeps coming, the
service answers every call, no head goal leaves the envelope, no base command exceeds its bound, the
base is still after ``disabled``, and a location request afterwards is served to within 0.5 deg. The
figures are printed for the closing note.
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


def fuzz_message(name: str, rng: random.Random, count: int, types: dict, big):
    """One adversarial message for input ``name`` (a 4K frame for every 20th image)."""
    import rospy

    if name == "image":
        return big if count % 20 == 7 else fuzz_image(rng, types["Image"], big)
    if name == "joints":
        return fuzz_joint_state(rng, types["JointState"], rospy)
    if name == "faces":
        return fuzz_faces(rng, types["FaceMsg"], types["Point"])
    if name == "sound":
        return types["Float32"](wild(rng, 90.0, f32=True))
    return types["Pose2D"](wild(rng, 5.0), wild(rng, 5.0), wild(rng, 180.0))


def storm(seed: int, stop: threading.Event, calls: dict) -> None:
    """Mode requests with wild locations, at most 50 a second from this caller."""
    import rospy

    from overt_attention.ros.messages import setMode

    storm_rng = random.Random(seed)
    proxy = rospy.ServiceProxy("/overtAttention/set_mode", setMode, persistent=True)
    while not stop.is_set():
        state = storm_rng.choice(["social", "scanning", "seeking", "seek", "location", "disabled", "x", ""])
        try:
            proxy(state, *[wild(storm_rng, 3.0) for _ in range(3)])
            calls["answered"] += 1
        except rospy.ServiceException:
            calls["failed"] += 1
        time.sleep(0.02)
    proxy.close()


def fuzz_inputs(publishers: dict, types: dict, duration_s: float) -> dict:
    """Publish adversarial messages at ten times each input's normal rate; returns the counts."""
    # Normal rates: joints 30 Hz, pose 20 Hz, faces, sound and images 10 Hz.
    period_s = {"joints": 1 / 300, "pose": 1 / 200, "faces": 1 / 100, "sound": 1 / 100, "image": 1 / 100}
    big = types["Image"](width=3840, height=2160, encoding="rgb8", step=3840 * 3, data=bytes(3840 * 2160 * 3))
    rng = random.Random(SEED)
    tried = {name: 0 for name in publishers}
    start = time.monotonic()
    due = {name: start for name in publishers}
    while time.monotonic() - start < duration_s:
        now = time.monotonic()
        for name, when in due.items():
            if now >= when:
                due[name] = when + period_s[name]
                publishers[name].publish(fuzz_message(name, rng, tried[name], types, big))
                tried[name] += 1
        time.sleep(0.0005)
    return tried


def count_violations(goals, commands) -> tuple:
    """(head goals outside the envelope, base commands beyond their bound or not a pure rotation)."""
    from overt_attention.ros import conversions as conv

    envelope = SafetyEnvelope()
    head = sum(bool(envelope.violations(conv.trajectory_from_goal_msg(g.goal, 0.0))) for g in goals)
    base = sum(abs(t.angular.z) > math.pi + 1e-9 or not math.isfinite(t.angular.z)
               or any((t.linear.x, t.linear.y, t.linear.z)) for t in commands)
    return head, base


def test_fuzzed_inputs_and_mode_storm_leave_the_node_alive_safe_and_serving(ros_client):
    import rospy
    from control_msgs.msg import FollowJointTrajectoryActionGoal
    from diagnostic_msgs.msg import DiagnosticArray
    from geometry_msgs.msg import Point, Pose2D, Twist
    from sensor_msgs.msg import Image, JointState
    from std_msgs.msg import Float32

    from overt_attention.ros.messages import Status, face_detection_msg_file

    types = {"Image": Image, "JointState": JointState, "FaceMsg": face_detection_msg_file, "Point": Point,
             "Float32": Float32, "Pose2D": Pose2D}
    robot = Process("fuzz-standin", overt_attention("standin-robot"))
    node = Process("fuzz-node", overt_attention("node"))
    system = _System(TopicWatcher(rospy, "/joint_states", JointState), TopicWatcher(rospy, TOPICS.robot_pose, Pose2D))
    status = TopicWatcher(rospy, "/overtAttention/mode", Status)
    goals = TopicWatcher(rospy, TOPICS.head + "/goal", FollowJointTrajectoryActionGoal)
    base = TopicWatcher(rospy, TOPICS.wheels, Twist)
    diagnostics = TopicWatcher(rospy, "/diagnostics", DiagnosticArray)
    publishers = {name: rospy.Publisher(topic, kind, queue_size=5 if name == "image" else 100) for name, topic, kind in (
        ("joints", TOPICS.joint_states, JointState), ("faces", TOPICS.face_detection, face_detection_msg_file),
        ("sound", TOPICS.sound_localization, Float32), ("pose", TOPICS.robot_pose, Pose2D),
        ("image", TOPICS.camera, Image))}
    calls = {"answered": 0, "failed": 0}
    try:
        set_mode = set_mode_proxy(rospy)
        wait_until(lambda: diagnostics.latest() is not None and system.joints.latest() is not None, 20, "node not up")
        stop = threading.Event()
        stormers = [threading.Thread(target=storm, args=(SEED + i, stop, calls), daemon=True) for i in (1, 2)]
        start = time.monotonic()
        ticks_before = diagnostics_ticks(diagnostics.latest())
        for stormer in stormers:
            stormer.start()
        tried = fuzz_inputs(publishers, types, FUZZ_S)
        stop.set()
        for stormer in stormers:
            stormer.join(5)
        fuzz_end = time.monotonic()
        print(f"\nfuzz: inputs tried {tried} (total {sum(tried.values())}) in {FUZZ_S:.0f} s; service calls {calls}")

        # Alive, ticking, publishing, serving.
        assert node.popen.poll() is None, node.log()
        time.sleep(1.5)
        assert diagnostics_ticks(diagnostics.latest()) > ticks_before
        assert len(status.since(fuzz_end)) >= 10
        assert calls["failed"] == 0 and calls["answered"] > 100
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
        for publisher in publishers.values():
            publisher.unregister()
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
