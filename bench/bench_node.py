#!/usr/bin/env python3
"""The node over a real master: set_mode latency, CPU and resident memory in every mode.

    .venv/bin/python bench/bench_node.py [--quick]

Baselines, measured in the same run with the same calls and the same input streams:

* ``set_mode``: a bare rospy service whose handler does nothing, called the same way (persistent
  connection). Target: median <= 5x the bare service.
* CPU and memory: a bare rospy node with the node's five subscriptions (keeping the latest
  message) and a status publisher at the node's status rate. Both are fed at once by this process:
  camera images 640 x 480 rgb8 at 30 Hz, one face at 15 Hz (the stand-in robot publishes joint
  states at 50 Hz and the pose at 20 Hz), and measured over the same window. Targets: disabled mode
  <= 1.3x the bare node's CPU; social and scanning <= 10 % of a core; resident memory <= 150 MB in
  every mode.
"""

from __future__ import annotations

import math
import threading
import time
from typing import List

import numpy as np

from _harness import (  # noqa: E402  (the bench folder is on sys.path)
    BARE_SERVICE, RosStack, Row, bare_subscriber, cpu_shares, percentiles, rss_mb,
)
from _harness import cli  # noqa: E402

CAMERA_RATE_HZ, FACE_RATE_HZ = 30.0, 15.0
IMAGE_W, IMAGE_H = 640, 480
MODES = (("disabled", (0.0, 0.0, 0.0)), ("location", (3.0, 1.0, 1.0)), ("social", (0.0, 0.0, 0.0)),
         ("scanning", (0.0, 0.0, 0.0)), ("seek", (0.0, 0.0, 0.0)))
CPU_TARGETS = {"social": 0.10, "scanning": 0.10}
DISABLED_CPU_RATIO_TARGET = 1.3
RSS_TARGET_MB = 150.0
SET_MODE_RATIO_TARGET = 5.0


class Feeder:
    """Publishes camera frames and face messages at their rates from a thread of this process."""

    def __init__(self, topics) -> None:
        import rospy
        from geometry_msgs.msg import Point
        from sensor_msgs.msg import Image

        from overt_attention.ros.messages import face_detection_msg_file

        self._rospy = rospy
        self._image_pub = rospy.Publisher(topics.camera, Image, queue_size=1)
        self._face_pub = rospy.Publisher(topics.face_detection, face_detection_msg_file, queue_size=1)
        rng = np.random.default_rng(0)
        self._images = []
        for k in range(4):
            msg = Image(height=IMAGE_H, width=IMAGE_W, encoding="rgb8", step=IMAGE_W * 3)
            msg.data = rng.integers(0, 255, (IMAGE_H, IMAGE_W, 3), dtype=np.uint8).tobytes()
            self._images.append(msg)
        self._face = face_detection_msg_file(face_label_id=["1"], centroids=[Point(300.0, 220.0, 1.5)],
                                             width=[60.0], height=[60.0], mutualGaze=[True])
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._loop, name="feeder", daemon=True)

    def __enter__(self) -> "Feeder":
        self._thread.start()
        return self

    def __exit__(self, *exc) -> None:
        self._stop.set()
        self._thread.join(5)

    def _loop(self) -> None:
        period_s = 1.0 / CAMERA_RATE_HZ
        start = time.monotonic()
        k = 0
        while not self._stop.is_set():
            now = self._rospy.Time.now()
            image = self._images[k % len(self._images)]
            image.header.stamp = now
            self._image_pub.publish(image)
            if k % round(CAMERA_RATE_HZ / FACE_RATE_HZ) == 0:
                x = 320.0 + 150.0 * math.sin(k * period_s)  # a face that moves: social keeps deciding
                self._face.centroids[0].x = x
                self._face_pub.publish(self._face)
            k += 1
            self._stop.wait(max(0.0, start + k * period_s - time.monotonic()))


def set_mode_rows(quick: bool) -> List[Row]:
    import rospy

    from overt_attention.ros.messages import setMode

    calls = 20 if quick else 300
    modes = [("location", 3.0, 3.0, 1.0), ("disabled", 0.0, 0.0, 0.0), ("location", 2.0, -1.0, 0.5)]
    requests = [modes[i % len(modes)] for i in range(calls)]

    def latencies_ms(name: str, batch) -> List[float]:
        call = rospy.ServiceProxy(name, setMode, persistent=True)
        out = []
        for request in batch:
            start_s = time.perf_counter()
            answer = call(*request)
            out.append((time.perf_counter() - start_s) * 1000.0)
            if answer.mode_set_success != 1:
                raise RuntimeError(f"{name} refused {request}")
        call.close()
        return out

    # Alternating batches, so a burst of load on the machine falls on both.
    bare_ms: List[float] = []
    node_ms: List[float] = []
    for start in range(0, calls, 50):
        bare_ms += latencies_ms("/baseline/set_mode", requests[start:start + 50])
        node_ms += latencies_ms("/overtAttention/set_mode", requests[start:start + 50])
    bare, node = percentiles(bare_ms), percentiles(node_ms)
    print(f"set_mode over {calls} calls: node {node}, bare service {bare}")
    return [
        Row("node", "set_mode median", node["median"], "ms", bare["median"], "bare service",
            target_max=SET_MODE_RATIO_TARGET, target_on="ratio"),
        Row("node", "set_mode p99", node["p99"], "ms", bare["p99"], "bare service"),
    ]


def run(quick: bool) -> List[Row]:
    from overt_attention.settings.config import DEFAULT_CONFIG_PATH, load_config

    config = load_config(DEFAULT_CONFIG_PATH)
    topics = config.topics
    roles = {"JointStates": topics.joint_states, "FaceDetection": topics.face_detection,
             "SoundLocalization": topics.sound_localization, "RobotPose": topics.robot_pose, "Camera": topics.camera}
    settle_s, window_s = (0.2, 0.5) if quick else (2.0, 8.0)
    rows: List[Row] = []
    with RosStack("bench-node") as stack:
        stack.start_standin_robot()
        node = stack.start_node()
        stack.start_baseline(BARE_SERVICE)
        bare = stack.start_baseline(bare_subscriber(roles, config.status_rate_hz))

        import rospy

        from overt_attention.ros.messages import setMode

        rospy.init_node("bench_node", anonymous=True, disable_signals=True)
        for name in ("/overtAttention/set_mode", "/baseline/set_mode"):
            rospy.wait_for_service(name, timeout=30)
        time.sleep(settle_s)
        rows += set_mode_rows(quick)
        set_mode = rospy.ServiceProxy("/overtAttention/set_mode", setMode)
        with Feeder(topics):
            for mode, location in MODES:
                if set_mode(mode, *location).mode_set_success != 1:
                    raise RuntimeError(f"the node refused {mode}")
                time.sleep(settle_s)
                node_share, bare_share = cpu_shares([node.pid, bare.pid], window_s)
                node_rss, bare_rss = rss_mb(node.pid), rss_mb(bare.pid)
                print(f"{mode}: node CPU {node_share:.1%}, bare subscriber {bare_share:.1%}; "
                      f"RSS {node_rss:.0f} MB (bare {bare_rss:.0f} MB)")
                if mode == "disabled":
                    cpu_target = dict(target_max=DISABLED_CPU_RATIO_TARGET, target_on="ratio")
                elif mode in CPU_TARGETS:
                    cpu_target = dict(target_max=100.0 * CPU_TARGETS[mode])
                else:
                    cpu_target = {}
                rows.append(Row("node", f"CPU, {mode} mode", 100.0 * node_share, "% core", 100.0 * bare_share,
                                "bare subscriber", **cpu_target))
                rows.append(Row("node", f"resident memory, {mode} mode", node_rss, "MB", bare_rss,
                                "bare subscriber", target_max=RSS_TARGET_MB))
    return rows


if __name__ == "__main__":
    cli(run, __doc__)
