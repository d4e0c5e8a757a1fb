"""What the live view logs to rerun, message by message (imported only when rerun-sdk is there)."""

from __future__ import annotations

import math
from typing import List

import numpy as np
import rerun as rr
import rerun.blueprint as rrb
from geometry_msgs.msg import Pose2D
from sensor_msgs.msg import Image, JointState

from . import conversions as conv
from .debug_topics import ATTENTION_IMAGE_TOPIC, CAMERA_IMAGE_TOPIC, EVENTS_TOPIC, SALIENCY_IMAGE_TOPIC
from .messages import AttentionEvent, Status

TIMELINE = "ros_time"
IMAGE_BUFF_SIZE = 2**24
#: Events whose kind reads as a warning in the viewer's log.
_WARNING_KINDS = {"target_lost", "input_stale"}


def blueprint() -> rrb.Blueprint:
    """The layout: the camera large, the two maps under it; head, base and events on the right."""
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Vertical(
                rrb.Spatial2DView(origin="camera", name="camera with focus"),
                rrb.Horizontal(
                    rrb.Spatial2DView(origin="maps/saliency", name="saliency"),
                    rrb.Spatial2DView(origin="maps/attention", name="attention (habituation, inhibition)"),
                ),
                row_shares=[2, 1],
            ),
            rrb.Vertical(
                rrb.TimeSeriesView(origin="head", name="head angles (deg)"),
                rrb.TimeSeriesView(origin="base", name="base heading (deg)"),
                rrb.TextLogView(origin="events", name="events"),
            ),
            column_shares=[3, 2],
        ),
        collapse_panels=True,
    )


class RerunLogger:
    """Turns ROS messages into rerun log calls on one recording streamed to the server at ``address``."""

    def __init__(self, address: str) -> None:
        self._last_status = None
        rr.init("overt_attention", spawn=False)
        rr.connect_tcp(address, default_blueprint=blueprint())
        rr.send_blueprint(blueprint())

    def subscribe(self, rospy, config) -> List:
        """Subscribe to everything the view shows; returns the subscribers."""
        topics = config.topics
        return [
            rospy.Subscriber(CAMERA_IMAGE_TOPIC, Image, self._image("camera"), queue_size=1, buff_size=IMAGE_BUFF_SIZE),
            rospy.Subscriber(SALIENCY_IMAGE_TOPIC, Image, self._image("maps/saliency"), queue_size=1,
                             buff_size=IMAGE_BUFF_SIZE),
            rospy.Subscriber(ATTENTION_IMAGE_TOPIC, Image, self._image("maps/attention"), queue_size=1,
                             buff_size=IMAGE_BUFF_SIZE),
            rospy.Subscriber(EVENTS_TOPIC, AttentionEvent, self._on_event, queue_size=100),
            rospy.Subscriber("/overtAttention/mode", Status, self._on_status, queue_size=10),
            rospy.Subscriber(topics.joint_states, JointState, self._on_joints, queue_size=10),
            rospy.Subscriber(topics.robot_pose, Pose2D, self._on_pose, queue_size=10),
        ]

    @staticmethod
    def _now_s() -> float:
        import rospy

        return rospy.get_time()

    def _image(self, entity: str):
        def on_image(msg: Image) -> None:
            try:
                frame = conv.image_from_msg(msg, self._now_s())
            except ValueError:
                return
            rr.set_time_seconds(TIMELINE, frame.stamp_s)
            rr.log(entity, rr.Image(np.ascontiguousarray(frame.pixels)))

        return on_image

    def _on_event(self, msg) -> None:
        stamp = msg.header.stamp.to_sec() if not msg.header.stamp.is_zero() else self._now_s()
        rr.set_time_seconds(TIMELINE, stamp)
        line = f"{msg.kind} [{msg.mode}]"
        if msg.target_id:
            line += f" {msg.target_id}"
        if math.isfinite(msg.score):
            line += f" score {msg.score:.3f}"
        if msg.runner_up_id:
            line += f" (runner-up {msg.runner_up_id} {msg.runner_up_score:.3f})"
        if msg.reason:
            line += f": {msg.reason}"
        level = rr.TextLogLevel.WARN if msg.kind in _WARNING_KINDS else rr.TextLogLevel.INFO
        rr.log("events", rr.TextLog(line, level=level))

    def _on_status(self, msg) -> None:
        """The status as a log line when it changes (it is published at 10 Hz)."""
        status = (msg.state, int(msg.value))
        if status == self._last_status:
            return
        self._last_status = status
        rr.set_time_seconds(TIMELINE, self._now_s())
        rr.log("events", rr.TextLog(f"status {msg.state} {msg.value}", level=rr.TextLogLevel.DEBUG))

    def _on_joints(self, msg: JointState) -> None:
        sample = conv.joint_state_from_msg(msg, self._now_s())
        if sample is None:
            return
        rr.set_time_seconds(TIMELINE, sample.stamp_s)
        rr.log("head/yaw", rr.Scalar(math.degrees(sample.yaw_rad)))
        rr.log("head/pitch", rr.Scalar(math.degrees(sample.pitch_rad)))

    def _on_pose(self, msg: Pose2D) -> None:
        pose = conv.pose_from_msg(msg, self._now_s())
        if pose is None:
            return
        rr.set_time_seconds(TIMELINE, pose.stamp_s)
        rr.log("base/heading", rr.Scalar(math.degrees(pose.theta_rad)))

    @staticmethod
    def flush() -> None:
        rr.disconnect()
