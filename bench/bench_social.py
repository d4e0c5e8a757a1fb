#!/usr/bin/env python3
"""Benchmark of social mode over a real master: decision latency, face message -> head goal sent.

The bench publishes face messages at 15 Hz (1, 5 and 10 faces) as a simulated camera would: the
engaged person moves across at up to ~45 deg/s and their pixel is computed from the head yaw the
stand-in robot reports, so the node retargets on most messages. A subscriber on the head action's
goal topic pairs each goal with the face message published just before it. The face message has
no header, so its "stamp" is its publish time on this machine's clock.

Baseline, measured in the same run: a bare topic echo (a rospy node that republishes each message
on another topic), the same two hops (bench -> node -> bench) with the same messages, sent between
the face messages. Targets: median <= 2x the echo's median, p99 <= 5x the echo's p99.

Also measured, with no target: a bare goal client (a rospy node that turns each face message,
sent after the echo's, into one two-point goal through actionlib's client, deciding nothing):
what of the node's latency the transport and actionlib's client take, what its own work.

Run: ``.venv/bin/python bench/bench_social.py [--quick]``.
"""

from __future__ import annotations

import math
import threading
import time
from typing import List

import numpy as np

from _harness import BARE_ECHO, BARE_GOAL, RosStack, Row, cli, percentiles  # noqa: E402  (the bench folder is on sys.path)

FACE_RATE_HZ = 15.0
SECONDS_PER_COUNT = {1: 20.0, 5: 20.0, 10: 20.0}
FACE_COUNTS = (1, 5, 10)
MEDIAN_RATIO_TARGET, P99_RATIO_TARGET = 2.0, 5.0
WIDTH_PX, HEIGHT_PX = 640, 480  # the node's nominal FrontCamera size (no camera images in this bench)
HFOV_DEG = 56.3


def run(quick: bool) -> List[Row]:
    rows: List[Row] = []
    with RosStack("bench-social") as stack:
        stack.start_standin_robot()
        stack.start_node()
        stack.start_baseline(BARE_ECHO)
        stack.start_baseline(BARE_GOAL)

        import rospy
        from geometry_msgs.msg import Point
        from sensor_msgs.msg import JointState

        from control_msgs.msg import FollowJointTrajectoryActionGoal

        from overt_attention.ros.messages import face_detection_msg_file, setMode

        rospy.init_node("bench_social", anonymous=True, disable_signals=True)
        rospy.wait_for_service("/overtAttention/set_mode", timeout=30)
        lock = threading.Lock()
        head_yaw = [0.0]
        goals, echoes, bare_goals = [], [], []
        rospy.Subscriber("/joint_states", JointState, lambda m: head_yaw.__setitem__(0, dict(zip(m.name, m.position)).get("HeadYaw", head_yaw[0])), queue_size=1)

        def on_goal(msg):
            with lock:
                goals.append(time.perf_counter())

        def on_echo(msg):
            with lock:
                echoes.append((time.perf_counter(), msg.face_label_id[0]))

        rospy.Subscriber("/pepper_dcm/Head_controller/follow_joint_trajectory/goal", FollowJointTrajectoryActionGoal,
                         on_goal, queue_size=10, tcp_nodelay=True)
        rospy.Subscriber("/baseline/echo_out", face_detection_msg_file, on_echo, queue_size=10, tcp_nodelay=True)

        def on_bare_goal(msg):
            with lock:
                bare_goals.append((time.perf_counter(), msg.goal.trajectory.points[-1].positions[1]))

        rospy.Subscriber("/baseline/head_action/goal", FollowJointTrajectoryActionGoal, on_bare_goal, queue_size=10,
                         tcp_nodelay=True)
        goal_pub = rospy.Publisher("/baseline/goal_in", face_detection_msg_file, queue_size=1, tcp_nodelay=True)
        faces_pub = rospy.Publisher("/faceDetection/data", face_detection_msg_file, queue_size=1, tcp_nodelay=True)
        echo_pub = rospy.Publisher("/baseline/echo_in", face_detection_msg_file, queue_size=1, tcp_nodelay=True)
        time.sleep(2.0)
        if rospy.ServiceProxy("/overtAttention/set_mode", setMode)("social", 0.0, 0.0, 0.0).mode_set_success != 1:
            raise RuntimeError("the node refused social mode")
        fx = (WIDTH_PX / 2) / math.tan(math.radians(HFOV_DEG) / 2)

        def message(count: int, t_s: float, label0: str = "1") -> face_detection_msg_file:
            person_yaw = math.radians(25.0) * math.sin(2 * math.pi * 0.3 * t_s)  # peak 47 deg/s
            msg = face_detection_msg_file()
            for i in range(count):
                yaw = person_yaw if i == 0 else math.radians(-20.0 + 5.0 * i)
                dyaw = max(-0.45, min(0.45, yaw - head_yaw[0]))
                msg.face_label_id.append(label0 if i == 0 else str(100 + i))
                msg.centroids.append(Point(WIDTH_PX / 2 - fx * math.tan(dyaw), HEIGHT_PX / 2, 1.2 if i == 0 else 3.0))
                msg.width.append(60.0)
                msg.height.append(60.0)
                msg.mutualGaze.append(i == 0)
            return msg

        print(f"social mode decision latency, face message published -> head goal received, ms "
              f"(faces at {FACE_RATE_HZ:g} Hz):")
        print(f"{'':26s}{'n':>6s}{'median':>8s}{'p95':>8s}{'p99':>8s}{'max':>8s}")
        for count in FACE_COUNTS:
            seconds = 1.0 if quick else SECONDS_PER_COUNT[count]
            sent, echo_sent, goal_sent = [], {}, {}
            with lock:
                goals.clear()
                echoes.clear()
                bare_goals.clear()
            period = 1.0 / FACE_RATE_HZ
            t0 = time.perf_counter()
            k = 0
            while time.perf_counter() - t0 < seconds:
                target = t0 + k * period
                while time.perf_counter() < target:
                    time.sleep(0.0005)
                now = time.perf_counter()
                faces_pub.publish(message(count, now - t0))
                sent.append(now)
                time.sleep(0.030)  # the echo in between frames, so the two paths do not queue on each other
                key = f"e{k}"
                echo_sent[key] = time.perf_counter()
                echo_pub.publish(message(count, 0.0, label0=key))
                time.sleep(0.015)
                bare = message(count, 0.0)
                bare.centroids[0].x = float(k % 1000)  # the bare client's goal carries it back as yaw / 1000
                goal_sent[k % 1000] = time.perf_counter()
                goal_pub.publish(bare)
                k += 1
            time.sleep(0.5)
            with lock:
                goal_times, echo_times, bare_goal_times = list(goals), list(echoes), list(bare_goals)
            sent_arr = np.array(sent)
            node_ms = []
            for g in goal_times:
                index = np.searchsorted(sent_arr, g) - 1
                if index >= 0 and g - sent_arr[index] < 0.030:  # a goal caused by that message
                    node_ms.append((g - sent_arr[index]) * 1000.0)
            base_ms = np.array([(t - echo_sent[key]) * 1000.0 for t, key in echo_times if key in echo_sent])
            client_ms = [(t - goal_sent[round(yaw * 1000)]) * 1000.0 for t, yaw in bare_goal_times
                         if round(yaw * 1000) in goal_sent]
            node, bare, client = percentiles(node_ms), percentiles(base_ms), percentiles(client_ms)
            for label, stats in ((f"bare echo, {count} face(s)", bare), (f"bare goal client, {count}", client),
                                 (f"social node, {count} face(s)", node)):
                print(f"{label:26s}{stats['n']:6d}{stats['median']:8.2f}{stats['p95']:8.2f}{stats['p99']:8.2f}"
                      f"{stats['max']:8.2f}")
            print(f"{'':26s}{node['n']} goals for {len(sent)} face messages")
            note = f"{node['n']} goals for {len(sent)} face messages"
            rows.append(Row("social", f"decision latency median, {count} face(s)", node["median"], "ms",
                            bare["median"], "bare echo", target_max=MEDIAN_RATIO_TARGET, target_on="ratio", note=note))
            rows.append(Row("social", f"decision latency p99, {count} face(s)", node["p99"], "ms",
                            bare["p99"], "bare echo", target_max=P99_RATIO_TARGET, target_on="ratio"))
            rows.append(Row("social", f"bare goal client latency median, {count} face(s)", client["median"], "ms",
                            bare["median"], "bare echo", note="face message -> one two-point goal, nothing decided"))
    return rows


if __name__ == "__main__":
    cli(run, __doc__)
