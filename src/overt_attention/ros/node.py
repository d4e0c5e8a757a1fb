"""The ``overtAttention`` ROS node: a thin shell around :class:`~overt_attention.controller.AttentionController`.

Callbacks only convert and store the latest value under one lock; a fixed-rate timer (and, at
once, the arrival of a face or sound message) runs one tick at a time: a snapshot, a controller
step, and what it decides sent. The service answers at once. Nothing in the loop waits for the
robot.
"""

from __future__ import annotations

import signal
import sys
import threading
import time
from typing import Dict, Optional

import actionlib
import rospy
from actionlib_msgs.msg import GoalStatus
from geometry_msgs.msg import Pose2D, Twist
from sensor_msgs.msg import Image, JointState
from std_msgs.msg import Float32

from ..config import Config
from ..controller import AttentionController
from ..modes.base import CENTRE_POSE
from ..motion import plan_head_move
from ..types import BaseRotation, CameraFrame, Decision, Percepts
from . import conversions as conv
from .explainer import NodeExplainer
from .logging_bridge import route_core_logging
from .messages import FollowJointTrajectoryAction, Status, face_detection_msg_file, setMode, setModeResponse

NODE_NAME = "overtAttention"
SERVICE_NAME = "/overtAttention/set_mode"
STATUS_TOPIC = "/overtAttention/mode"
HEARTBEAT_PERIOD_S = 10.0
WAIT_LOG_PERIOD_S = 5.0
IMAGE_BUFF_SIZE = 2**24
SHUTDOWN_CENTRE_TIMEOUT_S = 2.5
#: A stamped head goal kept longer than this while no action server was there is sent to start on
#: arrival: its planned start has passed. (A goal sent in the tick that planned it keeps its stamp
#: however late the tick runs: the controller takes it up from where the running goal is.)
PENDING_GOAL_MAX_AGE_S = 0.1
#: When the active mode has nothing to do, the loop runs at this rate only.
IDLE_RATE_HZ = 5.0

INPUT_ROLES = ("JointStates", "FaceDetection", "SoundLocalization", "RobotPose", "Camera")


class OvertAttentionNode:
    """Wires topics, the action client, the service and the timers to the controller."""

    def __init__(self, config: Config) -> None:
        self.config = config
        self.controller = AttentionController(config)
        self._lock = threading.Lock()
        # One tick at a time, from its decision to its goal sent: the timer and the percept thread
        # both tick, and a tick that acted after a later one would send an older goal last (or the
        # same goal twice, which a trajectory controller restarts from its first point).
        self._tick_lock = threading.Lock()
        # The status is read and published under one lock, so the status timer cannot publish a
        # value read before a tick's newer one after it (a 2 followed by a stale -1).
        self._status_lock = threading.Lock()
        self._latest: Dict[str, object] = {}
        self._first_received: Dict[str, float] = {}
        self._last_published: Optional[tuple] = None
        self._pending_goal = None
        self._pending_goal_kept = False  # kept over ticks: no action server when it was planned
        self._stamp_goals = config.value("headGoalStart") == "planned"
        self._last_wait_log_s = -1e9
        self._last_idle_tick_s = -1e9
        self._stopping = False
        self._image_error_logged = False
        self._server_was_connected = False
        self._face_latency_s = float(config.value("faceDetectionLatency"))
        self._sound_latency_s = float(config.value("soundDetectionLatency"))
        topics = config.topics
        self._topic_of_role = {
            "JointStates": topics.joint_states,
            "FaceDetection": topics.face_detection,
            "SoundLocalization": topics.sound_localization,
            "RobotPose": topics.robot_pose,
            "Camera": topics.camera,
        }

        rospy.loginfo("%s: startup", rospy.get_name())
        for line in config.describe():
            rospy.loginfo("%s: %s", rospy.get_name(), line)

        self._subscribers = [
            rospy.Subscriber(topics.joint_states, JointState, self._on_joint_state, queue_size=1),
            rospy.Subscriber(topics.face_detection, face_detection_msg_file, self._on_faces, queue_size=1),
            rospy.Subscriber(topics.sound_localization, Float32, self._on_sound, queue_size=1),
            rospy.Subscriber(topics.robot_pose, Pose2D, self._on_pose, queue_size=1),
            rospy.Subscriber(topics.camera, Image, self._on_image, queue_size=1, buff_size=IMAGE_BUFF_SIZE),
        ]
        for role in INPUT_ROLES:
            rospy.loginfo("%s: subscribed to %s (%s), waiting for its first message",
                          rospy.get_name(), self._topic_of_role[role], role)

        self._head = actionlib.SimpleActionClient(topics.head, FollowJointTrajectoryAction)
        rospy.loginfo("%s: head goals go to the action server %s", rospy.get_name(), topics.head)
        self._wheels = rospy.Publisher(topics.wheels, Twist, queue_size=1)
        rospy.loginfo("%s: base commands go to %s (%s interface)", rospy.get_name(), topics.wheels,
                      config.base_interface)
        self._status = rospy.Publisher(STATUS_TOPIC, Status, queue_size=1, latch=True)
        self._service = rospy.Service(SERVICE_NAME, setMode, self._on_set_mode)
        rospy.loginfo("%s: serving %s; publishing %s at %.0f Hz", rospy.get_name(), SERVICE_NAME,
                      STATUS_TOPIC, config.status_rate_hz)

        # The explanation topics (events, gaze target, debug images on demand), beside the loop.
        self.explainer = NodeExplainer(config, self.controller)
        self._render_thread = threading.Thread(target=self.explainer.render_loop,
                                               args=(lambda: self._stopping or rospy.is_shutdown(),),
                                               name="debug-images", daemon=True)
        self._render_thread.start()
        self._publish_status(force=True)
        self._control_timer = rospy.Timer(rospy.Duration(1.0 / config.control_rate_hz), self._on_control_tick)
        # A face or sound message wakes an extra tick at once, so a decision does not wait for the
        # next timer tick (half a control period on average); the tick still decides, on a snapshot.
        self._percept_arrived = threading.Event()
        self._event_thread = threading.Thread(target=self._event_ticks, name="percept-ticks", daemon=True)
        self._event_thread.start()
        self._status_timer = rospy.Timer(rospy.Duration(1.0 / config.status_rate_hz), self._on_status_tick)
        self._heartbeat_timer = rospy.Timer(rospy.Duration(HEARTBEAT_PERIOD_S), self._on_heartbeat)
        rospy.loginfo("%s: initialisation complete; mode disabled", rospy.get_name())

    # -- callbacks: convert and store ----------------------------------------------------------
    def _store(self, role: str, value) -> None:
        now = rospy.get_time()
        with self._lock:
            if value is not None:
                self._latest[role] = value
            first = role not in self._first_received
            if first:
                self._first_received[role] = now
        if first:
            rospy.loginfo("%s: receiving %s", rospy.get_name(), self._topic_of_role[role])

    def _on_joint_state(self, msg: JointState) -> None:
        self._store("JointStates", conv.joint_state_from_msg(msg, rospy.get_time()))

    def _on_faces(self, msg) -> None:
        # The face message carries no time stamp: its capture time is the arrival minus the latency.
        self._store("FaceDetection", conv.faces_from_msg(msg, rospy.get_time() - self._face_latency_s))
        self._percept_arrived.set()

    def _on_sound(self, msg: Float32) -> None:
        self._store("SoundLocalization", conv.sound_from_msg(msg, rospy.get_time() - self._sound_latency_s,
                                                             sign=self.config.value("soundAngleSign")))
        self._percept_arrived.set()

    def _on_pose(self, msg: Pose2D) -> None:
        self._store("RobotPose", conv.pose_from_msg(msg, rospy.get_time()))

    def _on_image(self, msg: Image) -> None:
        try:
            frame: Optional[CameraFrame] = conv.image_from_msg(msg, rospy.get_time())
        except ValueError as error:
            if not self._image_error_logged:
                rospy.logerr("%s: camera image ignored: %s", rospy.get_name(), error)
                self._image_error_logged = True
            frame = None
        self._store("Camera", frame)

    # -- the service: answers at once ------------------------------------------------------------
    def _on_set_mode(self, request) -> "setModeResponse":
        location = (request.location_x, request.location_y, request.location_z)
        with self._lock:
            result = self.controller.set_mode(request.state, location)
        if result.success:
            rospy.loginfo("%s: set_mode(%r): %s", rospy.get_name(), request.state, result.message)
        else:
            rospy.logerr("%s: set_mode(%r) refused: %s; the mode stays %s", rospy.get_name(), request.state,
                         result.message, self.controller.mode.value)
        self._publish_status(force=True)
        return setModeResponse(mode_set_success=1 if result.success else 0)

    # -- the control loop ------------------------------------------------------------------------
    def _snapshot(self) -> Percepts:
        latest = self._latest
        return Percepts(
            joints=latest.get("JointStates"),
            faces=latest.get("FaceDetection"),
            sound=latest.get("SoundLocalization"),
            pose=latest.get("RobotPose"),
            image=latest.get("Camera"),
        )

    def _event_ticks(self) -> None:
        """Run a control tick whenever a face or sound message has arrived."""
        while not rospy.is_shutdown() and not self._stopping:
            if self._percept_arrived.wait(0.5):
                self._percept_arrived.clear()
                self._on_control_tick(None, woken=True)

    def _on_control_tick(self, _event, woken: bool = False) -> None:
        if rospy.is_shutdown() or self._stopping:
            return
        with self._tick_lock:
            now = rospy.get_time()
            with self._lock:
                if not woken and self.controller.idle and now - self._last_idle_tick_s < 1.0 / IDLE_RATE_HZ:
                    return
                self._last_idle_tick_s = now
                snapshot = self._snapshot()
                decision = self.controller.step(snapshot, now)
                self.explainer.after_tick(now, snapshot, decision)
                waiting = self.controller.active_mode.waiting_for
            self._act(decision, now)
        if waiting and now - self._last_wait_log_s > WAIT_LOG_PERIOD_S:
            self._last_wait_log_s = now
            topics = ", ".join(self._topic_of_role.get(role, role) for role in waiting)
            rospy.logwarn("%s: %s mode is waiting for %s", rospy.get_name(), self.controller.mode.value, topics)
        self._publish_status()

    def _act(self, decision: Decision, now_s: float) -> None:
        # verboseMode's per-decision lines come from the explainer (throttled), with the tick's time.
        if decision.cancel_head and decision.head is None:
            self._pending_goal = None
            if self._head.gh is not None:
                self._head.cancel_goal()
        if decision.head is not None:
            self._pending_goal = conv.trajectory_goal_to_msg(decision.head, stamped=self._stamp_goals)
            self._pending_goal_kept = False
        if decision.base is not None:
            self._publish_base(conv.base_to_twist(decision.base))
        self._send_pending_goal()

    def _send_pending_goal(self) -> None:
        connected = self._head_server_connected()
        if connected != self._server_was_connected:
            self._server_was_connected = connected
            if connected:
                rospy.loginfo("%s: head action server %s connected", rospy.get_name(), self.config.topics.head)
            else:
                rospy.logwarn("%s: head action server %s lost", rospy.get_name(), self.config.topics.head)
        if self._pending_goal is None:
            return
        if not connected:
            self._pending_goal_kept = True
            return  # a goal is kept until the server is there (the heartbeat reports it)
        stamp = self._pending_goal.trajectory.header.stamp
        if self._pending_goal_kept and not stamp.is_zero() and rospy.get_time() - stamp.to_sec() > PENDING_GOAL_MAX_AGE_S:
            stamp.secs, stamp.nsecs = 0, 0
        self._head.send_goal(self._pending_goal)
        self._pending_goal = None

    def _head_server_connected(self) -> bool:
        client = self._head.action_client
        return client.last_status_msg is not None and client.pub_goal.get_num_connections() > 0

    def _publish_base(self, twist: Twist) -> None:
        try:
            self._wheels.publish(twist)
        except rospy.ROSException:
            pass  # shutting down

    # -- status and diagnostics ------------------------------------------------------------------
    def _publish_status(self, force: bool = False) -> None:
        with self._status_lock:
            with self._lock:
                current = (self.controller.mode, self.controller.status)
            if not force and current == self._last_published:
                return
            self._send_status(current)

    def _send_status(self, current) -> None:
        mode, status = current
        self._last_published = current
        try:
            self._status.publish(conv.status_to_msg(mode, status))
        except rospy.ROSException:
            pass

    def _on_status_tick(self, _event) -> None:
        if rospy.is_shutdown():
            return
        with self._status_lock:
            with self._lock:
                current = (self.controller.mode, self.controller.status)
            self._send_status(current)

    def _on_heartbeat(self, _event) -> None:
        if rospy.is_shutdown():
            return
        with self._lock:
            mode = self.controller.mode.value
            silent = [self._topic_of_role[r] for r in INPUT_ROLES if r not in self._first_received]
        server = "connected" if self._head_server_connected() else "NOT connected"
        line = f"{rospy.get_name()}: running; mode {mode}; head action server {server}"
        if silent:
            line += "; no message yet on " + ", ".join(silent)
        rospy.loginfo(line)
        if self._pending_goal is not None:
            rospy.logwarn("%s: a head goal is waiting for the action server %s", rospy.get_name(),
                          self.config.topics.head)

    # -- shutdown --------------------------------------------------------------------------------
    def shutdown(self) -> None:
        """Centre the head, stop the base; waits at most a few seconds for the head."""
        if self._stopping:
            return
        self._stopping = True
        rospy.logwarn("%s: shutting down: centring the head and stopping the base", rospy.get_name())
        for timer in (self._control_timer, self._status_timer, self._heartbeat_timer):
            timer.shutdown()
        with self._tick_lock, self._lock:
            self.explainer.close(rospy.get_time())
        self._publish_base(conv.base_to_twist(BaseRotation(stop=True)))
        with self._lock:
            joints = self._latest.get("JointStates")
        if self._head_server_connected():
            goal = self.controller.envelope.enforce_head(plan_head_move(CENTRE_POSE, rospy.get_time(), joints))
            self._head.send_goal(conv.trajectory_goal_to_msg(goal, stamped=self._stamp_goals))
            deadline = time.monotonic() + SHUTDOWN_CENTRE_TIMEOUT_S
            while time.monotonic() < deadline:
                state = self._head.get_state()
                if state not in (GoalStatus.PENDING, GoalStatus.ACTIVE):
                    break
                time.sleep(0.02)
        else:
            rospy.logwarn("%s: head action server not connected; the head could not be centred", rospy.get_name())
        self._publish_base(conv.base_to_twist(BaseRotation(stop=True)))
        rospy.logwarn("%s: terminated", rospy.get_name())


def private_overrides() -> Dict[str, str]:
    """Private parameters that override configuration keys (``~platform``, ``~camera``, ...)."""
    params = rospy.get_param("~", {}) or {}
    return {key: str(value).lower() if isinstance(value, bool) else str(value)
            for key, value in params.items() if key != "config"}


def main(config_path: Optional[str]) -> int:
    """Start the node: load the configuration (file, then ``~config`` and private overrides), run."""
    from ..config import DEFAULT_CONFIG_PATH, ConfigError, load_config

    path = config_path or str(DEFAULT_CONFIG_PATH)
    try:
        load_config(path)  # fail fast, before ROS, on a bad file
    except ConfigError as error:
        for problem in error.problems:
            print(f"overtAttention: configuration error: {problem}", file=sys.stderr, flush=True)
        return 1
    rospy.init_node(NODE_NAME, disable_signals=True)
    path = rospy.get_param("~config", path)
    try:
        config = load_config(path, private_overrides())
    except ConfigError as error:
        for problem in error.problems:
            rospy.logfatal("%s: configuration error: %s", rospy.get_name(), problem)
        return 1
    return run(config)


def run(config: Config) -> int:
    """Run the node until SIGINT, SIGTERM or ``rosnode kill``; returns the exit code."""
    route_core_logging(verbose=config.verbose)
    node = OvertAttentionNode(config)
    stop = threading.Event()

    def on_signal(signum, _frame):
        stop.set()

    signal.signal(signal.SIGINT, on_signal)
    signal.signal(signal.SIGTERM, on_signal)
    # Client shutdown hooks run before rospy unregisters from the master, so the centring goal still
    # reaches the head controller when the node is stopped by `rosnode kill`.
    rospy.on_shutdown(node.shutdown)
    while not stop.is_set() and not rospy.is_shutdown():
        stop.wait(0.1)
    if not rospy.is_shutdown():
        node.shutdown()
        rospy.signal_shutdown("stopped by signal")
    return 0
