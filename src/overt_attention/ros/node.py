"""The ``overtAttention`` ROS node: a thin shell around :class:`~overt_attention.control.controller.AttentionController`.

Callbacks convert, check and store the latest value of each input (:mod:`.inputs`); the control
loop (:mod:`.loop`, a thread of its own that cannot die) runs one supervised tick at a time
(:class:`~overt_attention.runtime.supervisor.TickSupervisor`): a snapshot, a controller step, and
what it decides sent. The service answers at once. Nothing in the loop waits for the robot.
"""

from __future__ import annotations

import logging
import math
import signal
import sys
import threading
import time
from typing import Dict, Optional

import rosgraph
import rospy
from actionlib_msgs.msg import GoalStatus
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import Pose2D, Twist
from sensor_msgs.msg import Image, JointState
from std_msgs.msg import Float32

from ..settings.config import Config
from ..control.controller import AttentionController
from ..modes.base import CENTRE_POSE
from ..motion import plan_head_move
from ..runtime.health import HealthMonitor
from ..runtime.supervisor import TickSupervisor
from ..runtime.validation import InputValidator
from ..types import Action, BaseRotation
from . import conversions as conv
from .diagnostics import DIAGNOSTICS_TOPIC, MasterWatch, diagnostics_msg
from .explainer import NodeExplainer
from .head_client import HeadGoals
from ..runtime.inputs import MAX_INPUT_AGE_S, InputStore
from ..runtime.loop import EXIT_LOOP_STALLED, ControlLoop, Reporter, SupervisedThread, note_base_command  # noqa: F401
from .logging_bridge import route_core_logging
from .tick_trace import TickTracer, message_checksum
from .messages import Status, face_detection_msg_file, setMode, setModeResponse
from .publishing import publish_unless_shutting_down

NODE_NAME = "overtAttention"
SERVICE_NAME = "/overtAttention/set_mode"
STATUS_TOPIC = "/overtAttention/mode"
IMAGE_BUFF_SIZE = 2**24
#: The camera subscription is dropped when no mode has read images for this long.
CAMERA_RELEASE_S = 2.0
#: With faceImageSize "camera", a mode that reads faces but no images needs the images' size only:
#: the camera is received again when no image came for this long (then for CAMERA_RELEASE_S).
IMAGE_SIZE_RECHECK_S = 30.0
SHUTDOWN_CENTRE_TIMEOUT_S = 2.5
#: The exit code when the ROS master was restarted under the node (roslaunch's respawn restarts it).
EXIT_MASTER_RESTARTED = 3
#: How long the service and the status wait for a tick in progress before answering without it.
LOCK_WAIT_S = 0.25
MASTER_CHECK_PERIOD_S = 1.0

INPUT_ROLES = ("JointStates", "FaceDetection", "SoundLocalization", "RobotPose", "Camera")
#: The shared loop's and input store's messages, routed to rospy (``route_core_logging``).
LOG = logging.getLogger("overt_attention.node")


class OvertAttentionNode:
    """Wires topics, the action client, the service and the threads to the supervised controller."""

    def __init__(self, config: Config) -> None:
        self.config = config
        self.controller = AttentionController(config)
        self.supervisor = TickSupervisor(self.controller)
        # One lock for the controller: a tick and a request never interleave, so a mode change is
        # atomic with respect to the tick. The inputs have their own lock, so a tick that hangs
        # holds up neither the callbacks nor (they wait at most LOCK_WAIT_S) the service and status.
        self.lock = threading.Lock()
        self._known_status = (self.controller.mode, self.controller.status)
        #: Set by the watchdog when the loop stayed stalled: the node exits with this code.
        self.exit_request: Optional[tuple] = None
        self._status_lock = threading.Lock()
        self._last_published: Optional[tuple] = None
        self._goal_options = {"stamped": config.head_goal_start == "planned", "knots_only": config.head_goal_points == "knots"}
        self.stopping = False
        self.base_moving_since_wall: Optional[float] = None
        self.base_last_command_wall = 0.0
        topics = config.topics
        self.topic_of_role = {
            "JointStates": topics.joint_states, "FaceDetection": topics.face_detection,
            "SoundLocalization": topics.sound_localization, "RobotPose": topics.robot_pose, "Camera": topics.camera,
        }
        self.health = HealthMonitor(NODE_NAME, config.control_rate_hz,
                                    {role: (self.topic_of_role[role], MAX_INPUT_AGE_S[role]) for role in INPUT_ROLES})
        validator = InputValidator(self.controller.envelope.head, face_image_size=config.face_image_size)
        self._faces_sized_by_camera = config.face_image_size is None
        self.inputs = InputStore(self.topic_of_role, self.health, validator, threading.Lock(), clock=rospy.get_time,
                                 log=LOG)
        #: Set by the face and sound callbacks to wake the loop; made before the first subscription.
        self.percept_arrived = threading.Event()
        self._face_latency_s = config.face_detection_latency_s
        self._sound_latency_s = config.sound_detection_latency_s

        rospy.loginfo("%s: startup", rospy.get_name())
        for line in config.describe():
            rospy.loginfo("%s: %s", rospy.get_name(), line)
        self._subscribe(topics)
        self.head = HeadGoals(topics.head)
        rospy.loginfo("%s: head goals go to the action server %s", rospy.get_name(), topics.head)
        self._wheels = rospy.Publisher(topics.wheels, Twist, queue_size=1)  # not latched: no old turn replayed
        rospy.loginfo("%s: base commands go to %s (%s interface)", rospy.get_name(), topics.wheels,
                      config.motion.base_interface)
        self._status = rospy.Publisher(STATUS_TOPIC, Status, queue_size=1, latch=True)
        self._diagnostics = rospy.Publisher(DIAGNOSTICS_TOPIC, DiagnosticArray, queue_size=10)
        self.reporter = Reporter(self)  # before the service: a request hands its log line to it
        self._service = rospy.Service(SERVICE_NAME, setMode, self._on_set_mode)
        rospy.loginfo("%s: serving %s; publishing %s at %.0f Hz and %s at 1 Hz", rospy.get_name(), SERVICE_NAME,
                      STATUS_TOPIC, config.status_rate_hz, DIAGNOSTICS_TOPIC)
        self.publish_status(force=True)
        self.tracer = TickTracer()  # before the loop: each tick asks it whether anyone records
        self.inputs.traced = self.tracer.wanted
        self.loop = ControlLoop(self)
        # The explanation topics (events, gaze target, debug images on demand) beside the loop.
        self.explainer = NodeExplainer(config, self.controller, stale_after_s=MAX_INPUT_AGE_S)
        # The list first: a thread that starts at once may ask for the others' errors.
        self.threads: list = []
        self.threads.append(SupervisedThread("control-loop", self.loop.iteration, lambda: self.stopping))
        self.threads.append(SupervisedThread("reporter", self.reporter.iteration, lambda: self.stopping))
        self.threads.append(SupervisedThread("debug-images", self.explainer.render_iteration, lambda: self.stopping))
        rospy.loginfo("%s: initialisation complete; mode disabled", rospy.get_name())

    def _subscribe(self, topics) -> None:
        self._subscribers = [
            rospy.Subscriber(topics.joint_states, JointState, self._on_joint_state, queue_size=1),
            rospy.Subscriber(topics.face_detection, face_detection_msg_file, self._on_faces, queue_size=1),
            rospy.Subscriber(topics.sound_localization, Float32, self._on_sound, queue_size=1),
            rospy.Subscriber(topics.robot_pose, Pose2D, self._on_pose, queue_size=1),
        ]
        for role in INPUT_ROLES:
            when = " while a mode that reads images runs" if role == "Camera" else ", waiting for its first message"
            rospy.loginfo("%s: subscribed to %s (%s)%s", rospy.get_name(), self.topic_of_role[role], role, when)
        self._camera: Optional[rospy.Subscriber] = None
        self._camera_unread_since: Optional[float] = None
        self._last_image_wall = -math.inf  # when the last camera image arrived (monotonic)
        self.health.input_subscribed("Camera", False)

    def update_camera_subscription(self, now_wall: float) -> None:
        """Receive camera images only while the mode in use reads them or someone watches the debug
        camera view (the reporter thread calls this).

        Images are the node's largest input by far (27 MB/s at 640 x 480 and 30 Hz) and only some
        modes read them. A mode that does subscribes at once; the subscription is dropped once no
        mode has read images for ``CAMERA_RELEASE_S`` (a quick succession of modes keeps it).
        """
        # Read without the tick lock (one attribute): the reporter never waits for a tick that hangs.
        # With faceImageSize "camera" the face pixels refer to the received images' size, so a
        # mode that reads faces needs an image now and then: the core keeps the last size it saw.
        mode = self.controller.active_mode
        size_due = self._faces_sized_by_camera and now_wall - self._last_image_wall >= IMAGE_SIZE_RECHECK_S
        wanted = mode.reads_images or (mode.reads_faces and size_due) or self.explainer.camera_wanted()
        if wanted:
            self._camera_unread_since = None
            if self._camera is None:
                self._camera = rospy.Subscriber(self.topic_of_role["Camera"], Image, self._on_image, queue_size=1,
                                                buff_size=IMAGE_BUFF_SIZE)
                self.health.input_subscribed("Camera", True)
            return
        if self._camera is None:
            return
        if self._camera_unread_since is None:
            self._camera_unread_since = now_wall
        elif now_wall - self._camera_unread_since >= CAMERA_RELEASE_S:
            self._camera.unregister()
            self._camera = None
            self.health.input_subscribed("Camera", False)
            self.inputs.forget("Camera")

    # -- callbacks: convert, check and store ---------------------------------------------------
    def _on_joint_state(self, msg: JointState) -> None:
        self.inputs.accept("JointStates", lambda t_s: conv.joint_state_from_msg(msg, t_s),
                           self.inputs.validator.joints, msg.header.stamp.to_sec())

    def _on_faces(self, msg) -> None:
        # The face message carries no time stamp: its capture time is the arrival minus the latency.
        if self.inputs.accept("FaceDetection", lambda t_s: conv.faces_from_msg(msg, t_s - self._face_latency_s),
                              self.inputs.validator.faces, checksum=lambda: message_checksum(msg)):
            self.percept_arrived.set()

    def _on_sound(self, msg: Float32) -> None:
        sign = self.config.social.sound_angle_sign
        if self.inputs.accept("SoundLocalization",
                              lambda t_s: conv.sound_from_msg(msg, t_s - self._sound_latency_s, sign=sign),
                              self.inputs.validator.sound, checksum=lambda: message_checksum(msg)):
            self.percept_arrived.set()

    def _on_pose(self, msg: Pose2D) -> None:
        self.inputs.accept("RobotPose", lambda t_s: conv.pose_from_msg(msg, t_s), self.inputs.validator.pose,
                           checksum=lambda: message_checksum(msg))

    def _on_image(self, msg: Image) -> None:
        self._last_image_wall = time.monotonic()
        self.inputs.accept("Camera", lambda t_s: conv.image_from_msg(msg, t_s), self.inputs.validator.image,
                           msg.header.stamp.to_sec())

    # -- the service: answers at once ------------------------------------------------------------
    def _on_set_mode(self, request) -> "setModeResponse":
        location = (request.location_x, request.location_y, request.location_z)
        if not self.lock.acquire(timeout=LOCK_WAIT_S):
            rospy.logerr("%s: set_mode(%r) refused: the control loop is stalled (a tick has not ended for %.2f s)",
                         rospy.get_name(), request.state, LOCK_WAIT_S)
            return setModeResponse(mode_set_success=0)
        try:
            result = self.supervisor.set_mode(request.state, location, pose=self.inputs.latest("RobotPose"))
            mode = self.controller.mode.value
        finally:
            self.lock.release()
        # The log line (0.6 ms in rospy) and the status (0.1 ms) go out from the reporter thread,
        # woken now: the answer does not wait for them.
        if result.success:
            self.reporter.later(rospy.loginfo, "%s: set_mode(%r): %s", rospy.get_name(), request.state, result.message)
        else:
            self.reporter.later(rospy.logerr, "%s: set_mode(%r) refused: %s; the mode stays %s", rospy.get_name(),
                                request.state, result.message, mode)
        self.reporter.wake()
        return setModeResponse(mode_set_success=1 if result.success else 0)

    # -- acting ----------------------------------------------------------------------------------
    def act(self, decision: Action, now_s: float) -> None:
        # verboseMode's per-decision lines come from the explainer (throttled), with the tick's time.
        try:
            if decision.cancel_head and decision.head is None:
                self.head.cancel()
            if decision.head is not None:
                self.head.plan(conv.trajectory_goal_to_msg(decision.head, **self._goal_options))
            if decision.base is not None:
                self.publish_base(decision.base)
            self.head.send_pending(now_s)
        except Exception:
            self.stop_base()
            raise

    def publish_base(self, command: BaseRotation) -> None:
        note_base_command(self, command)
        publish_unless_shutting_down(self._wheels, conv.base_to_twist(command))

    def stop_base(self) -> None:
        self.publish_base(BaseRotation(stop=True))

    def make_safe(self) -> None:
        """Stop the base and hold the head, from any thread (the watchdog's answer to a stall)."""
        self.stop_base()
        try:
            self.head.cancel()
        except Exception as error:
            rospy.logerr("%s: cancelling the head goal failed: %s", rospy.get_name(), error)

    def control_thread_errors(self) -> int:
        return sum(thread.errors for thread in self.threads)

    # -- what the shared loop asks of the shell (runtime.loop.Shell) -------------------------------
    clock_name = "ROS clock"

    def now(self) -> float:
        return rospy.get_time()

    def retry_due(self, now_s: float) -> bool:
        return self.head.retry_due(now_s)

    def head_description(self) -> str:
        return self.head.describe()

    def describe_inputs(self, roles) -> str:
        return ", ".join(self.topic_of_role.get(role, role) for role in roles)

    def after_step(self, now_s: float, percepts, decision: Action) -> None:
        self.explainer.after_tick(now_s, percepts, decision, self.inputs.ages_s())

    def tick_traced(self) -> bool:
        return self.tracer.wanted()

    def publish_trace(self, trace) -> None:
        self.tracer.publish(trace)

    def update_inputs(self, now_wall: float) -> None:
        self.update_camera_subscription(now_wall)

    def thread_errors(self) -> int:
        return self.control_thread_errors()

    def publish_health(self, entries) -> None:
        self.publish_diagnostics(entries)

    # -- status and diagnostics ------------------------------------------------------------------
    def publish_status(self, force: bool = False, wait_s: float = LOCK_WAIT_S) -> None:
        # Read and sent under one lock: a value read before a tick's newer one is never sent after it.
        with self._status_lock:
            current = self.current_status(wait_s)
            if not force and current == self._last_published:
                return
            self._last_published = current
            publish_unless_shutting_down(self._status, conv.status_to_msg(*current))

    def current_status(self, wait_s: float = LOCK_WAIT_S) -> tuple:
        """(mode, status) read under the tick lock, or the last one read when a tick holds it longer."""
        if self.lock.acquire(timeout=wait_s) if wait_s > 0 else self.lock.acquire(blocking=False):
            try:
                self._known_status = (self.controller.mode, self.controller.status)
            finally:
                self.lock.release()
        return self._known_status

    def publish_diagnostics(self, entries) -> None:
        publish_unless_shutting_down(self._diagnostics, diagnostics_msg(entries, rospy.Time.now()))

    # -- shutdown --------------------------------------------------------------------------------
    def shutdown(self) -> None:
        """Stop the threads and the base, centre the head; waits at most a few seconds for the head."""
        if self.stopping:
            return
        self.stopping = True
        rospy.logwarn("%s: shutting down: centring the head and stopping the base", rospy.get_name())
        for thread in self.threads:
            thread.join(1.0)
        self.stop_base()
        if self.lock.acquire(timeout=0.2):  # a hung tick may hold it: then the last events are not sent
            try:
                self.explainer.close(rospy.get_time())
            finally:
                self.lock.release()
        joints = self.inputs.latest("JointStates")
        if self.head.connected():
            goal = self.controller.envelope.enforce_head(plan_head_move(CENTRE_POSE, rospy.get_time(), joints))
            self.head.client.send_goal(conv.trajectory_goal_to_msg(goal, **self._goal_options))
            deadline = time.monotonic() + SHUTDOWN_CENTRE_TIMEOUT_S
            while time.monotonic() < deadline:
                if self.head.client.get_state() not in (GoalStatus.PENDING, GoalStatus.ACTIVE):
                    break
                time.sleep(0.02)
        else:
            rospy.logwarn("%s: head action server not connected; the head could not be centred", rospy.get_name())
        self.stop_base()
        rospy.logwarn("%s: terminated", rospy.get_name())


def private_overrides() -> Dict[str, str]:
    """Private parameters that override configuration keys (``~platform``, ``~camera``, ...)."""
    params = rospy.get_param("~", {}) or {}
    return {key: str(value).lower() if isinstance(value, bool) else str(value)
            for key, value in params.items() if key != "config"}


def main(config_path: Optional[str]) -> int:
    """Start the node: load the configuration (file, then ``~config`` and private overrides), run."""
    from ..settings.config import DEFAULT_CONFIG_PATH, ConfigError, load_config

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
    """Run the node until SIGINT, SIGTERM, ``rosnode kill`` or a restarted master; returns the exit code."""
    route_core_logging(verbose=config.verbose)
    # Before the node is built: a SIGTERM during start-up stops it cleanly too.
    stop = threading.Event()
    signal.signal(signal.SIGINT, lambda *_: stop.set())
    signal.signal(signal.SIGTERM, lambda *_: stop.set())
    node = OvertAttentionNode(config)
    # Client shutdown hooks run before rospy unregisters from the master, so the centring goal still
    # reaches the head controller when the node is stopped by `rosnode kill`.
    rospy.on_shutdown(node.shutdown)
    master = MasterWatch(rosgraph.get_master_uri(), rospy.get_name())
    code, next_check = 0, 0.0
    while not stop.is_set() and not rospy.is_shutdown():
        stop.wait(0.1)
        if node.exit_request is not None:
            code, reason = node.exit_request
            rospy.logfatal("%s: %s; exiting with code %d so that roslaunch's respawn starts a fresh node",
                           rospy.get_name(), reason, code)
            break
        for thread in node.threads:
            thread.ensure_alive()
        if time.monotonic() >= next_check:
            next_check = time.monotonic() + MASTER_CHECK_PERIOD_S
            restarted = master.restarted()
            if restarted:
                rospy.logfatal("%s: %s; exiting with code %d so that roslaunch's respawn starts a node that "
                               "registers with it", rospy.get_name(), restarted, EXIT_MASTER_RESTARTED)
                code = EXIT_MASTER_RESTARTED
                break
    if not rospy.is_shutdown():
        node.shutdown()
        rospy.signal_shutdown({0: "stopped by signal", EXIT_MASTER_RESTARTED: "the master was restarted"}
                             .get(code, "the control loop stalled"))
    return code
