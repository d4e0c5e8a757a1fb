"""Names of the node's explanation topics, shared by the node, the live view and the recorder."""

from __future__ import annotations

CAMERA_IMAGE_TOPIC = "/overtAttention/debug/camera"
SALIENCY_IMAGE_TOPIC = "/overtAttention/debug/saliency"
ATTENTION_IMAGE_TOPIC = "/overtAttention/debug/attention"
DEBUG_IMAGE_TOPICS = (CAMERA_IMAGE_TOPIC, SALIENCY_IMAGE_TOPIC, ATTENTION_IMAGE_TOPIC)
EVENTS_TOPIC = "/overtAttention/events"
GAZE_TARGET_TOPIC = "/overtAttention/gaze_target"
#: The world frame of the gaze target and of event directions (the localisation frame).
WORLD_FRAME = "map"
#: Default rate limit of the debug images (each topic), Hz.
DEBUG_IMAGE_RATE_HZ = 5.0
