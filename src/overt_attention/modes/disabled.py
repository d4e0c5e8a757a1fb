"""Disabled mode: centre the head once, stop the base, then stay still."""

from __future__ import annotations

from ..perception.resolve import Resolved
from ..types import Decision, GazeRequest, ModeName, ModeStatus
from .base import CENTRE_POSE, Mode, ModeRequest


class DisabledMode(Mode):
    """Centres the head (yaw 0, pitch −0.2 rad) and stops the base on entry, then does nothing.

    States: ``centring`` (the first tick after entry asks for the centre, head only, and stops the
    base) → ``still``. In ``still`` the mode is idle: nothing more is sent and, once the centring
    move has ended, the loop may run slowly.
    """

    name = ModeName.DISABLED
    initial_status = ModeStatus.IDLE

    def __init__(self, context) -> None:
        super().__init__(context)
        self._centred = False

    def enter(self, now_s: float, request: ModeRequest) -> None:
        self._centred = False

    def step(self, seen: Resolved, now_s: float) -> Decision:
        if self._centred:
            return Decision(ModeStatus.IDLE)
        self._centred = True
        return Decision(
            ModeStatus.IDLE,
            gaze=GazeRequest(CENTRE_POSE, allow_base=False, stop_base=True),
            reason="disabled: centring the head and stopping the base",
        )

    @property
    def idle(self) -> bool:
        return self._centred
