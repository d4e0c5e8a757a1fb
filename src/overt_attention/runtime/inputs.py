"""A shell's inputs: each value converted, checked and stored, or refused with a throttled warning.

A shell's callback or reader does only this and never raises: the shell's conversion refuses what
its wire cannot carry, the shared :class:`~overt_attention.runtime.validation.InputValidator`
refuses what the core must not see, and the last good value stays in place. The control loop takes a :meth:`InputStore.snapshot`, in
which an input older than its age limit (wall time since its last good message) is left out: a
stale input is not acted on.
"""

from __future__ import annotations

import threading
import time
from typing import TYPE_CHECKING, Callable, Dict, Optional, Tuple

from ..types import Percepts
from .health import HealthMonitor
from .throttle import Throttle, with_count
from .validation import Checked, InputValidator

if TYPE_CHECKING:
    from .loop import Log

#: Roles, in the order of the status lines, with the snapshot field each one fills.
ROLE_FIELDS = {
    "JointStates": "joints",
    "FaceDetection": "faces",
    "SoundLocalization": "sound",
    "RobotPose": "pose",
    "Camera": "image",
}
#: Wall-clock age beyond which an input is stale and left out of the snapshot (seconds).
MAX_INPUT_AGE_S = {
    "JointStates": 1.0,
    "FaceDetection": 2.0,
    "SoundLocalization": 2.0,
    "RobotPose": 1.0,
    "Camera": 2.0,
}
WARNING_PERIOD_S = 5.0


class InputStore:
    """The latest good value of each input, under a lock of its own, with the health records fed."""

    def __init__(self, topics: Dict[str, str], health: HealthMonitor, validator: InputValidator,
                 lock: threading.Lock, *, clock: Callable[[], float], log: "Log") -> None:
        self.topics = topics
        self._clock = clock
        self._log = log
        self.health = health
        self.validator = validator
        self._lock = lock
        self._latest: Dict[str, Tuple[float, object]] = {}
        #: The ROS time each stored value arrived at (the time its conversion used), its message's
        #: header stamp (0: none) and checksum (0: not asked): what identifies it in the tick trace.
        self._arrivals_s: Dict[str, Tuple[float, float, int]] = {}
        #: Whether the tick trace is recorded (set by the node): only then are checksums computed.
        self.traced: Callable[[], bool] = lambda: False
        self._throttle = Throttle(WARNING_PERIOD_S)
        self.refused_total = 0
        self._stored: Dict[str, int] = {}

    def accept(self, role: str, convert: Callable[[float], object],
               check: Callable[[object, float], Checked], header_stamp_s: float = 0.0,
               checksum: Callable[[], int] = lambda: 0) -> bool:
        """Convert (at the arrival's ROS time), check and store one message; True when stored. Never raises.

        ``header_stamp_s`` (0: none) or ``checksum()`` (asked only while the tick trace is recorded)
        identify the message in the trace.
        """
        arrived_wall = time.monotonic()
        arrived_s = self._clock()
        if self.health.input_received(role, arrived_wall):
            self._log.info("receiving %s", self.topics[role])
        try:
            value = convert(arrived_s)
            identity = checksum() if self.traced() else 0
            if value is None:
                return False  # valid and empty (no face in view)
            with self._lock:
                checked = check(value, arrived_s)
            if not checked.ok:
                self._refuse(role, checked.problem, arrived_wall)
                return False
        except Exception as error:  # the shell's InvalidMessage, or anything a strange value provokes
            self._refuse(role, str(error) or type(error).__name__, arrived_wall)
            return False
        with self._lock:
            self._latest[role] = (arrived_wall, checked.value)
            self._arrivals_s[role] = (arrived_s, header_stamp_s, identity)
            self._stored[role] = self._stored.get(role, 0) + 1
        return True

    def stored_count(self, role: str) -> int:
        """How many values of ``role`` were stored so far (the loop tells a new image by it)."""
        return self._stored.get(role, 0)

    def _refuse(self, role: str, problem: str, now_wall: float) -> None:
        self.refused_total += 1
        self.health.input_refused(role, problem)
        held_back = self._throttle.report(f"{role}:{problem[:40]}", now_wall)
        if held_back is not None:
            self._log.warning("%s refused: %s; the last good value is kept", self.topics[role],
                              with_count(problem, held_back))

    def snapshot(self, now_wall: Optional[float] = None) -> Percepts:
        """The fresh inputs, one consistent set."""
        return self.traced_snapshot(now_wall)[0]

    def traced_snapshot(self, now_wall: Optional[float] = None
                        ) -> Tuple[Percepts, Dict[str, Tuple[float, float, int]]]:
        """The fresh inputs, and of each one (by role) its ROS arrival time, header stamp and checksum."""
        now_wall = time.monotonic() if now_wall is None else now_wall
        fields, arrivals_s = {}, {}
        with self._lock:
            latest = [(role, arrived, value, self._arrivals_s[role]) for role, (arrived, value) in self._latest.items()]
        for role, arrived, value, arrived_s in latest:
            if now_wall - arrived <= MAX_INPUT_AGE_S[role]:
                fields[ROLE_FIELDS[role]] = value
                arrivals_s[role] = arrived_s
        return Percepts(**fields), arrivals_s

    def ages_s(self, now_wall: Optional[float] = None) -> Dict[str, Optional[float]]:
        """Wall-clock age of each input's last good message, by snapshot field (None: never came)."""
        now_wall = time.monotonic() if now_wall is None else now_wall
        return {field: (now_wall - self._latest[role][0]) if role in self._latest else None
                for role, field in ROLE_FIELDS.items()}

    def forget(self, role: str) -> None:
        """Drop the stored value of ``role`` (its topic is no longer received)."""
        with self._lock:
            self._latest.pop(role, None)
            self._arrivals_s.pop(role, None)

    def latest(self, role: str):
        with self._lock:
            entry = self._latest.get(role)
        return entry[1] if entry is not None else None
