#!/usr/bin/env python3
"""The core's social step for one moving face, in-process: the decision latency's share that is
the node's own work, without the transport.

    .venv/bin/python bench/bench_step.py [--quick]

The person of ``bench_social.py`` (25 deg either side at 0.3 Hz, up to 47 deg/s), the face's pixel
computed from the head the controller itself commands (a perfect plant), faces at 15 Hz; each tick
converts the wire message, steps the controller and builds and serialises the head goal (the knots
the node sends), as the node's face tick does before actionlib takes the goal. Measured twice,
this process's CPU time per tick:

* back to back: the code hot in the processor's caches (the best case);
* each tick after a face period (1/15 s) asleep, as the node gets them: the caches gone cold.

The ratio of the two is what every tick of the node pays beyond the in-process figure on this
machine; the p99 rows are the goals of base turns (the head counter-rotating), the slowest to plan.
"""

from __future__ import annotations

import io
import math
import time
from typing import List

import numpy as np

from _harness import Row, cli, percentiles  # noqa: E402  (the bench folder is on sys.path; puts src first)
from geometry_msgs.msg import Point  # noqa: E402

from overt_attention.settings.config import DEFAULT_CONFIG_PATH, load_config  # noqa: E402
from overt_attention.control.controller import AttentionController  # noqa: E402
from overt_attention.ros import conversions as conv  # noqa: E402
from overt_attention.ros.messages import face_detection_msg_file  # noqa: E402
from overt_attention.types import JointStateSample, Percepts, RobotPose  # noqa: E402

from control_msgs.msg import FollowJointTrajectoryActionGoal  # noqa: E402  (generated: on the path once messages is imported)

FACE_RATE_HZ = 15.0
WIDTH_PX, HEIGHT_PX, HFOV_DEG = 640, 480, 56.3


def _wire(yaw_person_rad: float, yaw_head_rad: float) -> bytes:
    fx = (WIDTH_PX / 2) / math.tan(math.radians(HFOV_DEG) / 2)
    dyaw = max(-0.45, min(0.45, yaw_person_rad - yaw_head_rad))
    msg = face_detection_msg_file(face_label_id=["1"], centroids=[Point(WIDTH_PX / 2 - fx * math.tan(dyaw), HEIGHT_PX / 2, 1.2)],
                                  width=[60.0], height=[60.0], mutualGaze=[True])
    buffer = io.BytesIO()
    msg.serialize(buffer)
    return buffer.getvalue()


def social_ticks_ms(ticks: int, pause_s: float) -> List[float]:
    """CPU time (ms) of each face tick: deserialise, convert, step; ``pause_s`` asleep before each."""
    controller = AttentionController(load_config(DEFAULT_CONFIG_PATH))
    controller.step(Percepts(joints=JointStateSample(0.0, -0.2, 0.0), pose=RobotPose(0.0, 0.0, 0.0, 0.0)), 0.0)
    if not controller.set_mode("social").success:
        raise RuntimeError("social mode refused")
    pitch, yaw, samples = -0.2, 0.0, []
    for k in range(ticks + 5):
        now_s = 1.0 + k / FACE_RATE_HZ
        state = controller.planner.state_at(now_s)
        if state is not None:
            pitch, yaw = state.pitch_rad, state.yaw_rad
        # As in bench_social: the face's pixel follows the head's yaw only (the pose stays put).
        wire = _wire(math.radians(25.0) * math.sin(2 * math.pi * 0.3 * now_s), yaw)
        if pause_s > 0.0:
            time.sleep(pause_s)
        start = time.process_time()
        faces = conv.faces_from_msg(face_detection_msg_file().deserialize(wire), now_s)
        action = controller.step(Percepts(joints=JointStateSample(now_s, pitch, yaw),
                                          pose=RobotPose(now_s, 0.0, 0.0, 0.0), faces=faces), now_s)
        if action.head is not None:
            FollowJointTrajectoryActionGoal(goal=conv.trajectory_goal_to_msg(action.head)).serialize(io.BytesIO())
        if k >= 5:
            samples.append((time.process_time() - start) * 1e3)
    return samples


def run(quick: bool) -> List[Row]:
    ticks = 6 if quick else 300
    hot = percentiles(social_ticks_ms(ticks, 0.0))
    cold = percentiles(social_ticks_ms(ticks, 1.0 / FACE_RATE_HZ))
    print(f"social face tick, one moving face, {ticks} ticks, CPU ms: back to back median {hot['median']:.3f} "
          f"p99 {hot['p99']:.3f}; after 1/15 s asleep median {cold['median']:.3f} p99 {cold['p99']:.3f}")
    return [
        Row("step", "social face tick, back to back, median", hot["median"], "ms"),
        Row("step", "social face tick, back to back, p99", hot["p99"], "ms", hot["median"], "its median"),
        Row("step", "social face tick after 1/15 s asleep, median", cold["median"], "ms", hot["median"],
            "back to back", note="the node's case: caches cold"),
        Row("step", "social face tick after 1/15 s asleep, p99", cold["p99"], "ms", hot["p99"], "back to back"),
    ]


if __name__ == "__main__":
    cli(run, __doc__)
