"""The supervised tick: no exception below the controller ends the loop or leaves the robot moving.

A tick that raises is caught here. The first failure of a kind is logged with its traceback, later
ones at most every few seconds with a count. The tick's answer is then the safe decision (the head
goal cancelled, so the head holds where it is, and the base stopped); the mode is re-entered on a
later tick, after a delay that doubles with every failure in a row; after ``max_failures_in_row``
failures in a row the mode stays held (head still, base stopped) until the next ``set_mode``, and
the supervisor says so. Shells call :meth:`set_mode` and :meth:`step` under one lock, so a mode
change is atomic with respect to the tick.
"""

from __future__ import annotations

import logging
import math
import traceback
from dataclasses import dataclass
from typing import Dict, Optional, Tuple

from ..control.controller import AttentionController, SetModeResult
from ..perception.geometry import point_to_head_angles, world_to_base
from .offline import TracedTick
from ..types import Action, BaseRotation, ModeStatus, Percepts, RobotPose
from .throttle import Throttle, with_count

LOGGER = logging.getLogger(__name__)

#: Failures in a row after which the mode is held until the next request.
MAX_FAILURES_IN_ROW = 5
#: The first re-entry waits this long; every further failure in a row doubles it (at most 8 s).
FIRST_RETRY_DELAY_S = 0.25
MAX_RETRY_DELAY_S = 8.0


@dataclass(frozen=True)
class SupervisorState:
    """What the supervisor reports (plain data for diagnostics and the heartbeat)."""

    errors_total: int
    failures_in_row: int
    held: bool
    last_error: str
    retry_at_s: Optional[float]


class TickSupervisor:
    """Runs :meth:`AttentionController.step` so that nothing it raises escapes."""

    def __init__(
        self,
        controller: AttentionController,
        *,
        max_failures_in_row: int = MAX_FAILURES_IN_ROW,
        first_retry_delay_s: float = FIRST_RETRY_DELAY_S,
        throttle_period_s: float = 5.0,
        logger: logging.Logger = LOGGER,
    ) -> None:
        self.controller = controller
        self.max_failures_in_row = max_failures_in_row
        self.first_retry_delay_s = first_retry_delay_s
        self._log = logger
        self._throttle = Throttle(throttle_period_s)
        self._request: Tuple[str, Tuple[float, float, float]] = ("disabled", (0.0, 0.0, 0.0))
        #: Accepted requests so far: with :attr:`request`, what a tick trace carries for a replay.
        self.requests_accepted = 0
        self._errors_total = 0
        self._failures_in_row = 0
        self._held = False
        self._last_error = ""
        self._retry_at_s: Optional[float] = None
        self._last_now_s = -math.inf

    # -- requests --------------------------------------------------------------------------------
    def set_mode(self, state: str, location_m: Tuple[float, float, float] = (0.0, 0.0, 0.0),
                 pose: Optional[RobotPose] = None) -> SetModeResult:
        """Forward a request; an accepted one ends a hold and restarts the count of failures.

        With the robot's latest ``pose``, a location the camera cannot look at (inside the head) is
        refused here, with the reason, instead of failing later in the mode.
        """
        try:
            problem = location_problem(self.controller, state, location_m, pose)
            if problem:
                return SetModeResult(False, problem)
            result = self.controller.set_mode(state, location_m)
        except Exception as error:  # a request must be answered whatever happens
            self._report("set_mode", error, math.inf)
            return SetModeResult(False, f"the request could not be handled: {error}")
        if result.success:
            self._request = (state, tuple(float(v) for v in location_m))  # type: ignore[assignment]
            self.requests_accepted += 1
            if self._held:
                self._log.warning("a new request ends the hold after %d failures", self._failures_in_row)
            self._held = False
            self._failures_in_row = 0
            self._retry_at_s = None
        return result

    @property
    def request(self) -> Tuple[str, Tuple[float, float, float]]:
        """The last accepted request: its state and location."""
        return self._request

    def traced(self, now_s: float, head_released: bool, inputs: Dict[str, Tuple[float, float, int]]) -> TracedTick:
        """The trace of a tick about to step: what a replay needs to step the core the same way.

        ``inputs``: role → (arrival, header stamp or 0, checksum or 0) of each input in the snapshot.
        """
        state, location = self._request
        return TracedTick(now_s, self.requests_accepted, state, location, head_released,
                          {role: arrived_s for role, (arrived_s, _, _) in inputs.items()},
                          {role: stamp_s for role, (_, stamp_s, _) in inputs.items() if stamp_s},
                          {role: checksum for role, (_, _, checksum) in inputs.items() if checksum})

    # -- the tick --------------------------------------------------------------------------------
    def step(self, percepts: Percepts, now_s: float) -> Action:
        """One supervised tick: the controller's decision, or the safe decision when it failed."""
        if now_s < self._last_now_s and self._retry_at_s is not None:
            self._retry_at_s = now_s  # the clock went back: a retry planned on the old clock is due
        self._last_now_s = now_s
        if self._held:
            return Action(self._status())
        if self._retry_at_s is not None:
            if now_s < self._retry_at_s:
                return Action(self._status())
            self._retry_at_s = None
            self._reenter()
        try:
            decision = self.controller.step(percepts, now_s)
        except Exception as error:
            return self._on_failure(error, now_s)
        if self._failures_in_row:
            self._log.warning("%s mode runs again after %d failed tick(s)", self._mode_name(), self._failures_in_row)
        self._failures_in_row = 0
        return decision

    def _on_failure(self, error: Exception, now_s: float) -> Action:
        self._errors_total += 1
        self._failures_in_row += 1
        self._report("tick", error, now_s)
        try:
            self.controller.planner.cancel(now_s)  # the head holds; a base turn in progress ends
        except Exception as cancel_error:
            self._report("cancel", cancel_error, now_s)
        if self._failures_in_row >= self.max_failures_in_row:
            self._held = True
            self._log.error("%s mode failed %d ticks in a row: held (head still, base stopped) until the next "
                            "set_mode request", self._mode_name(), self._failures_in_row)
        else:
            delay = min(self.first_retry_delay_s * 2 ** (self._failures_in_row - 1), MAX_RETRY_DELAY_S)
            self._retry_at_s = now_s + delay
        return Action(self._status(), cancel_head=True, base=BaseRotation(stop=True),
                        reason=f"tick failed: {type(error).__name__}: {error}; head held, base stopped")

    def _reenter(self) -> None:
        state, location = self._request
        try:
            self.controller.set_mode(state, location)
        except Exception as error:
            self._report("reenter", error, self._last_now_s)

    def _report(self, where: str, error: Exception, now_s: float) -> None:
        self._last_error = f"{type(error).__name__}: {error}"
        frame = traceback.extract_tb(error.__traceback__)[-1:] if error.__traceback__ else []
        key = f"{where}:{type(error).__name__}:{frame[0].filename}:{frame[0].lineno}" if frame else where
        first = self._throttle.is_first(key)
        held_back = self._throttle.report(key, now_s if math.isfinite(now_s) else 0.0)
        if held_back is None:
            return
        message = with_count(f"{where} failed in {self._mode_name()} mode: {self._last_error}", held_back)
        self._log.error(message, exc_info=(type(error), error, error.__traceback__) if first else None)

    # -- state -----------------------------------------------------------------------------------
    def _mode_name(self) -> str:
        try:
            return self.controller.mode.value
        except Exception:
            return "?"

    def _status(self) -> ModeStatus:
        try:
            return self.controller.status
        except Exception:
            return ModeStatus.DEFAULT

    @property
    def state(self) -> SupervisorState:
        return SupervisorState(self._errors_total, self._failures_in_row, self._held, self._last_error,
                               self._retry_at_s)


def location_problem(controller: AttentionController, state: str, location_m: Tuple[float, float, float],
                     pose: Optional[RobotPose]) -> str:
    """Why a location request cannot be served from ``pose`` ("" when it can, or when unknown)."""
    if state != "location" or pose is None:
        return ""
    try:
        point = [float(v) for v in location_m]
        if len(point) != 3 or not all(math.isfinite(v) for v in point):
            return ""  # the controller refuses it with its own reason
        point_to_head_angles(world_to_base(point, pose), controller.context.camera)
    except ValueError as error:
        return f"location ({point[0]:.2f}, {point[1]:.2f}, {point[2]:.2f}) m cannot be looked at: {error}"
    return ""
