"""The mode lifecycle every attention mode follows.

A mode is a small state machine driven by the controller, one tick at a time:

* ``enter(now_s, request)`` runs once when the mode becomes active (also when the same mode is
  requested again): reset all of the mode's state here; nothing is sent yet.
* ``step(seen, now_s) -> Decision`` runs every control tick while the mode is active, on the tick's
  percepts resolved to world directions (:class:`~overt_attention.perception.resolve.Resolved`). It must be
  almost instantaneous and never block: waiting is a state (``until_s`` fields), not a sleep.
* ``exit(now_s)`` runs once when another mode takes over; release anything the mode holds (the
  motion it asked for is the motion layer's: the controller stops it on the switch).

Modes never import ROS and never read a clock: time and inputs come in as arguments.
"""

from __future__ import annotations

import abc
from dataclasses import dataclass
from typing import Optional, Tuple

from ..settings.config import Config
from ..perception.geometry import CameraSpec
from ..motion import MotionView
from ..perception.resolve import Resolved
from ..control.safety import SafetyEnvelope
from ..types import Decision, HeadPose, ModeName, ModeStatus

#: Where the head rests: centred, slightly up (the original node's home pose).
CENTRE_POSE = HeadPose(pitch_rad=-0.2, yaw_rad=0.0)


@dataclass(frozen=True)
class ModeRequest:
    """What ``set_mode`` asked for: the mode and, for location mode, the world point in metres."""

    mode: ModeName
    location_m: Tuple[float, float, float] = (0.0, 0.0, 0.0)


@dataclass(frozen=True)
class ModeContext:
    """What every mode may use: configuration, camera, envelope and the motion state.

    Percepts come to ``step`` already resolved (the pose of their capture time applied by the
    controller's resolve stage); ``motion`` is a read-only view of the gaze motion layer (is a base
    turn running, how much of it is left); modes move the head only through
    ``Decision(gaze=GazeRequest(...))``.
    """

    config: Config
    camera: CameraSpec
    envelope: SafetyEnvelope
    motion: Optional[MotionView] = None


class Mode(abc.ABC):
    """Base class of the attention modes (see the module docstring for the lifecycle)."""

    name: ModeName
    #: What the mode reports from the moment it is requested until its first decision.
    initial_status: ModeStatus = ModeStatus.DEFAULT
    #: The dead zone of this mode's gaze requests (degrees); ``None`` uses ``gazeDeadZone``. A mode
    #: aiming at a static point can afford a small one; one following noisy percepts cannot.
    gaze_dead_zone_deg: Optional[float] = None
    #: Whether the mode reads camera images: a shell receives them only while such a mode runs.
    reads_images: bool = False
    #: Whether the mode reads face messages (whose pixels may refer to the camera images' size).
    reads_faces: bool = False
    #: How often a timer tick steps the mode while none of its inputs has arrived since its last
    #: step (Hz; faces and voices wake a tick of their own, images count for a mode that reads
    #: them); ``None``: every tick. What no input triggers (a timeout, the end of a dwell) is then
    #: decided within one period of this rate.
    quiet_rate_hz: Optional[float] = None

    def __init__(self, context: ModeContext) -> None:
        self.context = context
        self.waiting_for: Tuple[str, ...] = ()
        """Inputs the mode needs and does not have yet (topic roles), for the shell's throttled log."""

    @abc.abstractmethod
    def enter(self, now_s: float, request: ModeRequest) -> None:
        """Reset the mode's state for a new request."""

    @abc.abstractmethod
    def step(self, seen: Resolved, now_s: float) -> Decision:
        """Decide what to do this tick on the resolved percepts ``seen``; never blocks."""

    def exit(self, now_s: float) -> None:
        """Release what the mode holds; the default has nothing to release.

        The motion the mode asked for is the motion layer's: the controller stops it on a switch.
        """

    @property
    def idle(self) -> bool:
        """True when the mode has nothing left to do until its inputs change (the loop may slow down)."""
        return False
