"""The node's two threads, neither of which can die: the control loop and the reporter.

Both are plain threads of our own, not rospy timers: a rospy timer ends on any exception in its
callback, including the ``ROSTimeMovedBackwardsException`` it raises itself when ``/clock`` goes
back. Each thread waits on the wall clock, runs one iteration at a time and catches whatever an
iteration raises (logged with a count, throttled); the main thread restarts a thread that has
ended anyway. The reporter publishes the status, ``/diagnostics`` at 1 Hz and the heartbeat, and
is the watchdog: it reports a loop with no tick for a while as stalled (never as running) and
then stops the base and cancels the head goal; a loop that ticks again is reported running again;
one stalled for ``STALL_EXIT_S`` (a tick blocked for good: a Python thread cannot be ended from
outside) makes the node exit with code 4, for roslaunch's respawn to start a fresh one. With the
velocity interface it sends a stop when no base command has come for ``BASE_COMMAND_TIMEOUT_S``.
"""

from __future__ import annotations

import collections
import threading
import time
import traceback
from typing import TYPE_CHECKING, Callable, Deque, Tuple

import rospy

from ..runtime.health import summary_line
from ..runtime.throttle import Throttle, with_count

if TYPE_CHECKING:
    from .node import OvertAttentionNode

#: When the active mode has nothing to do, the controller is stepped at this rate only.
IDLE_RATE_HZ = 5.0
#: Ticks woken by face or sound messages come at most this often (a burst at 1 kHz is not 1,000 ticks).
MIN_WOKEN_INTERVAL_S = 0.01
WAIT_LOG_PERIOD_S = 5.0
DIAGNOSTICS_PERIOD_S = 1.0
HEARTBEAT_PERIOD_S = 10.0
#: With the velocity interface, a base moving without a fresh command for this long is stopped.
BASE_COMMAND_TIMEOUT_S = 0.5
#: A loop stalled for this long is given up: the node exits (code 4) for roslaunch's respawn.
STALL_EXIT_S = 10.0
EXIT_LOOP_STALLED = 4
#: The ROS clock going back by more than this is a restarted simulator or bag, not jitter.
CLOCK_BACK_TOLERANCE_S = 1e-3


class SupervisedThread:
    """A daemon thread running ``iteration`` until ``stopping()``; nothing it raises ends it."""

    def __init__(self, name: str, iteration: Callable[[], None], stopping: Callable[[], bool]) -> None:
        self.name = name
        self._iteration = iteration
        self._stopping = stopping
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
                    rospy.logerr("%s: %s thread: %s", rospy.get_name(), self.name,
                                 with_count(f"{type(error).__name__}: {error}", held_back)
                                 + ("\n" + traceback.format_exc() if held_back == 0 else ""))
                time.sleep(0.01)

    def ensure_alive(self) -> None:
        """Restart the thread if it ended (only a BaseException can end it)."""
        if not self._thread.is_alive() and not self._stopping():
            self.restarts += 1
            rospy.logerr("%s: the %s thread had ended; restarted (%d)", rospy.get_name(), self.name, self.restarts)
            self._thread = self._start()

    def join(self, timeout_s: float) -> None:
        self._thread.join(timeout_s)


class ControlLoop:
    """Ticks at the configured rate, and at once when a face or sound message arrives."""

    def __init__(self, node: "OvertAttentionNode") -> None:
        self.node = node
        self.period_s = 1.0 / node.config.control_rate_hz
        self.percept_arrived = node.percept_arrived
        self._next_tick_wall = time.monotonic()
        self._last_tick_wall = -1e9
        self._last_woken_wall = -1e9
        self._last_step_wall = -1e9
        self._last_now_s = None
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
        if self.node.stopping:
            return
        self.tick(woken)

    def tick(self, woken: bool) -> None:
        node = self.node
        start = time.monotonic()
        self._last_tick_wall = start
        now = rospy.get_time()
        if self._last_now_s is not None and now < self._last_now_s - CLOCK_BACK_TOLERANCE_S:
            rospy.logwarn("%s: the ROS clock went back from %.3f s to %.3f s (a simulator or bag restarted): the "
                          "loop goes on and the mode restarts", rospy.get_name(), self._last_now_s, now)
            node.health.notes.append(f"clock went back {self._last_now_s:.3f} -> {now:.3f} s")
            del node.health.notes[:-3]
        self._last_now_s = now
        with node.lock:
            controller = node.controller
            retry = node.head.retry_due(now)
            if not woken and not retry and controller.idle and start - self._last_step_wall < 1.0 / IDLE_RATE_HZ:
                node.health.tick_done(time.monotonic(), time.monotonic() - start)
                return
            self._last_step_wall = start
            if retry:
                controller.planner.resync_head(now)  # the next gaze is planned from the measured joints
            snapshot, arrivals = node.inputs.traced_snapshot()
            trace = node.supervisor.traced(now, retry, arrivals) if node.tracer.wanted() else None
            decision = node.supervisor.step(snapshot, now)
            node.explainer.after_tick(now, snapshot, decision, node.inputs.ages_s())
            waiting = controller.active_mode.waiting_for
            mode = controller.mode.value
        node.act(decision, now)
        if trace is not None:
            node.tracer.publish(trace)
        node.health.tick_done(time.monotonic(), time.monotonic() - start)
        if waiting and start - self._last_wait_log_wall > WAIT_LOG_PERIOD_S:
            self._last_wait_log_wall = start
            topics = ", ".join(node.topic_of_role.get(role, role) for role in waiting)
            rospy.logwarn("%s: %s mode is waiting for %s", rospy.get_name(), mode, topics)
        node.publish_status()


class Reporter:
    """Status at its rate, diagnostics at 1 Hz, the heartbeat, and the watchdogs."""

    def __init__(self, node: "OvertAttentionNode") -> None:
        self.node = node
        self.period_s = 1.0 / node.config.status_rate_hz
        self.started_wall = time.monotonic()
        self._next_wall = self.started_wall
        self._next_diagnostics_wall = self.started_wall
        self._next_heartbeat_wall = self.started_wall + HEARTBEAT_PERIOD_S
        self._stall_handled = False
        self.stalls = 0
        self._woken = threading.Event()
        self._later: Deque[Tuple[Callable[..., None], tuple]] = collections.deque()

    def later(self, log: Callable[..., None], *args) -> None:
        """Log from this thread, soon: for a caller that must not wait for rospy's logging (0.6 ms)."""
        self._later.append((log, args))

    def wake(self) -> None:
        """Publish the status (and what :meth:`later` holds) now, not at the next period."""
        self._woken.set()

    def iteration(self) -> None:
        woken = self._woken.wait(max(0.0, self._next_wall - time.monotonic()))
        if woken:
            self._woken.clear()
        if self.node.stopping:
            return
        self.node.update_camera_subscription(time.monotonic())
        if woken:
            self.node.publish_status(force=True, wait_s=0.0)
        while self._later:
            log, args = self._later.popleft()
            log(*args)
        now = time.monotonic()
        if now < self._next_wall:
            return
        self._next_wall = max(self._next_wall + self.period_s, now)
        self.node.publish_status(force=True, wait_s=0.0)  # a tick in progress: the last known status
        self._watch_base(now)
        self._watch_loop(now)
        if now >= self._next_diagnostics_wall:
            self._next_diagnostics_wall = now + DIAGNOSTICS_PERIOD_S
            self.node.publish_diagnostics(self.entries(now))
        if now >= self._next_heartbeat_wall:
            self._next_heartbeat_wall = now + HEARTBEAT_PERIOD_S
            self.heartbeat(now)

    def entries(self, now: float):
        node = self.node
        state = node.supervisor.state
        node.health.head_server = node.head.describe()
        node.health.mode = node.controller.mode.value
        node.health.status = node.controller.status.value
        errors = state.errors_total + node.control_thread_errors()
        return node.health.entries(now, self.started_wall, errors=errors, failures_in_row=state.failures_in_row,
                                   held=state.held, last_error=state.last_error)

    def heartbeat(self, now: float) -> None:
        entries = self.entries(now)
        line = f"{rospy.get_name()}: {summary_line(entries)}"
        if entries[0].level >= 2:
            rospy.logerr(line)
        else:
            rospy.loginfo(line)

    def _watch_loop(self, now: float) -> None:
        loop = self.node.health.loop(now, self.started_wall)
        if not loop.stalled:
            if self._stall_handled:
                rospy.logwarn("%s: the control loop ticks again after a stall", rospy.get_name())
            self._stall_handled = False
            return
        if self._stall_handled:
            if (loop.since_last_tick_s or 0.0) > STALL_EXIT_S and self.node.exit_request is None:
                self.node.exit_request = (EXIT_LOOP_STALLED, f"the control loop has been stalled for {STALL_EXIT_S:.0f} s")
            return
        self._stall_handled = True
        self.stalls += 1
        rospy.logerr("%s: the control loop STALLED (no tick for %.1f s): stopping the base and holding the head",
                     rospy.get_name(), loop.since_last_tick_s or 0.0)
        self.node.make_safe()

    def _watch_base(self, now: float) -> None:
        node = self.node
        moving_since = node.base_moving_since_wall
        if moving_since is not None and node.config.base_interface == "velocity" \
                and now - node.base_last_command_wall > BASE_COMMAND_TIMEOUT_S:
            rospy.logwarn("%s: no base command for %.1f s while the base moved: stopped", rospy.get_name(),
                          now - node.base_last_command_wall)
            node.stop_base()
