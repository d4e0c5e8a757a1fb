"""One class of adversarial input for the node fuzz, from a process of its own, at a given rate.

Run by ``test_node_fuzz.py``: ``python fuzz_publisher.py INPUT RATE_HZ DURATION_S SEED`` publishes
adversarial messages of INPUT (joints, faces, sound, pose, image) to the node's topic at RATE_HZ
for DURATION_S, once the node has subscribed; ``storm`` instead calls the ``set_mode`` service
with wild requests at RATE_HZ in total from several threads, each with a persistent connection.
A process per input, so that no input's rate waits for another's in one interpreter. The last
line printed is JSON: what was sent and the rate reached.
"""

from __future__ import annotations

import json
import math
import random
import sys
import threading
import time

import rospy
from geometry_msgs.msg import Point, Pose2D
from sensor_msgs.msg import Image, JointState
from std_msgs.msg import Float32

from overt_attention.settings.config import DEFAULT_CONFIG_PATH, load_config
from overt_attention.ros.messages import face_detection_msg_file, setMode

TOPICS = load_config(DEFAULT_CONFIG_PATH).topics
NAN, INF = math.nan, math.inf
WILD = (NAN, INF, -INF, 1e308, -1e308, 0.0, -0.0, 1e-320, 7.0, -7.0, 400.0, 2e5)
WILD32 = (NAN, INF, -INF, 3e38, -3e38, 0.0, -0.0, 1e-44, 7.0, -7.0, 400.0, 2e5)  # what a float32 field carries
#: 4K frames (25 MB each) a second, sent from a thread of their own next to the small images.
BIG_IMAGE_HZ = 3.0
STORM_THREADS = 4
STATES = ["social", "scanning", "seeking", "seek", "location", "disabled", "x", ""]


def wild(rng: random.Random, sane: float, *, f32: bool = False) -> float:
    return rng.choice(WILD32 if f32 else WILD) if rng.random() < 0.5 else sane * rng.uniform(-2, 2)


def fuzz_joint_state(rng: random.Random) -> JointState:
    names = rng.choice([["HeadPitch", "HeadYaw"], ["HeadYaw", "HeadPitch"], ["HeadYaw"], [], ["A", "HeadYaw", "HeadPitch"]])
    count = len(names) + rng.choice([0, 0, -1, 1])
    msg = JointState(name=names, position=[wild(rng, 1.0) for _ in range(max(count, 0))],
                     velocity=[wild(rng, 1.0) for _ in range(rng.choice([0, len(names), 1]))])
    if rng.random() < 0.2:
        msg.header.stamp = rospy.Time.from_sec(rng.choice([1e9, 0.5, rospy.get_time() + rng.uniform(-10, 10)]))
    return msg


def fuzz_faces(rng: random.Random):
    count = rng.choice([0, 1, 3, 1000])
    msg = face_detection_msg_file()
    msg.centroids = [Point(wild(rng, 300), wild(rng, 200), wild(rng, 2)) for _ in range(count)]
    msg.face_label_id = [str(rng.randrange(10**9)) for _ in range(rng.choice([count, count, 0, count + 1]))]
    msg.width = [wild(rng, 50, f32=True) for _ in range(rng.choice([count, 0, max(count - 1, 0)]))]
    msg.height = [abs(wild(rng, 50, f32=True)) for _ in range(rng.choice([count, 0]))]
    msg.mutualGaze = [rng.random() < 0.5 for _ in range(rng.choice([count, 0]))]
    return msg


def fuzz_image(rng: random.Random) -> Image:
    kind = rng.choice(["zero", "odd", "step", "short", "encoding", "ok", "ok2"])
    width, height = {"zero": (0, 0), "odd": (3, 7), "ok2": (64, 48)}.get(kind, (32, 24))
    encoding = "yuv422" if kind == "encoding" else rng.choice(["rgb8", "bgr8", "mono8"])
    channels = 1 if encoding == "mono8" else 3
    step = width * channels + (rng.choice([-1, 5]) if kind == "step" else 0)
    length = step * height - (7 if kind == "short" else 0)
    return Image(width=width, height=height, encoding=encoding, step=step, data=bytes(max(length, 0)))


def publisher_for(name: str):
    """(publisher, make(rng, count) -> message) for input ``name``."""
    table = {
        "image": (TOPICS.camera, Image, lambda rng, n: fuzz_image(rng)),
        "joints": (TOPICS.joint_states, JointState, lambda rng, n: fuzz_joint_state(rng)),
        "faces": (TOPICS.face_detection, face_detection_msg_file, lambda rng, n: fuzz_faces(rng)),
        "sound": (TOPICS.sound_localization, Float32, lambda rng, n: Float32(wild(rng, 90.0, f32=True))),
        "pose": (TOPICS.robot_pose, Pose2D, lambda rng, n: Pose2D(wild(rng, 5.0), wild(rng, 5.0), wild(rng, 180.0))),
    }
    topic, kind, make = table[name]
    return rospy.Publisher(topic, kind, queue_size=5 if name == "image" else 100), make


def paced(rate_hz: float, duration_s: float, stop_early, send) -> tuple:
    """Call ``send(count)`` at ``rate_hz`` for ``duration_s``; (count, seconds taken)."""
    period = 1.0 / rate_hz
    start = time.monotonic()
    due, count = start, 0
    while not stop_early() and time.monotonic() - start < duration_s:
        send(count)
        count += 1
        due += period
        rest = due - time.monotonic()
        if rest > 0:
            time.sleep(rest)
        elif rest < -0.1:
            due = time.monotonic()  # behind: catch up at most 0.1 s worth, not a burst
    return count, time.monotonic() - start


def publish(name: str, rate_hz: float, duration_s: float, seed: int) -> dict:
    publisher, make = publisher_for(name)
    deadline = time.monotonic() + 20.0
    while publisher.get_num_connections() == 0 and time.monotonic() < deadline:
        time.sleep(0.05)
    rng = random.Random(seed)
    big = []
    if name == "image":
        frame = Image(width=3840, height=2160, encoding="rgb8", step=3840 * 3, data=bytes(3840 * 2160 * 3))
        thread = threading.Thread(target=lambda: big.append(paced(BIG_IMAGE_HZ, duration_s, rospy.is_shutdown,
                                                                  lambda n: publisher.publish(frame))), daemon=True)
        thread.start()
    count, seconds = paced(rate_hz, duration_s, rospy.is_shutdown, lambda n: publisher.publish(make(rng, n)))
    if name == "image":
        thread.join(duration_s)
        count += big[0][0] if big else 0
    return {"input": name, "sent": count, "seconds": round(seconds, 2), "rate_hz": round(count / seconds, 1),
            "target_hz": rate_hz, **({"4K frames": big[0][0] if big else 0} if name == "image" else {})}


def storm(rate_hz: float, duration_s: float, seed: int) -> dict:
    rospy.wait_for_service("/overtAttention/set_mode", timeout=30)
    calls = {"answered": 0, "accepted": 0, "failed": 0}
    lock = threading.Lock()

    def caller(index: int) -> None:
        rng = random.Random(seed + index)
        proxy = rospy.ServiceProxy("/overtAttention/set_mode", setMode, persistent=True)

        def call(_n: int) -> None:
            try:
                answer = proxy(rng.choice(STATES), *[wild(rng, 3.0) for _ in range(3)])
                with lock:
                    calls["answered"] += 1
                    calls["accepted"] += answer.mode_set_success
            except rospy.ServiceException:
                with lock:
                    calls["failed"] += 1

        paced(rate_hz / STORM_THREADS, duration_s, rospy.is_shutdown, call)
        proxy.close()

    start = time.monotonic()
    threads = [threading.Thread(target=caller, args=(i,), daemon=True) for i in range(STORM_THREADS)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join(duration_s + 30)
    seconds = time.monotonic() - start
    return {"input": "storm", **calls, "seconds": round(seconds, 2),
            "rate_hz": round(calls["answered"] / seconds, 1), "target_hz": rate_hz}


def main() -> int:
    name, rate_hz, duration_s, seed = sys.argv[1], float(sys.argv[2]), float(sys.argv[3]), int(sys.argv[4])
    rospy.init_node(f"fuzz_{name}", anonymous=True, disable_signals=True)
    result = storm(rate_hz, duration_s, seed) if name == "storm" else publish(name, rate_hz, duration_s, seed)
    print(json.dumps(result), flush=True)
    rospy.signal_shutdown("done")
    return 0


if __name__ == "__main__":
    sys.exit(main())
