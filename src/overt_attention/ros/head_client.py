"""Head goals to the action server: kept while it is absent, retried with back-off when it fails.

The server may be absent at start-up and appear later, die in the middle of a goal, or abort or
reject goals. None of this blocks the loop: a goal planned while the server is absent is kept and
sent when it appears; a goal that ends ABORTED, REJECTED or LOST (the server vanished while it
ran) asks the loop for a retry, which re-plans from the measured joints (the planner forgets the
failed motion) after a delay that doubles with each failure in a row (0.25 s up to 8 s); until
then no goal is sent (a newer one waits). A goal that succeeds ends the series.

The client does not subscribe to the action's feedback: nothing reads it (a goal's end comes with
its status and result), and a trajectory controller publishes it at its own rate (50 Hz) for as
long as a goal runs, which cost the node about a point of a core to receive and deserialise.
"""

from __future__ import annotations

import threading
from typing import Optional

import actionlib
import rospy
from actionlib_msgs.msg import GoalStatus

from .messages import FollowJointTrajectoryAction

#: A stamped head goal kept longer than this while no action server was there is sent to start on
#: arrival: its planned start has passed.
PENDING_GOAL_MAX_AGE_S = 0.1
FIRST_RETRY_DELAY_S = 0.25
MAX_RETRY_DELAY_S = 8.0
_FAILED_STATES = {GoalStatus.ABORTED: "aborted", GoalStatus.REJECTED: "rejected", GoalStatus.LOST: "lost"}


class HeadGoals:
    """One action client, the goal waiting for the server, and the retry schedule."""

    def __init__(self, action: str) -> None:
        self.action = action
        self.client = actionlib.SimpleActionClient(action, FollowJointTrajectoryAction)
        # actionlib's goal state machine reads the status and result only; feedback goes to a
        # feedback_cb, which is never given.
        self.client.action_client.feedback_sub.unregister()
        self._lock = threading.Lock()
        self._pending = None
        self._pending_kept = False
        self._was_connected = False
        self._goal_active = False
        self._failures_in_row = 0
        self._retry_at_s: Optional[float] = None
        self.failures_total = 0
        self.last_failure = ""

    # -- state -----------------------------------------------------------------------------------
    def connected(self) -> bool:
        client = self.client.action_client
        return client.last_status_msg is not None and client.pub_goal.get_num_connections() > 0

    @property
    def waiting(self) -> bool:
        return self._pending is not None

    def describe(self) -> str:
        state = "connected" if self.connected() else "NOT connected"
        if self._retry_at_s is not None:
            state += f"; retrying after {self._failures_in_row} failure(s) ({self.last_failure})"
        if self._pending is not None:
            state += "; a goal waits for it"
        return state

    # -- from the loop ---------------------------------------------------------------------------
    def plan(self, goal) -> None:
        self._pending = goal
        self._pending_kept = False

    def cancel(self) -> None:
        self._pending = None
        with self._lock:
            self._retry_at_s = None
        if self.client.gh is not None:
            self.client.cancel_goal()

    def retry_due(self, now_s: float) -> bool:
        """True once, when a failed goal's retry is due (the loop then re-plans)."""
        with self._lock:
            if self._retry_at_s is None:
                return False
            if now_s < self._retry_at_s - MAX_RETRY_DELAY_S:  # the clock went back
                self._retry_at_s = now_s
            if now_s < self._retry_at_s:
                return False
            self._retry_at_s = None
            return True

    def send_pending(self, now_s: float) -> None:
        """Send the waiting goal if the server is there; note connection changes."""
        connected = self.connected()
        if connected != self._was_connected:
            self._was_connected = connected
            if connected:
                rospy.loginfo("%s: head action server %s connected", rospy.get_name(), self.action)
            else:
                rospy.logwarn("%s: head action server %s lost", rospy.get_name(), self.action)
                if self._goal_active:
                    self._failed(GoalStatus.LOST, now_s)
        if self._pending is None:
            return
        if self._retry_at_s is not None:
            return  # backing off after a failure: the goal waits for the retry
        if not connected:
            self._pending_kept = True
            return
        stamp = self._pending.trajectory.header.stamp
        if self._pending_kept and not stamp.is_zero() and now_s - stamp.to_sec() > PENDING_GOAL_MAX_AGE_S:
            stamp.secs, stamp.nsecs = 0, 0
        goal, self._pending = self._pending, None
        self._goal_active = True
        self.client.send_goal(goal, done_cb=self._on_done)

    # -- from actionlib's thread ----------------------------------------------------------------
    def _on_done(self, state: int, _result) -> None:
        if state == GoalStatus.SUCCEEDED:
            with self._lock:
                self._goal_active = False
                self._failures_in_row = 0
            return
        if state in _FAILED_STATES:
            self._failed(state, rospy.get_time())
        else:
            self._goal_active = False  # pre-empted or recalled: replaced by a newer goal

    def _failed(self, state: int, now_s: float) -> None:
        with self._lock:
            self._goal_active = False
            self._failures_in_row += 1
            self.failures_total += 1
            self.last_failure = _FAILED_STATES[state]
            delay = min(FIRST_RETRY_DELAY_S * 2 ** (self._failures_in_row - 1), MAX_RETRY_DELAY_S)
            self._retry_at_s = now_s + delay
            count = self._failures_in_row
        if count <= 3 or count & (count - 1) == 0:  # 1, 2, 3, 4, 8, 16...: a throttled warning
            rospy.logwarn("%s: head goal %s by %s (%d in a row); re-planning in %.2f s", rospy.get_name(),
                          _FAILED_STATES[state], self.action, count, delay)
