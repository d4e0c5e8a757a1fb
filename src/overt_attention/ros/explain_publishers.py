"""The node's explanation topics: the debug images, the gaze target and the events.

The image topics are created at start and rendered and published only while someone subscribes
(``get_num_connections``), each at most at its rate, so nobody watching costs nothing. Rendering
runs on its own thread (:meth:`ExplanationPublishers.render_due`), never in the control tick; the
tick only hands over its events and the gaze target, which are cheap.
"""

from __future__ import annotations

import math
from typing import Callable, Dict, Iterable, Optional

import numpy as np
import rospy
from geometry_msgs.msg import PointStamped
from sensor_msgs.msg import Image

from ..explanation.events import AttentionEvent
from ..explanation.throttle import Throttle
from .debug_topics import (
    ATTENTION_IMAGE_TOPIC, CAMERA_IMAGE_TOPIC, DEBUG_IMAGE_RATE_HZ, DEBUG_IMAGE_TOPICS, EVENTS_TOPIC,
    GAZE_TARGET_TOPIC, SALIENCY_IMAGE_TOPIC, WORLD_FRAME,
)
from .messages import AttentionEvent as AttentionEventMsg
from .publishing import publish_unless_shutting_down

__all__ = ["ExplanationPublishers", "event_to_msg", "image_msg", "CAMERA_IMAGE_TOPIC", "SALIENCY_IMAGE_TOPIC",
           "ATTENTION_IMAGE_TOPIC"]


def event_to_msg(event: AttentionEvent, frame_id: str = WORLD_FRAME) -> AttentionEventMsg:
    msg = AttentionEventMsg()
    msg.header.stamp = rospy.Time.from_sec(max(event.stamp_s, 0.0))
    msg.header.frame_id = frame_id
    msg.kind = event.kind.value
    msg.mode = event.mode.value
    msg.target_id = event.target_id
    if event.direction_world is not None:
        msg.direction.x, msg.direction.y, msg.direction.z = event.direction_world
    msg.score = float(event.score)
    msg.runner_up_id = event.runner_up_id
    msg.runner_up_score = float(event.runner_up_score)
    msg.reason = event.reason
    return msg


def image_msg(pixels: np.ndarray, stamp_s: float) -> Image:
    """An ``rgb8`` Image of an (H, W, 3) uint8 array."""
    msg = Image()
    msg.header.stamp = rospy.Time.from_sec(max(stamp_s, 0.0))
    msg.height, msg.width = int(pixels.shape[0]), int(pixels.shape[1])
    msg.encoding = "rgb8"
    msg.step = msg.width * 3
    msg.data = np.ascontiguousarray(pixels, dtype=np.uint8).tobytes()
    return msg


class ExplanationPublishers:
    """The five explanation topics; images only on demand and rate-limited."""

    def __init__(self, rate_hz: float = DEBUG_IMAGE_RATE_HZ) -> None:
        self.images = {topic: rospy.Publisher(topic, Image, queue_size=1) for topic in DEBUG_IMAGE_TOPICS}
        self.gaze_target = rospy.Publisher(GAZE_TARGET_TOPIC, PointStamped, queue_size=1)
        self.events = rospy.Publisher(EVENTS_TOPIC, AttentionEventMsg, queue_size=200)
        self._throttles = {topic: Throttle(rate_hz) for topic in DEBUG_IMAGE_TOPICS}
        self.published: Dict[str, int] = {topic: 0 for topic in DEBUG_IMAGE_TOPICS}
        self.events_published = 0

    def wanted(self, topic: str, now_s: float, *, also: bool = False) -> bool:
        """True when ``topic`` has a subscriber (or ``also``: a window shows it) and its period has passed."""
        return (also or self.images[topic].get_num_connections() > 0) and self._throttles[topic].ready(now_s)

    def render_due(self, now_s: float, renderers: Dict[str, Callable[[], Optional[np.ndarray]]],
                   stamp_s: float, *, windows: bool = False) -> Dict[str, np.ndarray]:
        """Render and publish each image that is wanted now; returns what was rendered (for windows)."""
        rendered: Dict[str, np.ndarray] = {}
        for topic, render in renderers.items():
            if not self.wanted(topic, now_s, also=windows):
                continue
            pixels = render()
            if pixels is None:
                continue
            rendered[topic] = pixels
            if self.images[topic].get_num_connections() > 0:
                publish_unless_shutting_down(self.images[topic], image_msg(pixels, stamp_s))
                self.published[topic] += 1
        return rendered

    def publish_events(self, events: Iterable[AttentionEvent]) -> None:
        for event in events:
            publish_unless_shutting_down(self.events, event_to_msg(event))
            self.events_published += 1

    def publish_gaze_target(self, point_world, stamp_s: float) -> None:
        if point_world is None or not all(math.isfinite(v) for v in point_world):
            return
        msg = PointStamped()
        msg.header.stamp = rospy.Time.from_sec(max(stamp_s, 0.0))
        msg.header.frame_id = WORLD_FRAME
        msg.point.x, msg.point.y, msg.point.z = (float(v) for v in point_world)
        publish_unless_shutting_down(self.gaze_target, msg)
