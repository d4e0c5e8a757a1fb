"""The node's tick trace: each tick's time, requests and the arrival of each input its snapshot held.

Published on :data:`TICKS_TOPIC` only while someone subscribes (``overt-attention record``), so a
node nobody records pays one connection count per tick. With the trace, ``overt-attention replay``
steps the core at the node's own tick times with the messages the node's snapshots held, and decides
as the node did, whatever the load on the machine moved its ticks by (see :mod:`overt_attention.runtime.offline`).
"""

from __future__ import annotations

import io
import zlib
from typing import Dict, Tuple

import rospy

from ..runtime.offline import TracedTick
from .messages import TickTrace

TICKS_TOPIC = "/overtAttention/ticks"
#: Ticks held for a slow subscriber: 20 s at 50 Hz (a few hundred bytes each).
QUEUE_SIZE = 1000


class TickTracer:
    """Publishes one :class:`TickTrace` per stepped tick while the trace has a subscriber."""

    def __init__(self) -> None:
        self._publisher = rospy.Publisher(TICKS_TOPIC, TickTrace, queue_size=QUEUE_SIZE)

    def wanted(self) -> bool:
        return self._publisher.get_num_connections() > 0

    def publish(self, tick: TracedTick) -> None:
        self._publisher.publish(trace_to_msg(tick))


def trace_to_msg(tick: TracedTick) -> TickTrace:
    msg = TickTrace()
    msg.stamp_s = tick.now_s
    msg.requests = tick.requests
    msg.request_state = tick.request_state
    msg.request_location.x, msg.request_location.y, msg.request_location.z = tick.request_location_m
    msg.head_released = tick.head_released
    msg.roles = list(tick.arrivals_s)
    msg.arrivals_s = [tick.arrivals_s[role] for role in msg.roles]
    msg.header_stamps_s = [tick.header_stamps_s.get(role, 0.0) for role in msg.roles]
    msg.checksums = [tick.checksums.get(role, 0) for role in msg.roles]
    return msg


def trace_from_msg(msg) -> TracedTick:
    location: Tuple[float, float, float] = (msg.request_location.x, msg.request_location.y, msg.request_location.z)
    arrivals_s: Dict[str, float] = dict(zip(msg.roles, msg.arrivals_s))
    stamps_s = {role: stamp_s for role, stamp_s in zip(msg.roles, msg.header_stamps_s) if stamp_s}
    checksums = {role: checksum for role, checksum in zip(msg.roles, msg.checksums) if checksum}
    return TracedTick(msg.stamp_s, msg.requests, msg.request_state, location, msg.head_released, arrivals_s,
                      stamps_s, checksums)


def message_checksum(msg) -> int:
    """CRC-32 of a message's serialised bytes: the same message gives the same number in any process."""
    buffer = io.BytesIO()
    msg.serialize(buffer)
    return zlib.crc32(buffer.getvalue()) or 1  # 0 means "none" in the trace
