"""The node's inputs: each message converted, checked and stored, or refused with a throttled warning.

A callback does only this and never raises: the conversion refuses what the wire cannot carry
(:class:`~overt_attention.ros.conversions.InvalidMessage`), the shared
:class:`~overt_attention.runtime.validation.InputValidator` refuses what the core must not see,
and the last good value stays in place. The control loop takes a :meth:`InputStore.snapshot`, in
which an input older than its age limit (wall time since its last good message) is left out: a
stale input is not acted on.
"""

from __future__ import annotations

import threading
import time
from typing import Callable, Dict, Optional, Tuple

import rospy

from ..runtime.health import HealthMonitor
from ..runtime.throttle import Throttle, with_count
from ..runtime.validation import Checked, InputValidator
from ..types import Percepts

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
                 lock: threading.Lock) -> None:
        self.topics = topics
        self.health = health
        self.validator = validator
        self._lock = lock
        self._latest: Dict[str, Tuple[float, object]] = {}
        self._throttle = Throttle(WARNING_PERIOD_S)
        self.refused_total = 0

    def accept(self, role: str, convert: Callable[[], object],
               check: Callable[[object, float], Checked]) -> bool:
        """Convert, check and store one message; True when it was stored. Never raises."""
        arrived_wall = time.monotonic()
        if self.health.input_received(role, arrived_wall):
            rospy.loginfo("%s: receiving %s", rospy.get_name(), self.topics[role])
        try:
            value = convert()
            if value is None:
                return False  # valid and empty (no face in view)
            with self._lock:
                checked = check(value, rospy.get_time())
            if not checked.ok:
                self._refuse(role, checked.problem, arrived_wall)
                return False
        except Exception as error:  # InvalidMessage, or anything a strange message provokes
            self._refuse(role, str(error) or type(error).__name__, arrived_wall)
            return False
        with self._lock:
            self._latest[role] = (arrived_wall, checked.value)
        return True

    def _refuse(self, role: str, problem: str, now_wall: float) -> None:
        self.refused_total += 1
        self.health.input_refused(role, problem)
        held_back = self._throttle.report(f"{role}:{problem[:40]}", now_wall)
        if held_back is not None:
            rospy.logwarn("%s: %s refused: %s; the last good value is kept", rospy.get_name(),
                          self.topics[role], with_count(problem, held_back))

    def snapshot(self, now_wall: Optional[float] = None) -> Percepts:
        """The fresh inputs, one consistent set."""
        now_wall = time.monotonic() if now_wall is None else now_wall
        fields = {}
        with self._lock:
            latest = list(self._latest.items())
        for role, (arrived, value) in latest:
            if now_wall - arrived <= MAX_INPUT_AGE_S[role]:
                fields[ROLE_FIELDS[role]] = value
        return Percepts(**fields)

    def forget(self, role: str) -> None:
        """Drop the stored value of ``role`` (its topic is no longer received)."""
        with self._lock:
            self._latest.pop(role, None)

    def latest(self, role: str):
        with self._lock:
            entry = self._latest.get(role)
        return entry[1] if entry is not None else None
