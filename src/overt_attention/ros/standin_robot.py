"""A stand-in Pepper for running the node without a robot, and the robot interfaces it shares with the simulator.

:class:`HeadActionServer` serves ``FollowJointTrajectory`` on the head topic (follows the
trajectory within Pepper's velocity limits, publishes feedback, reports success, honours cancel
and pre-emption) over any :class:`HeadDriver`; :func:`subscribe_base_commands` turns
displacement (``cmd_moveto``) and velocity (``cmd_vel``) commands into :class:`BaseRotation`.
Both are used by :class:`StandinRobot` (plants only, wall or ROS time) and by the simulator node
(``sim_node.py``, the plants inside a :class:`~overt_attention.sim.world.SimWorld`).

The stand-in publishes ``/joint_states`` at 50 Hz and ``/robotLocalization/pose`` (theta in
degrees). The dynamics are the simulator's plants, so the stand-in and the simulated world move
alike.
"""

from __future__ import annotations

import argparse
import math
import threading
from typing import Callable, List, Optional, Protocol

import actionlib
import rospy
from geometry_msgs.msg import Pose2D, Twist
from sensor_msgs.msg import JointState

from ..settings.config import Config
from ..sim.plants import BasePlant, HeadPlant
from ..types import BaseRotation, HeadPose, HeadTrajectory, JointStateSample, RobotPose
from . import conversions as conv
from .messages import FollowJointTrajectoryAction, FollowJointTrajectoryFeedback, FollowJointTrajectoryResult
from .publishing import publish_unless_shutting_down

NODE_NAME = "standinRobot"
JOINT_STATE_RATE_HZ = 50.0
POSE_RATE_HZ = 20.0
#: Extra time after a trajectory's end for the head to settle before the goal succeeds.
GOAL_SETTLE_S = 0.05
#: How often (wall seconds) a running head goal looks for a pre-emption or a cancel it was not woken for.
GOAL_POLL_WALL_S = 0.005


class HeadDriver(Protocol):
    """What the head action server needs from a head: start, cancel, sample (thread-safe)."""

    def start(self, trajectory: HeadTrajectory) -> None: ...

    def cancel(self, now_s: float) -> None: ...

    def sample(self, now_s: float) -> JointStateSample: ...


class HeadActionServer:
    """``FollowJointTrajectory`` over a :class:`HeadDriver`, in ROS time (wall or ``/clock``).

    A goal starts at its header stamp (zero: on arrival; a stamp in the past is taken up from
    where the running goal is then, as a joint trajectory controller does) and succeeds once its
    last point's time plus :data:`GOAL_SETTLE_S` has passed; feedback goes out at ``feedback_rate_hz``. A cancel
    without a new goal holds the head where it is. A new goal pre-empts the running one at once, as
    a trajectory controller does it:

    actionlib's ``SimpleActionServer`` starts the next goal only after its execute loop has waited
    up to 0.1 s (wall) once the pre-empted goal's callback has returned; the trajectory, which
    starts on arrival, then runs that much late (0.2 s of simulation time at twice real time, 9-13
    deg of gaze error while tracking a person during a base turn). Here the running callback
    accepts a pre-empting goal itself, woken by the server's pre-emption callback, and starts it
    at once.
    """

    def __init__(self, topic: str, head: HeadDriver, *, feedback_rate_hz: float = JOINT_STATE_RATE_HZ) -> None:
        if not feedback_rate_hz > 0:
            raise ValueError(f"`feedback_rate_hz` must be positive; got {feedback_rate_hz!r}")
        self._head = head
        self._feedback_rate_hz = float(feedback_rate_hz)
        self.goal_count = 0
        self._wake = threading.Event()
        self._server = actionlib.SimpleActionServer(topic, FollowJointTrajectoryAction, execute_cb=self._execute,
                                                    auto_start=False)
        self._server.register_preempt_callback(self._wake.set)
        self._server.start()

    def _execute(self, goal) -> None:
        while goal is not None:
            goal = self._follow(goal)

    def _follow(self, goal):
        """Follow one goal; returns the goal that pre-empted it (accepted), else None."""
        start = conv.goal_start_s(goal, rospy.get_time())
        try:
            trajectory = conv.trajectory_from_goal_msg(goal, start)
        except ValueError as error:
            result = FollowJointTrajectoryResult(error_code=FollowJointTrajectoryResult.INVALID_JOINTS,
                                                 error_string=str(error))
            self._server.set_aborted(result, str(error))
            return None
        if not trajectory.points:
            self._server.set_succeeded(FollowJointTrajectoryResult(error_string="empty trajectory"))
            return None
        self.goal_count += 1
        self._head.start(trajectory)
        end_s = start + trajectory.duration_s + GOAL_SETTLE_S
        period_s = 1.0 / self._feedback_rate_hz
        next_feedback_s = start
        while not rospy.is_shutdown():
            self._wake.clear()
            now = rospy.get_time()
            if self._server.is_preempt_requested():
                if self._server.is_new_goal_available():
                    return self._server.accept_new_goal()  # the running goal ends as pre-empted
                self._head.cancel(now)
                self._server.set_preempted(FollowJointTrajectoryResult(error_string="preempted"))
                return None
            if now >= next_feedback_s:
                next_feedback_s = max(next_feedback_s + period_s, now)
                sample = self._head.sample(now)
                feedback = FollowJointTrajectoryFeedback()
                feedback.header.stamp = rospy.Time.from_sec(sample.stamp_s)
                feedback.joint_names = list(conv.HEAD_JOINT_NAMES)
                feedback.actual.positions = [sample.pitch_rad, sample.yaw_rad]
                feedback.actual.velocities = [sample.pitch_vel_rad_s, sample.yaw_vel_rad_s]
                self._server.publish_feedback(feedback)
            if now >= end_s:
                break
            self._wake.wait(GOAL_POLL_WALL_S)
        if not rospy.is_shutdown():
            self._server.set_succeeded(FollowJointTrajectoryResult(error_code=0, error_string="ok"))
        return None


def subscribe_base_commands(config: Config, apply: Callable[[BaseRotation], None], *,
                            cmd_vel_topic: str = "/cmd_vel") -> List[rospy.Subscriber]:
    """Subscribe to the Wheels topic (with the configured interface) and to ``cmd_vel_topic`` (velocity).

    ``apply`` receives each command as a :class:`BaseRotation`; it must be thread-safe.
    """
    wheels = config.topics.wheels
    interface = "moveto" if config.motion.base_interface == "moveto" else "velocity"

    def on_twist(twist: Twist, kind: str) -> None:
        apply(conv.twist_to_base(twist, interface=kind))

    subs = [rospy.Subscriber(wheels, Twist, on_twist, callback_args=interface, queue_size=10)]
    if cmd_vel_topic and cmd_vel_topic != wheels:
        subs.append(rospy.Subscriber(cmd_vel_topic, Twist, on_twist, callback_args="velocity", queue_size=10))
    return subs


class _PlantHead:
    """A :class:`HeadPlant` behind a lock, as a :class:`HeadDriver`."""

    def __init__(self, plant: HeadPlant, lock: threading.Lock) -> None:
        self._plant, self._lock = plant, lock

    def start(self, trajectory: HeadTrajectory) -> None:
        with self._lock:
            self._plant.set_trajectory(trajectory)

    def cancel(self, now_s: float) -> None:
        with self._lock:
            self._plant.cancel(now_s)

    def sample(self, now_s: float) -> JointStateSample:
        with self._lock:
            return self._plant.step(now_s)


class StandinRobot:
    """Owns a head plant and a base plant and exposes them over the robot's ROS interfaces."""

    def __init__(self, config: Config, *, start_pose: RobotPose, cmd_vel_topic: str = "/cmd_vel") -> None:
        self._lock = threading.Lock()
        now = rospy.get_time()
        self.head = HeadPlant(initial=HeadPose(0.0, 0.0))
        self.base = BasePlant(pose=RobotPose(now, start_pose.x_m, start_pose.y_m, start_pose.theta_rad))
        topics = config.topics
        self._joint_pub = rospy.Publisher(topics.joint_states, JointState, queue_size=1)
        self._pose_pub = rospy.Publisher(topics.robot_pose, Pose2D, queue_size=1)
        self._wheel_subs = subscribe_base_commands(config, self._on_base_command, cmd_vel_topic=cmd_vel_topic)
        self._server = HeadActionServer(topics.head, _PlantHead(self.head, self._lock))
        self._joint_timer = rospy.Timer(rospy.Duration(1.0 / JOINT_STATE_RATE_HZ), self._publish_joints)
        self._pose_timer = rospy.Timer(rospy.Duration(1.0 / POSE_RATE_HZ), self._publish_pose)
        rospy.loginfo("%s: serving %s; publishing %s and %s; base commands on %s",
                      rospy.get_name(), topics.head, topics.joint_states, topics.robot_pose,
                      ", ".join(s.name for s in self._wheel_subs))

    @property
    def goal_count(self) -> int:
        return self._server.goal_count

    def _on_base_command(self, command: BaseRotation) -> None:
        with self._lock:
            self.base.command(command, rospy.get_time())

    def _publish_joints(self, _event) -> None:
        if rospy.is_shutdown():
            return
        with self._lock:
            sample = self.head.step(rospy.get_time())
        publish_unless_shutting_down(self._joint_pub, conv.joint_state_to_msg(sample))

    def _publish_pose(self, _event) -> None:
        if rospy.is_shutdown():
            return
        with self._lock:
            pose = self.base.step(rospy.get_time())
        publish_unless_shutting_down(self._pose_pub, conv.pose_to_msg(pose))


def run(config: Config, argv: Optional[List[str]] = None) -> int:
    parser = argparse.ArgumentParser(prog="overt-attention standin-robot", description=__doc__.splitlines()[0])
    parser.add_argument("--x", type=float, default=0.0, help="start x in metres")
    parser.add_argument("--y", type=float, default=0.0, help="start y in metres")
    parser.add_argument("--theta-deg", type=float, default=0.0, help="start heading in degrees")
    args = parser.parse_args(argv)

    rospy.init_node(NODE_NAME)
    StandinRobot(config, start_pose=RobotPose(0.0, args.x, args.y, math.radians(args.theta_deg)))
    rospy.spin()
    return 0
