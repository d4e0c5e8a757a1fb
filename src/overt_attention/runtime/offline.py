"""Running the core offline on recorded inputs, faster than real time, with the node's tick policy.

The node ticks on a fixed-rate timer and, at once, when a face or a sound message arrives; when the
active mode has nothing to do the timer ticks run at the idle rate only, and while it waits for its
inputs with none new, at its quiet rate (:func:`timer_tick_steps`). :class:`OfflineRunner`
does the same on the recording's clock, with no clock of its own and no waiting, so a recording
replays in a fraction of its length and twice the same recording gives the same decisions.

A recording that holds the node's tick trace (:class:`TracedTick`) is replayed at the node's own tick
times with the inputs its snapshots held (:meth:`OfflineRunner.run_traced`): the wall clock the node
ticked on, and the load that moved its ticks, then make no difference.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable, Dict, Iterable, Iterator, List, Optional, Tuple, Union

from ..settings.config import Config
from ..control.controller import AttentionController
from ..explanation.events import AttentionEvent, TickRecord
from ..explanation.explain import AttentionObserver
from ..types import Action, ModeName, Percepts
from .inputs import MAX_INPUT_AGE_S

#: The inputs that wake a tick at once (as in the node).
WAKING_ROLES = ("FaceDetection", "SoundLocalization")
#: The roles of the snapshot's fields.
SNAPSHOT_FIELDS = {"JointStates": "joints", "FaceDetection": "faces", "SoundLocalization": "sound",
                   "RobotPose": "pose", "Camera": "image"}
#: The tick policy of the shells' loop (``runtime/loop.py``) and the replay alike: with nothing to do,
#: timer ticks run at this rate only, and ticks woken by a face or sound message come at most once
#: per ``MIN_WOKEN_INTERVAL_S`` (a burst at 1 kHz is not 1,000 ticks).
IDLE_RATE_HZ = 5.0
MIN_WOKEN_INTERVAL_S = 0.01


def timer_tick_steps(controller: AttentionController, since_step_s: float, new_image: bool) -> bool:
    """Whether a timer tick steps the core (the shells' loop and :class:`OfflineRunner` alike).

    With nothing to do (``controller.idle``) at ``IDLE_RATE_HZ``; while the active mode waits for
    its inputs (``controller.quiet_rate_hz``) and none came since its last step (faces and voices
    wake a tick of their own; ``new_image``: a camera image arrived, which counts for a mode that
    reads images), at that rate; otherwise at every tick. ``since_step_s``: time since the last step.
    """
    if controller.idle:
        return since_step_s >= 1.0 / IDLE_RATE_HZ
    quiet_hz = controller.quiet_rate_hz
    if quiet_hz is None or (new_image and controller.active_mode.reads_images):
        return True
    return since_step_s >= 1.0 / quiet_hz




@dataclass(frozen=True)
class Arrival:
    """An input message as the node received it: arrival time, role, converted value (None: unusable)."""

    stamp_s: float
    role: str
    value: object


@dataclass(frozen=True)
class ModeCall:
    """A ``set_mode`` request at ``stamp_s``."""

    stamp_s: float
    state: str
    location_m: Tuple[float, float, float] = (0.0, 0.0, 0.0)


@dataclass(frozen=True)
class TracedTick:
    """One tick as the node ran it: its time, the requests before it, the arrival of each input it held."""

    now_s: float
    requests: int
    request_state: str
    request_location_m: Tuple[float, float, float]
    head_released: bool
    arrivals_s: Dict[str, float]
    #: Of the inputs that have one (joint states, camera): the message's header stamp, which
    #: identifies it in a recording whatever the transport delays.
    header_stamps_s: Dict[str, float] = field(default_factory=dict)
    #: Of the others (faces, sound, pose): a checksum of the message's bytes, for the same reason.
    checksums: Dict[str, int] = field(default_factory=dict)


@dataclass(frozen=True)
class TickResult:
    """One tick of the replay: its time, the mode, the decision and the events."""

    now_s: float
    mode: ModeName
    decision: Action
    events: Tuple[AttentionEvent, ...] = field(default=())

    @property
    def acted(self) -> bool:
        d = self.decision
        return d.head is not None or d.base is not None or d.cancel_head

    def describe(self) -> str:
        """One line: the time, the mode, what was sent and why."""
        d = self.decision
        parts = [f"{self.now_s:10.3f} {self.mode.value:9s}"]
        if d.head is not None:
            final = d.head.final
            parts.append(f"head -> pitch {math.degrees(final.pitch_rad):6.1f} yaw {math.degrees(final.yaw_rad):6.1f} deg"
                         f" in {d.head.duration_s:.2f} s")
        if d.cancel_head and d.head is None:
            parts.append("head goal cancelled")
        if d.base is not None:
            if d.base.stop:
                parts.append("base stop")
            elif d.base.angle_rad is not None:
                parts.append(f"base turn {math.degrees(d.base.angle_rad):+.1f} deg")
            elif d.base.angular_vel_rad_s is not None:
                parts.append(f"base {math.degrees(d.base.angular_vel_rad_s):+.1f} deg/s")
        if d.reason:
            parts.append(f"({d.reason})")
        return "  ".join(parts)


class OfflineRunner:
    """Feeds arrivals and mode calls, in time order, through a controller; yields every tick."""

    def __init__(self, config: Config, *, stale_after_s: Optional[Dict[str, float]] = None,
                 on_arrival: Optional[Callable[["OfflineRunner", Arrival], None]] = None) -> None:
        self.controller = AttentionController(config)
        self.period_s = 1.0 / float(config.control_rate_hz)
        self.observer = AttentionObserver(stale_after_s)
        self._on_arrival = on_arrival
        self._latest: Dict[str, Tuple[float, object]] = {}
        self._next_timer_s: Optional[float] = None
        self._woken_at_s: Optional[float] = None
        self._last_step_s = -math.inf
        self._new_image = False  # a camera image stored since the last step

    def run(self, items: Iterable[Union[Arrival, ModeCall]]) -> Iterator[TickResult]:
        """All ticks up to the last item's time (items must come in time order)."""
        for item in items:
            yield from self._ticks_until(item.stamp_s)
            if isinstance(item, ModeCall):
                self.controller.set_mode(item.state, item.location_m)
                continue
            if item.value is not None:
                self._latest[item.role] = (item.stamp_s, item.value)
                self._new_image = self._new_image or item.role == "Camera"
            if self._on_arrival is not None:
                self._on_arrival(self, item)
            if item.role in WAKING_ROLES and self._woken_at_s is None:
                self._woken_at_s = max(item.stamp_s, self._last_step_s + MIN_WOKEN_INTERVAL_S)
                yield from self._ticks_until(item.stamp_s)

    def _ticks_until(self, stamp_s: float) -> Iterator[TickResult]:
        """The timer's ticks and a woken tick due at or before ``stamp_s``, in time order."""
        if self._next_timer_s is None:
            self._next_timer_s = stamp_s
        while True:
            woken = self._woken_at_s is not None and self._woken_at_s <= min(self._next_timer_s, stamp_s)
            if woken:
                now_s, self._woken_at_s = self._woken_at_s, None
            elif self._next_timer_s <= stamp_s:
                now_s = self._next_timer_s
                self._next_timer_s += self.period_s
                if not timer_tick_steps(self.controller, now_s - self._last_step_s, self._new_image):
                    continue
            else:
                return
            self._last_step_s = now_s
            self._new_image = False
            yield self._tick(now_s)

    def snapshot(self, now_s: float = math.inf) -> Percepts:
        """The inputs a tick at ``now_s`` sees: the latest of each, unless older than its age limit."""
        fields = {name: self._latest[role][1] for role, name in SNAPSHOT_FIELDS.items()
                  if role in self._latest and now_s - self._latest[role][0] <= MAX_INPUT_AGE_S[role]}
        return Percepts(**fields)

    def run_traced(self, items: Iterable[Union[Tuple[TracedTick, Dict[str, object]], Arrival]]
                   ) -> Iterator[TickResult]:
        """Step at the node's own ticks, each with the inputs its snapshot held (role → value).

        An :class:`Arrival` among them only goes to ``on_arrival`` (a video's camera frames).
        """
        requests = 0
        for item in items:
            if isinstance(item, Arrival):
                if self._on_arrival is not None:
                    self._on_arrival(self, item)
                continue
            tick, values = item
            if tick.requests != requests:
                requests = tick.requests
                self.controller.set_mode(tick.request_state, tick.request_location_m)
            if tick.head_released:
                self.controller.planner.resync_head(tick.now_s)
            self._latest = {role: (tick.arrivals_s[role], value) for role, value in values.items() if value is not None}
            fields = {SNAPSHOT_FIELDS[role]: value for role, (_, value) in self._latest.items()}
            self._last_step_s = tick.now_s
            yield self._tick(tick.now_s, Percepts(**fields))

    def _tick(self, now_s: float, percepts: Optional[Percepts] = None) -> TickResult:
        percepts = self.snapshot(now_s) if percepts is None else percepts
        decision = self.controller.step(percepts, now_s)
        mode = self.controller.active_mode.name
        pose = percepts.pose
        heading = pose.theta_rad if pose is not None else 0.0
        tick = TickRecord(now_s, mode, decision.status, decision,
                          base_turning=self.controller.planner.base_active(now_s), heading_rad=heading,
                          choice=getattr(self.controller.active_mode, "target_choice", None))
        return TickResult(now_s, mode, decision, self.observer.observe(tick, heading).events)


def compare_head_goals(replayed: List[Tuple[float, float, float]], recorded: List[Tuple[float, float, float]],
                       *, time_tolerance_s: float, angle_tolerance_rad: float) -> Tuple[int, List[str]]:
    """Match head goals (time, pitch, yaw) in order; returns the matches and a line per mismatch.

    Goals match when they are at most ``time_tolerance_s`` apart and their final angles agree within
    ``angle_tolerance_rad``; a goal with no partner is reported.
    """
    matched, problems = 0, []
    j = 0
    for t, pitch, yaw in replayed:
        while j < len(recorded) and recorded[j][0] < t - time_tolerance_s:
            problems.append(f"recorded goal at {recorded[j][0]:.3f} s has no replayed partner")
            j += 1
        if j < len(recorded) and abs(recorded[j][0] - t) <= time_tolerance_s:
            _, rp, ry = recorded[j]
            if abs(rp - pitch) <= angle_tolerance_rad and abs(ry - yaw) <= angle_tolerance_rad:
                matched += 1
            else:
                problems.append(f"goal at {t:.3f} s: replayed ({math.degrees(pitch):.1f}, {math.degrees(yaw):.1f}) deg, "
                                f"recorded ({math.degrees(rp):.1f}, {math.degrees(ry):.1f}) deg")
            j += 1
        else:
            problems.append(f"replayed goal at {t:.3f} s has no recorded partner")
    problems += [f"recorded goal at {r[0]:.3f} s has no replayed partner" for r in recorded[j:]]
    return matched, problems


def compare_targets(replayed: List[Tuple[float, str]], recorded: List[Tuple[float, str]], *,
                    time_tolerance_s: float) -> Tuple[int, List[str]]:
    """Match target changes (time, target id) in order; returns the matches and a line per change left over.

    The matching is the longest one in order, so one change decided differently does not shift all
    that follow it.
    """
    def same(a: Tuple[float, str], b: Tuple[float, str]) -> bool:
        return a[1] == b[1] and abs(a[0] - b[0]) <= time_tolerance_s

    n, m = len(replayed), len(recorded)
    best = [[0] * (m + 1) for _ in range(n + 1)]
    for i in range(n - 1, -1, -1):
        for j in range(m - 1, -1, -1):
            best[i][j] = best[i + 1][j + 1] + 1 if same(replayed[i], recorded[j]) else max(best[i + 1][j], best[i][j + 1])
    matched, problems, i, j = 0, [], 0, 0
    while i < n or j < m:
        if i < n and j < m and same(replayed[i], recorded[j]) and best[i][j] == best[i + 1][j + 1] + 1:
            matched, i, j = matched + 1, i + 1, j + 1
        elif i < n and (j >= m or best[i + 1][j] >= best[i][j + 1]):
            problems.append(f"replayed {replayed[i][1]} at {replayed[i][0]:.3f} s has no recorded partner")
            i += 1
        else:
            problems.append(f"recorded {recorded[j][1]} at {recorded[j][0]:.3f} s has no replayed partner")
            j += 1
    return matched, problems
