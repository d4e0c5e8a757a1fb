"""The attention controller: the mode table, mode switching, and the safety gate on every command.

Mode switching lives here and nowhere else. ``set_mode`` answers at once; the new mode takes
effect on the next ``step``, which also pre-empts the running motion (the head goal is cancelled, a
base turn stopped). Gaze requests go through the one motion planner here, and every head goal and
base command passes through :class:`~overt_attention.control.safety.SafetyEnvelope` before it reaches the
shell.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass, replace
from typing import Dict, Optional, Tuple, Type

from ..settings.config import Config
from ..perception.geometry import CAMERAS
from ..modes.base import Mode, ModeContext, ModeRequest
from ..modes.registry import MODE_TABLE
from ..motion import GazeMotionPlanner, MotionConfig, MotionView
from ..evaluation.motion_metrics import ShiftRecorder
from ..perception.limits import admissible, percept_problems
from ..perception.resolve import Resolver
from ..runtime.throttle import Throttle, with_count
from .safety import SafetyEnvelope
from ..types import Action, Decision, ModeName, ModeStatus, Percepts

LOGGER = logging.getLogger(__name__)

#: Percepts left out of a tick are logged at most this often per input (seconds of the core's clock).
REFUSAL_LOG_PERIOD_S = 5.0
#: Names the service accepts for each mode (the design document says "seek").
ALIASES: Dict[str, ModeName] = {"seek": ModeName.SEEKING}


def validate_mode_table(table: Dict[ModeName, Type[Mode]]) -> None:
    """Check the table once at start-up: every entry's class must declare the mode it serves."""
    problems = [
        f"mode table entry {name.value!r} maps to {cls.__name__}, which serves {getattr(cls, 'name', None)!r}"
        for name, cls in table.items()
        if getattr(cls, "name", None) is not name
    ]
    if ModeName.DISABLED not in table:
        problems.append("the mode table needs 'disabled': it is the start and safe mode")
    if problems:
        raise ValueError("invalid mode table: " + "; ".join(problems))


@dataclass(frozen=True)
class SetModeResult:
    """The answer to a ``set_mode`` request."""

    success: bool
    message: str


class AttentionController:
    """Owns the active mode and the gaze motion layer; turns percepts into safe decisions, tick by tick.

    Modes say where to look (``Decision.gaze``); the one :class:`~overt_attention.motion.GazeMotionPlanner`
    here turns that into a smooth head trajectory and, beyond the realignment threshold or for a
    scheduled request that asks for one (seeking), a base turn with the head counter-rotating. The returned
    :class:`~overt_attention.types.Action` carries what the shell sends: ``head`` (the trajectory),
    ``base`` (the base command of this tick) and ``cancel_head``.
    """

    def __init__(
        self,
        config: Config,
        *,
        envelope: Optional[SafetyEnvelope] = None,
        mode_table: Optional[Dict[ModeName, Type[Mode]]] = None,
        motion_config: Optional[MotionConfig] = None,
    ) -> None:
        self.mode_table = dict(mode_table or MODE_TABLE)
        validate_mode_table(self.mode_table)
        self.envelope = envelope or SafetyEnvelope()
        self.planner = GazeMotionPlanner(
            motion_config or config.motion,
            head_limits=self.envelope.head,
            base_limits=self.envelope.base,
        )
        self.context = ModeContext(
            config=config,
            camera=CAMERAS[config.camera],
            envelope=self.envelope,
            motion=MotionView(self.planner),
        )
        self.resolver = Resolver(config, self.context.camera, motion=self.context.motion)
        """The resolve stage: the pose history (fed here every tick) applied to each tick's percepts."""
        self._verbose = bool(config.verbose)
        self._refusals = Throttle(REFUSAL_LOG_PERIOD_S)
        self._shifts = ShiftRecorder()
        self._modes: Dict[ModeName, Mode] = {name: cls(self.context) for name, cls in self.mode_table.items()}
        self._pending: Optional[ModeRequest] = ModeRequest(ModeName.DISABLED)
        self._active: Mode = self._modes[ModeName.DISABLED]
        self._active_request = ModeRequest(ModeName.DISABLED)
        self._last_now_s: Optional[float] = None
        self._status: ModeStatus = ModeStatus.IDLE
        self._now_s = -math.inf
        self.last_reason = ""

    # -- requests ------------------------------------------------------------------------------
    @property
    def mode(self) -> ModeName:
        """The mode in force (a pending request counts: it is what the status reports)."""
        return self._pending.mode if self._pending else self._active.name

    @property
    def status(self) -> ModeStatus:
        """The status to publish; a request not yet ticked reports its mode's initial status."""
        if self._pending is not None:
            return self._modes[self._pending.mode].initial_status
        return self._status

    @property
    def active_mode(self) -> Mode:
        return self._active

    def valid_states(self) -> Tuple[str, ...]:
        return tuple(sorted(name.value for name in self.mode_table))

    def set_mode(self, state: str, location_m: Tuple[float, float, float] = (0.0, 0.0, 0.0)) -> SetModeResult:
        """Accept or refuse a mode request; never waits. A refused request leaves the mode unchanged."""
        name = ALIASES.get(state)
        if name is None:
            try:
                name = ModeName(state)
            except ValueError:
                name = None
        if name is None or name not in self.mode_table:
            known = ", ".join(self.valid_states())
            if name is None:
                message = f"unknown mode {state!r}; expected one of: {known}"
            else:
                message = f"mode {state!r} is not available in this version; available: {known}"
            return SetModeResult(False, message)
        if name is ModeName.LOCATION:
            if len(location_m) != 3 or not all(math.isfinite(float(v)) for v in location_m):
                return SetModeResult(False, f"location must be three finite numbers in metres; got {tuple(location_m)}")
        self._pending = ModeRequest(name, tuple(float(v) for v in location_m))  # type: ignore[arg-type]
        where = f" at ({location_m[0]:.2f}, {location_m[1]:.2f}, {location_m[2]:.2f}) m" if name is ModeName.LOCATION else ""
        return SetModeResult(True, f"mode set to {name.value}{where}")

    # -- the tick ------------------------------------------------------------------------------
    def step(self, percepts: Percepts, now_s: float) -> Action:
        """Run one control tick: switch modes if requested, resolve the percepts, step the active mode, move,
        make it safe.

        A percept outside :mod:`~overt_attention.perception.limits` is left out of the tick (logged);
        a time that is not finite is refused: nothing the caller passes makes work or memory unbounded.
        """
        if not math.isfinite(now_s):
            raise ValueError(f"`now_s` must be finite; got {now_s!r}")
        percepts = self._admissible(percepts, now_s)
        if self._last_now_s is not None and now_s < self._last_now_s:
            LOGGER.warning("time went backwards (%.3f s -> %.3f s); restarting the active mode", self._last_now_s, now_s)
            if self._pending is None:
                self._pending = self._active_request
            self.planner.cancel(now_s)  # forgets the motion planned on the old clock
        self._last_now_s = now_s
        self._now_s = now_s
        if percepts.joints is not None:
            self.resolver.history.add_joints(percepts.joints)
            self.planner.observe_joints(percepts.joints)
            if self._verbose:
                self._log_shift(self._shifts.add(percepts.joints))
        if percepts.pose is not None:
            self.resolver.history.add_pose(percepts.pose)
        switched = False
        if self._pending is not None:
            request, self._pending = self._pending, None
            if request.mode is not self._active.name:
                self._active.exit(now_s)
            self.planner.cancel(now_s, keep_cooldown=False)  # pre-empt: the head holds, a base turn stops
            if self._verbose:
                self._log_shift(self._shifts.finish(interrupted=True))
            self._active = self._modes[request.mode]
            self._active_request = request
            self._active.enter(now_s, request)
            switched = True
        decision = self._active.step(self.resolver.resolve(percepts, now_s), now_s)
        action = self._make_safe(self._move(decision, now_s, cancel_head=switched))
        self._status = action.status
        if action.reason:
            self.last_reason = action.reason
        return action

    def _admissible(self, percepts: Percepts, now_s: float) -> Percepts:
        problems = percept_problems(percepts, now_s, self.envelope.head)
        for name, problem in problems.items():
            held_back = self._refusals.report(name, now_s)
            if held_back is not None:
                LOGGER.warning("a %s percept was left out of the tick: %s", name, with_count(problem, held_back))
        return admissible(percepts, problems)

    def _move(self, decision: Decision, now_s: float, *, cancel_head: bool) -> Action:
        """Turn the mode's gaze request into this tick's head trajectory and base command."""
        head = None
        reason = decision.reason
        request = decision.gaze
        if decision.cancel_head and request is None:
            self.planner.cancel(now_s)  # the mode pre-empts the running goal itself
        elif request is not None:
            if request.stop_base:
                self.planner.stop_base(now_s)
            if request.scheduled:
                head = self.planner.schedule(request, now_s)
            else:
                head = self.planner.retarget(
                    request.pose, now_s, allow_base=request.allow_base, duration_s=request.duration_s,
                    dead_zone_deg=self._active.gaze_dead_zone_deg,
                )
            if head is not None:
                motion = self.planner.last_reason
                reason = f"{reason}; {motion}" if reason else motion
                if self._verbose:
                    final = head.final
                    self._log_shift(self._shifts.start(now_s, final.pitch_rad, final.yaw_rad,
                                                       head.start_s + head.duration_s))
        base = self.planner.base_command(now_s)
        return Action(decision.status, decision.gaze, head, cancel_head and head is None or decision.cancel_head,
                      base, reason)

    def _log_shift(self, line: Optional[str]) -> None:
        if line:
            LOGGER.info("%s mode: %s", self._active.name.value, line)

    def _make_safe(self, action: Action) -> Action:
        head = action.head
        cancel = action.cancel_head
        if head is not None:
            safe = self.envelope.enforce_head(head)
            if safe is None:
                LOGGER.error("the %s mode produced an unsafe head goal; it was not sent", self._active.name.value)
                cancel = True
                self.planner.cancel(head.start_s)
            head = safe
        base = self.envelope.enforce_base(action.base) if action.base is not None else None
        return replace(action, head=head, cancel_head=cancel, base=base)

    @property
    def idle(self) -> bool:
        """True when nothing will happen until a request or an input changes (no motion under way)."""
        return self._pending is None and self._active.idle and not self.planner.active(self._now_s)

    @property
    def quiet_rate_hz(self) -> Optional[float]:
        """How often a timer tick with none of the mode's inputs new must step (the mode's
        ``quiet_rate_hz``); ``None`` (every tick) while a request is pending or the base is owed a
        command (a velocity stream, a stop)."""
        if self._pending is not None or self.planner.base_commands_owed():
            return None
        return self._active.quiet_rate_hz
