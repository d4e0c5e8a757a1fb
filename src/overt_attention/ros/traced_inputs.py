"""The inputs each traced tick held, found in a recording.

A message with a header (joint states, camera) is the recorded one with the header stamp the node
traced; one without (faces, sound, pose) the one with the checksum of its bytes the node traced.
Of equal ones, and when the trace has neither, the one nearest the node's arrival (the node and the
recorder receive every message on their own connections, a few milliseconds apart). The bag is read once, in time order, holding a few seconds of each
role's messages (a camera at 30 Hz: about 90 frames), so a long recording needs little memory.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass, field
from typing import Deque, Dict, Iterator, Optional, Tuple, Union

from ..runtime.inputs import MAX_INPUT_AGE_S
from ..runtime.offline import Arrival, TracedTick
from .tick_trace import TICKS_TOPIC, message_checksum, trace_from_msg

#: A traced tick is resolved once the bag has passed its time by this much (the recorder may receive
#: an input after the trace of the tick that used it).
LOOKAHEAD_S = 0.5
#: A message the node received this soon after the recording's first of its role, or before it,
#: may be one the recorder never got (it was still subscribing).
EARLY_MARGIN_S = 0.1
#: Messages held per role: the oldest input a snapshot holds (2 s), the look-ahead, and a margin.
WINDOW_S = max(MAX_INPUT_AGE_S.values()) + LOOKAHEAD_S + 0.5


@dataclass
class MatchReport:
    """How the recording's messages matched the trace: ticks, inputs, and per role the largest
    time between the node's arrival and the recorder's."""

    ticks: int = 0
    inputs: int = 0
    identified: int = 0  # by the header stamp or the checksum the node traced
    before_recording: int = 0  # arrived at the node before the recorder received anything of its role
    #: Stored by the node before the tick trace had a subscriber: without a header stamp, such an
    #: input has no checksum either (one is computed only while the trace is recorded), so the
    #: nearest recorded message stands in.
    untraced: int = 0
    unmatched: int = 0
    #: Per role, inputs whose traced stamp or checksum no recorded message has: the recorder never
    #: got them (a publisher drops the oldest of its queue for a subscriber that falls behind, the
    #: recorder as well as rosbag), so the nearest stands in.
    missing: Dict[str, int] = field(default_factory=dict)
    worst_offset_s: Dict[str, float] = field(default_factory=dict)

    def matched(self, role: str, offset_s: float, identified: bool, before_recording: bool = False,
                traced: bool = False) -> None:
        """``traced``: the node traced the input's stamp or checksum."""
        self.inputs += 1
        if identified:
            self.identified += 1
        elif before_recording:
            self.before_recording += 1
        elif not traced:
            self.untraced += 1
        else:
            self.missing[role] = self.missing.get(role, 0) + 1
        self.worst_offset_s[role] = max(self.worst_offset_s.get(role, 0.0), offset_s)

    @property
    def missing_total(self) -> int:
        return sum(self.missing.values())

    def describe(self) -> str:
        offsets = ", ".join(f"{role} {offset_s * 1000:.1f}" for role, offset_s in sorted(self.worst_offset_s.items()))
        return (f"{self.ticks} traced ticks; {self.inputs} inputs matched to recorded messages "
                f"({self.identified} by header stamp or checksum, {self.before_recording} that arrived before "
                f"the recording began by the nearest, {self.untraced} stored before the trace began by the "
                f"nearest), {self.unmatched} not found, {self.missing_total} missing "
                f"from the recording ({', '.join(f'{r} {n}' for r, n in sorted(self.missing.items())) or '-'}); "
                f"largest arrival offsets (ms): {offsets or '-'}")


def has_trace(bag) -> bool:
    return TICKS_TOPIC in bag.get_type_and_topic_info().topics


def traced_ticks(bag, converter, report: Optional[MatchReport] = None, *, camera_frames: bool = False
                 ) -> Iterator[Union[Tuple[TracedTick, Dict[str, object]], Arrival]]:
    """Every traced tick of the bag with the value of each input it held (converted as the node did).

    With ``camera_frames``, every camera message also comes, as an :class:`Arrival` in its time order
    among the ticks (for a video of the replay).
    """
    report = MatchReport() if report is None else report
    # role → (bag time, message, checksum of a message without a header)
    windows: Dict[str, Deque[Tuple[float, object, Optional[int]]]] = {role: deque() for role in converter.roles.values()}
    pending: Deque[Tuple[float, object]] = deque()  # (time, a traced tick or a camera message), in time order
    cache: Dict[str, Tuple[Tuple[float, Optional[float], Optional[int]], object]] = {}
    first_s: Dict[str, float] = {}  # role -> the first recorded message's time
    topics = list(converter.roles) + [TICKS_TOPIC]
    for topic, msg, stamp in bag.read_messages(topics=topics):
        t_s = stamp.to_sec()
        while pending and pending[0][0] + LOOKAHEAD_S <= t_s:
            yield _resolved(pending.popleft()[1], windows, converter, cache, report, first_s)
        if topic == TICKS_TOPIC:
            tick = trace_from_msg(msg)
            pending.append((tick.now_s, tick))
            continue
        role = converter.roles[topic]
        first_s.setdefault(role, t_s)
        window = windows[role]
        window.append((t_s, msg, None if hasattr(msg, "header") else message_checksum(msg)))
        while window and window[0][0] < t_s - WINDOW_S:
            window.popleft()
        if camera_frames and role == "Camera":
            pending.append((t_s, (role, t_s, msg)))
    while pending:
        yield _resolved(pending.popleft()[1], windows, converter, cache, report, first_s)


def _resolved(tick, windows, converter, cache, report: MatchReport, first_s: Dict[str, float]):
    if not isinstance(tick, TracedTick):  # a camera message for the video
        role, t_s, msg = tick
        return Arrival(t_s, role, converter.value_at(role, msg, t_s))
    report.ticks += 1
    values: Dict[str, object] = {}
    for role, arrived_s in tick.arrivals_s.items():
        # Several messages of a role can arrive at one ROS time (a simulator's clock behind its
        # messages): the same arrival is the same message only with the same stamp and checksum.
        identity = (arrived_s, tick.header_stamps_s.get(role), tick.checksums.get(role))
        if role in cache and cache[role][0] == identity:
            values[role] = cache[role][1]
            continue
        window = windows.get(role)
        if not window:
            report.unmatched += 1
            continue
        stamp_s, checksum = tick.header_stamps_s.get(role), tick.checksums.get(role)
        (recorded_s, msg, _), identified = _match(window, arrived_s, stamp_s, checksum)
        # The node may hold a message it received before the recorder had subscribed.
        early = arrived_s < first_s.get(role, math.inf) + EARLY_MARGIN_S
        report.matched(role, abs(recorded_s - arrived_s), identified, early,
                       traced=stamp_s is not None or checksum is not None)
        values[role] = converter.value_at(role, msg, arrived_s)
        cache[role] = (identity, values[role])
    return tick, values


def _match(window, arrived_s: float, header_stamp_s: Optional[float], checksum: Optional[int]):
    """The message with the node's header stamp or checksum (the nearest such to its arrival), else
    the one nearest its arrival."""
    if header_stamp_s is not None:
        same = [entry for entry in window if entry[1].header.stamp.to_sec() == header_stamp_s]
    elif checksum is not None:
        same = [entry for entry in window if entry[2] == checksum]
    else:
        same = []
    return min(same or window, key=lambda entry: abs(entry[0] - arrived_s)), bool(same)
