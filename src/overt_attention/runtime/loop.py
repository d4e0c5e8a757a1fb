"""The two threads every shell runs, neither of which can die: the control loop and the reporter.

Both are plain threads of our own (a rospy timer ends on any exception in its callback). Each
waits on the wall clock, runs one iteration at a time and catches whatever an iteration raises
(logged with a count, throttled); the shell's main thread restarts a thread that has ended anyway.
The control loop ticks at the configured rate and at once when a face or voice arrives: a
snapshot of the stored inputs, one supervised controller step, the decision acted on. A timer
tick steps the core only when it has something to do: at the idle rate while the mode has
nothing to do, at the mode's quiet rate while none of its inputs is new (``offline.timer_tick_steps``). The
reporter sends the status at its rate, the health report at 1 Hz and the heartbeat, and is the
watchdog: a loop with no tick for a while is reported as stalled and the robot made safe; a loop
that ticks again is reported running again; one stalled for ``STALL_EXIT_S`` (a tick blocked for
good: a Python thread cannot be ended from outside) sets the shell's ``exit_request`` (code 4), for
a supervisor such as roslaunch's respawn to start a fresh one. With the velocity interface a base
moving without a fresh command for ``BASE_COMMAND_TIMEOUT_S`` is stopped.

What differs between shells (the clock, the log, how a decision is sent, where the status and the
health report go) comes in through :class:`Shell`; the ROS node and the NAOqi shell implement it.
"""

from __future__ import annotations

import collections
import logging
import threading
import time
import traceback
from typing import Callable, Deque, List, Optional, Protocol, Sequence, Tuple

from ..settings.config import Config
from ..control.controller import AttentionController
# A timer tick steps the core at every tick, at IDLE_RATE_HZ while the mode has nothing to do, or
# at the mode's quiet rate while none of its inputs is new: one policy for the shells and replays.
from .offline import MIN_WOKEN_INTERVAL_S, TracedTick, timer_tick_steps
from ..types import Action, BaseRotation, Percepts
from .health import Entry, HealthMonitor, Level, summary_line
from .inputs import InputStore
from .supervisor import TickSupervisor
from .throttle import Throttle, with_count

WAIT_LOG_PERIOD_S = 5.0
DIAGNOSTICS_PERIOD_S = 1.0
HEARTBEAT_PERIOD_S = 10.0
#: With the velocity interface, a base moving without a fresh command for this long is stopped.
BASE_COMMAND_TIMEOUT_S = 0.5
#: A loop stalled for this long is given up: the shell exits (code 4) for a supervisor to restart it.
STALL_EXIT_S = 10.0
EXIT_LOOP_STALLED = 4
#: The shell's clock going back by more than this is a restarted simulator or bag, not jitter.
CLOCK_BACK_TOLERANCE_S = 1e-3
#: The threads' messages (the ROS node routes ``overt_attention`` logging to rospy).
LOGGER = logging.getLogger("overt_attention.loop")


class Log(Protocol):
    """Where a shell's messages go (``logging.Logger`` or an adapter to rospy)."""

    def info(self, msg: str, *args: object) -> None: ...

    def warning(self, msg: str, *args: object) -> None: ...

    def error(self, msg: str, *args: object) -> None: ...


class Shell(Protocol):
    """What the loop and the reporter need of a shell (``config`` gives the rates and the base interface)."""

    config: Config
    clock_name: str
    stopping: bool
    lock: threading.Lock
    controller: AttentionController
    supervisor: TickSupervisor
    inputs: InputStore
    health: HealthMonitor
    percept_arrived: threading.Event
    exit_request: Optional[tuple]
    base_moving_since_wall: Optional[float]
    base_last_command_wall: float

    def now(self) -> float: ...

    def act(self, decision: Action, now_s: float) -> None: ...

    def retry_due(self, now_s: float) -> bool: ...

    def publish_status(self, force: bool = False, wait_s: float = 0.25) -> None: ...

    def publish_health(self, entries: List[Entry]) -> None: ...

    def head_description(self) -> str: ...

    def make_safe(self) -> None: ...

    def stop_base(self) -> None: ...

    def describe_inputs(self, roles: Sequence[str]) -> str: ...

    def thread_errors(self) -> int: ...

    def after_step(self, now_s: float, percepts: Percepts, decision: Action) -> None:
        """Within the tick, after the step (the explanation's events; cheap)."""

    def tick_traced(self) -> bool:
        """Whether someone records the tick trace (then :meth:`publish_trace` gets one per step)."""

    def publish_trace(self, trace: TracedTick) -> None: ...

    def update_inputs(self, now_wall: float) -> None:
        """The reporter's period: (un)subscribe inputs nobody needs (the camera outside scanning)."""


def note_base_command(shell: Shell, command: BaseRotation) -> None:
    """Keep the shell's record of the base, which the reporter's base watchdog reads."""
    now = time.monotonic()
    shell.base_last_command_wall = now
    if command.stop:
        shell.base_moving_since_wall = None
    elif shell.base_moving_since_wall is None:
        shell.base_moving_since_wall = now


class SupervisedThread:
    """A daemon thread running ``iteration`` until ``stopping()``; nothing it raises ends it."""

    def __init__(self, name: str, iteration: Callable[[], None], stopping: Callable[[], bool],
                 log: Log = LOGGER) -> None:
        self.name = name
        self._iteration = iteration
        self._stopping = stopping
        self._log = log
        self._throttle = Throttle(5.0)
        self.errors = 0
        self.restarts = 0
        self._thread = self._start()

    def _start(self) -> threading.Thread:
        thread = threading.Thread(target=self._run, name=self.name, daemon=True)
        thread.start()
        return thread

    def _run(self) -> None:
        while not self._stopping():
            try:
                self._iteration()
            except Exception as error:
                self.errors += 1
                held_back = self._throttle.report(type(error).__name__, time.monotonic())
                if held_back is not None:
                    self._log.error("%s thread: %s", self.name,
                                    with_count(f"{type(error).__name__}: {error}", held_back)
                                    + ("\n" + traceback.format_exc() if held_back == 0 else ""))
                time.sleep(0.01)

    def ensure_alive(self) -> None:
        """Restart the thread if it ended (only a BaseException can end it)."""
        if not self._thread.is_alive() and not self._stopping():
            self.restarts += 1
            self._log.error("the %s thread had ended; restarted (%d)", self.name, self.restarts)
            self._thread = self._start()

    def join(self, timeout_s: float) -> None:
        self._thread.join(timeout_s)


class ControlLoop:
    """Ticks at the configured rate, and at once when a face or sound message arrives."""

    def __init__(self, shell: Shell, log: Log = LOGGER) -> None:
        self.shell = shell
        self.log = log
        self.period_s = 1.0 / shell.config.control_rate_hz
        self.percept_arrived = shell.percept_arrived
        self._next_tick_wall = time.monotonic()
        self._last_tick_wall = -1e9
        self._last_woken_wall = -1e9
        self._last_step_wall = -1e9
        self._images_at_step = -1  # the camera images stored when the core last stepped
        self._last_now_s: Optional[float] = None
        self._last_wait_log_wall = -1e9

    def iteration(self) -> None:
        woken = self.percept_arrived.wait(max(0.0, self._next_tick_wall - time.monotonic()))
        if woken:
            self.percept_arrived.clear()
            # Only against the last woken tick: a face arriving just after a timed tick is decided
            # at once (waiting out the interval added up to 10 ms to the decision latency).
            rest = MIN_WOKEN_INTERVAL_S - (time.monotonic() - self._last_woken_wall)
            if rest > 0:
                time.sleep(rest)
            self._last_woken_wall = time.monotonic()
        else:
            self._next_tick_wall = max(self._next_tick_wall + self.period_s, time.monotonic())
        if self.shell.stopping:
            return
        self.tick(woken)

    def tick(self, woken: bool) -> None:
        shell = self.shell
        start = time.monotonic()
        self._last_tick_wall = start
        now = shell.now()
        self._note_clock(now)
        with shell.lock:
            controller = shell.controller
            retry = shell.retry_due(now)
            images = shell.inputs.stored_count("Camera")  # before the snapshot: a later one is new
            if not (woken or retry or timer_tick_steps(controller, start - self._last_step_wall,
                                                       images != self._images_at_step)):
                shell.health.tick_done(time.monotonic(), time.monotonic() - start)
                return
            self._last_step_wall = start
            self._images_at_step = images
            if retry:
                controller.planner.resync_head(now)  # the next gaze is planned from the measured joints
            snapshot, arrivals = shell.inputs.traced_snapshot()
            trace = shell.supervisor.traced(now, retry, arrivals) if shell.tick_traced() else None
            decision = shell.supervisor.step(snapshot, now)
            # The decision goes out first (neither shell's act waits on the robot), then the
            # explanation's events, which read the controller and so stay under the lock.
            shell.act(decision, now)
            shell.after_step(now, snapshot, decision)
            waiting = controller.active_mode.waiting_for
            mode = controller.mode.value
        if trace is not None:
            shell.publish_trace(trace)
        shell.health.tick_done(time.monotonic(), time.monotonic() - start)
        if waiting and start - self._last_wait_log_wall > WAIT_LOG_PERIOD_S:
            self._last_wait_log_wall = start
            self.log.warning("%s mode is waiting for %s", mode, shell.describe_inputs(waiting))
        shell.publish_status()

    def _note_clock(self, now: float) -> None:
        if self._last_now_s is not None and now < self._last_now_s - CLOCK_BACK_TOLERANCE_S:
            self.log.warning("the %s went back from %.3f s to %.3f s (a simulator or bag restarted): the loop "
                             "goes on and the mode restarts", self.shell.clock_name, self._last_now_s, now)
            self.shell.health.notes.append(f"clock went back {self._last_now_s:.3f} -> {now:.3f} s")
            del self.shell.health.notes[:-3]
        self._last_now_s = now


class Reporter:
    """Status at its rate, the health report at 1 Hz, the heartbeat, and the watchdogs."""

    def __init__(self, shell: Shell, log: Log = LOGGER) -> None:
        self.shell = shell
        self.log = log
        self.period_s = 1.0 / shell.config.status_rate_hz
        self.started_wall = time.monotonic()
        self._next_wall = self.started_wall
        self._next_diagnostics_wall = self.started_wall
        self._next_heartbeat_wall = self.started_wall + HEARTBEAT_PERIOD_S
        self._stall_handled = False
        self.stalls = 0
        self._woken = threading.Event()
        self._later: Deque[Tuple[Callable[..., None], tuple]] = collections.deque()

    def later(self, log: Callable[..., None], *args) -> None:
        """Log from this thread, soon: for a caller that must not wait for the shell's logging."""
        self._later.append((log, args))

    def wake(self) -> None:
        """Publish the status (and what :meth:`later` holds) now, not at the next period."""
        self._woken.set()

    def iteration(self) -> None:
        woken = self._woken.wait(max(0.0, self._next_wall - time.monotonic()))
        if woken:
            self._woken.clear()
        if self.shell.stopping:
            return
        self.shell.update_inputs(time.monotonic())
        if woken:
            self.shell.publish_status(force=True, wait_s=0.0)
        while self._later:
            log, args = self._later.popleft()
            log(*args)
        now = time.monotonic()
        if now < self._next_wall:
            return
        self._next_wall = max(self._next_wall + self.period_s, now)
        self.shell.publish_status(force=True, wait_s=0.0)  # a tick in progress: the last known status
        self._watch_base(now)
        self._watch_loop(now)
        if now >= self._next_diagnostics_wall:
            self._next_diagnostics_wall = now + DIAGNOSTICS_PERIOD_S
            self.shell.publish_health(self.entries(now))
        if now >= self._next_heartbeat_wall:
            self._next_heartbeat_wall = now + HEARTBEAT_PERIOD_S
            self.heartbeat(now)

    def entries(self, now: float) -> List[Entry]:
        shell = self.shell
        state = shell.supervisor.state
        shell.health.head_server = shell.head_description()
        shell.health.mode = shell.controller.mode.value
        shell.health.status = shell.controller.status.value
        errors = state.errors_total + shell.thread_errors()
        return shell.health.entries(now, self.started_wall, errors=errors, failures_in_row=state.failures_in_row,
                                    held=state.held, last_error=state.last_error)

    def heartbeat(self, now: float) -> None:
        entries = self.entries(now)
        line = summary_line(entries)
        if entries[0].level >= Level.ERROR:
            self.log.error("%s", line)
        else:
            self.log.info("%s", line)

    def _watch_loop(self, now: float) -> None:
        loop = self.shell.health.loop(now, self.started_wall)
        if not loop.stalled:
            if self._stall_handled:
                self.log.warning("the control loop ticks again after a stall")
            self._stall_handled = False
            return
        if self._stall_handled:
            if (loop.since_last_tick_s or 0.0) > STALL_EXIT_S and self.shell.exit_request is None:
                self.shell.exit_request = (EXIT_LOOP_STALLED,
                                           f"the control loop has been stalled for {STALL_EXIT_S:.0f} s")
            return
        self._stall_handled = True
        self.stalls += 1
        self.log.error("the control loop STALLED (no tick for %.1f s): stopping the base and holding the head",
                       loop.since_last_tick_s or 0.0)
        self.shell.make_safe()

    def _watch_base(self, now: float) -> None:
        shell = self.shell
        moving_since = shell.base_moving_since_wall
        if moving_since is not None and shell.config.motion.base_interface == "velocity" \
                and now - shell.base_last_command_wall > BASE_COMMAND_TIMEOUT_S:
            self.log.warning("no base command for %.1f s while the base moved: stopped",
                             now - shell.base_last_command_wall)
            shell.stop_base()
