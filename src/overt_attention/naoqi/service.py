"""The ``OvertAttention`` NAOqi service: the ROS service's semantics for Choregraphe boxes and qi apps.

* ``setMode(state, x, y, z) -> int``: 1 when the request is accepted, 0 when refused (the mode then
  stays as it was); answers at once, the mode takes effect on the next tick, as over ROS.
* ``getMode() -> [state, value]``: the mode in force and its status integer (the ROS status topic's
  values: 0 idle, -1 default, 1 working, 2 success, 3 failure).
* signal ``modeChanged(state, value)``: raised whenever the pair changes.
"""

from __future__ import annotations

import logging
import math
import threading
from typing import Callable, Optional, Tuple

from ..runtime.status_wire import STATUS_WIRE_VALUES
from ..types import ModeName, ModeStatus
from . import require_qi

LOGGER = logging.getLogger(__name__)

SERVICE_NAME = "OvertAttention"

#: Accepts or refuses a request: (state, (x, y, z) metres) -> (accepted, message).
SetMode = Callable[[str, Tuple[float, float, float]], Tuple[bool, str]]
#: The mode in force and its status.
GetMode = Callable[[], Tuple[ModeName, ModeStatus]]


def wire_pair(mode: ModeName, status: ModeStatus) -> Tuple[str, int]:
    return mode.value, STATUS_WIRE_VALUES[status]


def make_service(set_mode: SetMode, get_mode: GetMode):
    """A qi service object over the shell's ``set_mode`` and ``get_mode`` (needs ``qi``)."""
    qi = require_qi()

    @qi.multiThreaded()
    class OvertAttention:
        """Overt attention for Pepper: set and read the attention mode."""

        def __init__(self) -> None:
            self.modeChanged = qi.Signal("(si)")
            self._lock = threading.Lock()
            self._last: Optional[Tuple[str, int]] = None

        @qi.bind(qi.Int32, [qi.String, qi.Double, qi.Double, qi.Double])
        def setMode(self, state, x, y, z):  # noqa: N802 (NAOqi's naming)
            try:
                location = (float(x), float(y), float(z))
            except (TypeError, ValueError):
                location = (math.nan, math.nan, math.nan)
            accepted, message = set_mode(str(state), location)
            (LOGGER.info if accepted else LOGGER.error)("setMode(%r, %s): %s", state, location, message)
            self.publish()
            return 1 if accepted else 0

        @qi.bind(qi.List(qi.Dynamic), [])
        def getMode(self):  # noqa: N802
            state, value = wire_pair(*get_mode())
            return [state, value]

        @qi.nobind
        def publish(self, current: Optional[Tuple[ModeName, ModeStatus]] = None) -> bool:
            """Raise ``modeChanged`` when the pair (``current``, or read now) differs from the last one raised."""
            pair = wire_pair(*(current if current is not None else get_mode()))
            with self._lock:  # raised in order: a later pair is never overtaken by an earlier one
                if pair == self._last:
                    return False
                self._last = pair
                self.modeChanged(pair[0], pair[1])
            return True

    return OvertAttention()
