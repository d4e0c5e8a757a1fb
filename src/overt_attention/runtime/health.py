"""Health bookkeeping as plain data: what the loop achieves, how each input fares, what to report.

The shell feeds it from its threads (``tick_done``, ``input_received``, ``input_refused``) and reads
:meth:`HealthMonitor.report` from its reporter; one lock keeps the two apart. Times are on a
monotonic clock (wall time), so a ROS clock that jumps does not distort rates or ages. Memory is
fixed: a ring of recent tick times and one record per input.
"""

from __future__ import annotations

import collections
import enum
import threading
from dataclasses import dataclass, field
from typing import Deque, Dict, List, Optional, Tuple

#: Ticks remembered for the achieved rate.
RATE_WINDOW = 50
#: The loop is stalled when no tick has ended for this many control periods (and at least 1 s).
STALL_PERIODS = 10
MIN_STALL_S = 1.0


class Level(enum.IntEnum):
    """The levels of diagnostic_msgs/DiagnosticStatus (OK, WARN, ERROR, STALE)."""

    OK = 0
    WARN = 1
    ERROR = 2
    STALE = 3


@dataclass(frozen=True)
class Entry:
    """One status line: a level, a name, a message and key/value details (a DiagnosticStatus)."""

    level: Level
    name: str
    message: str
    values: Tuple[Tuple[str, str], ...] = ()


@dataclass
class InputRecord:
    """What is known of one input: arrivals, refusals and the last problem."""

    topic: str
    max_age_s: Optional[float]
    received: int = 0
    refused: int = 0
    last_received_s: Optional[float] = None
    last_problem: str = ""
    subscribed: bool = True
    arrivals: Deque[float] = field(default_factory=lambda: collections.deque(maxlen=RATE_WINDOW))

    def rate_hz(self, now_s: float) -> float:
        recent = [t for t in self.arrivals if now_s - t <= 5.0]
        if len(recent) < 2:
            return 0.0
        return (len(recent) - 1) / max(recent[-1] - recent[0], 1e-6)


@dataclass(frozen=True)
class LoopReport:
    configured_rate_hz: float
    achieved_rate_hz: float
    last_tick_s: float
    worst_tick_s: float
    ticks: int
    since_last_tick_s: Optional[float]
    stalled: bool


class HealthMonitor:
    """Counts and times what the loop and the inputs do; turns it into status entries."""

    def __init__(self, node_name: str, configured_rate_hz: float, inputs: Dict[str, Tuple[str, Optional[float]]]) -> None:
        self.node_name = node_name
        self.configured_rate_hz = configured_rate_hz
        self._lock = threading.Lock()
        self._tick_ends: Deque[float] = collections.deque(maxlen=RATE_WINDOW)
        self._last_tick_s = 0.0
        self._worst_tick_s = 0.0
        self._ticks = 0
        self._inputs = {role: InputRecord(topic, max_age) for role, (topic, max_age) in inputs.items()}
        self.head_server = "unknown"
        self.mode = "disabled"
        self.status = ""
        self.notes: List[str] = []

    # -- fed by the shell ------------------------------------------------------------------------
    def tick_done(self, end_s: float, duration_s: float) -> None:
        with self._lock:
            self._tick_ends.append(end_s)
            self._last_tick_s = duration_s
            self._worst_tick_s = max(self._worst_tick_s, duration_s)
            self._ticks += 1

    def input_received(self, role: str, now_s: float) -> bool:
        """Note an arrival; True for the input's first message."""
        with self._lock:
            record = self._inputs[role]
            record.received += 1
            record.last_received_s = now_s
            record.arrivals.append(now_s)
            return record.received == 1

    def input_subscribed(self, role: str, subscribed: bool) -> None:
        """Note that the shell receives this input now, or not (no mode in use reads it)."""
        with self._lock:
            self._inputs[role].subscribed = subscribed

    def input_refused(self, role: str, problem: str) -> None:
        with self._lock:
            record = self._inputs[role]
            record.refused += 1
            record.last_problem = problem

    def last_tick_end_s(self) -> Optional[float]:
        with self._lock:
            return self._tick_ends[-1] if self._tick_ends else None

    # -- read by the reporter --------------------------------------------------------------------
    def loop(self, now_s: float, started_s: float) -> LoopReport:
        with self._lock:
            ends = list(self._tick_ends)
            last_end = ends[-1] if ends else None
            since = now_s - (last_end if last_end is not None else started_s)
            achieved = (len(ends) - 1) / (ends[-1] - ends[0]) if len(ends) >= 2 and ends[-1] > ends[0] else 0.0
            if last_end is not None and since > 1.0:
                achieved = 0.0
            stall_after = max(MIN_STALL_S, STALL_PERIODS / self.configured_rate_hz)
            return LoopReport(self.configured_rate_hz, achieved, self._last_tick_s, self._worst_tick_s,
                              self._ticks, None if last_end is None else since, since > stall_after)

    def entries(self, now_s: float, started_s: float, *, errors: int, failures_in_row: int, held: bool,
                last_error: str) -> List[Entry]:
        """Status entries: the loop, the head action server, and one per input."""
        loop = self.loop(now_s, started_s)
        if loop.stalled:
            level, message = Level.ERROR, f"control loop STALLED: no tick for {loop.since_last_tick_s or 0.0:.1f} s"
        elif held:
            level, message = Level.ERROR, f"{self.mode} mode held after {failures_in_row} failed ticks in a row"
        elif failures_in_row:
            level, message = Level.WARN, f"running; {failures_in_row} failed tick(s) in a row"
        else:
            level, message = Level.OK, "running"
        values = (
            ("mode", self.mode), ("status", self.status),
            ("loop rate configured (Hz)", f"{loop.configured_rate_hz:.1f}"),
            ("loop rate achieved (Hz)", f"{loop.achieved_rate_hz:.1f}"),
            ("last tick (ms)", f"{loop.last_tick_s * 1e3:.2f}"), ("worst tick (ms)", f"{loop.worst_tick_s * 1e3:.2f}"),
            ("ticks", str(loop.ticks)), ("errors", str(errors)), ("failures in a row", str(failures_in_row)),
            ("last error", last_error), ("head action server", self.head_server),
        ) + tuple(("note", note) for note in self.notes[-3:])
        out = [Entry(level, f"{self.node_name}: control loop", message, values)]
        server_level = Level.OK if self.head_server == "connected" else Level.WARN
        out.append(Entry(server_level, f"{self.node_name}: head action server", self.head_server))
        with self._lock:
            records = list(self._inputs.items())
            out.extend(self._input_entry(role, record, now_s) for role, record in records)
        return out

    def _input_entry(self, role: str, record: InputRecord, now_s: float) -> Entry:
        age = None if record.last_received_s is None else now_s - record.last_received_s
        if not record.subscribed:
            level, message = Level.OK, "not subscribed: the mode in use does not read it"
        elif age is None:
            level, message = Level.WARN, "no message yet"
        elif record.max_age_s is not None and age > record.max_age_s:
            level, message = Level.STALE, f"stale: last message {age:.1f} s ago"
        else:
            level, message = Level.OK, "receiving"
        if record.last_problem and level is Level.OK:
            level, message = Level.WARN, f"receiving; {record.refused} refused"
        values = (
            ("topic", record.topic), ("age (s)", "none" if age is None else f"{age:.2f}"),
            ("rate (Hz)", f"{record.rate_hz(now_s):.1f}"), ("received", str(record.received)),
            ("refused", str(record.refused)), ("last problem", record.last_problem),
        )
        return Entry(level, f"{self.node_name}: input {role}", message, values)


def summary_line(entries: List[Entry]) -> str:
    """One line for the heartbeat saying what the diagnostics say."""
    loop = entries[0]
    details = dict(loop.values)
    quiet = [dict(e.values)["topic"] for e in entries[2:] if e.level is not Level.OK]
    line = (f"{loop.message}; mode {details['mode']}; loop {details['loop rate achieved (Hz)']}/"
            f"{details['loop rate configured (Hz)']} Hz, worst tick {details['worst tick (ms)']} ms; "
            f"errors {details['errors']}; head action server {details['head action server']}")
    if quiet:
        line += "; not receiving (or stale/refusing): " + ", ".join(quiet)
    return line
