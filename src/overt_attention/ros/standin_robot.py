"""A stand-in Pepper for running the node without a robot: head action server, joints, base, pose.

It serves ``FollowJointTrajectory`` on the head topic (follows the trajectory within Pepper's
velocity limits, publishes feedback, reports success, honours cancel and pre-emption), publishes
``/joint_states`` at 50 Hz, turns the base for displacement (``cmd_moveto``) and velocity
(``cmd_vel``) commands and publishes ``/robotLocalization/pose`` (theta in degrees). The dynamics
are the simulator's plants, so the stand-in and the simulated world move alike.
"""

from __future__ import annotations

import argparse
import threading
from typing import List, Optional

import actionlib
import rospy
from geometry_msgs.msg import Pose2D, Twist
from sensor_msgs.msg import JointState

from ..config import Config
from ..sim.plants import BasePlant, HeadPlant
from ..types import HeadPose, RobotPose
from . import conversions as conv
from .messages import FollowJointTrajectoryAction, FollowJointTrajectoryFeedback, FollowJointTrajectoryResult

NODE_NAME = "standinRobot"
JOINT_STATE_RATE_HZ = 50.0
POSE_RATE_HZ = 20.0
#: Extra time after a trajectory's end for the head to settle before the goal succeeds.
GOAL_SETTLE_S = 0.05


class StandinRobot:
    """Owns a head plant and a base plant and exposes them over the robot's ROS interfaces."""

    def __init__(self, config: Config, *, start_pose: RobotPose, cmd_vel_topic: str = "/cmd_vel") -> None:
        self._lock = threading.Lock()
        now = rospy.get_time()
        self.head = HeadPlant(initial=HeadPose(0.0, 0.0))
        self.base = BasePlant(pose=RobotPose(now, start_pose.x_m, start_pose.y_m, start_pose.theta_rad))
        self._goal_count = 0
        topics = config.topics
        self._joint_pub = rospy.Publisher(topics.joint_states, JointState, queue_size=1)
        self._pose_pub = rospy.Publisher(topics.robot_pose, Pose2D, queue_size=1)
        self._wheel_subs: List[rospy.Subscriber] = [
            rospy.Subscriber(topics.wheels, Twist, self._on_wheels, callback_args="moveto"
                             if config.base_interface == "moveto" else "velocity", queue_size=10),
        ]
        if cmd_vel_topic and cmd_vel_topic != topics.wheels:
            self._wheel_subs.append(rospy.Subscriber(cmd_vel_topic, Twist, self._on_wheels,
                                                     callback_args="velocity", queue_size=10))
        self._server = actionlib.SimpleActionServer(
            topics.head, FollowJointTrajectoryAction, execute_cb=self._execute, auto_start=False
        )
        self._server.start()
        self._joint_timer = rospy.Timer(rospy.Duration(1.0 / JOINT_STATE_RATE_HZ), self._publish_joints)
        self._pose_timer = rospy.Timer(rospy.Duration(1.0 / POSE_RATE_HZ), self._publish_pose)
        rospy.loginfo("%s: serving %s; publishing %s and %s; base commands on %s",
                      rospy.get_name(), topics.head, topics.joint_states, topics.robot_pose,
                      ", ".join(s.name for s in self._wheel_subs))

    def _on_wheels(self, twist: Twist, interface: str) -> None:
        command = conv.twist_to_base(twist, interface=interface)
        with self._lock:
            self.base.command(command, rospy.get_time())

    def _publish_joints(self, _event) -> None:
        if rospy.is_shutdown():
            return
        with self._lock:
            sample = self.head.step(rospy.get_time())
        try:
            self._joint_pub.publish(conv.joint_state_to_msg(sample))
        except rospy.ROSException:
            pass

    def _publish_pose(self, _event) -> None:
        if rospy.is_shutdown():
            return
        with self._lock:
            pose = self.base.step(rospy.get_time())
        try:
            self._pose_pub.publish(conv.pose_to_msg(pose))
        except rospy.ROSException:
            pass

    def _execute(self, goal) -> None:
        """Follow one goal; runs in the action server's thread, polling for pre-emption."""
        start = rospy.get_time()
        try:
            trajectory = conv.trajectory_from_goal_msg(goal, start)
        except ValueError as error:
            result = FollowJointTrajectoryResult(error_code=FollowJointTrajectoryResult.INVALID_JOINTS,
                                                 error_string=str(error))
            self._server.set_aborted(result, str(error))
            return
        if not trajectory.points:
            self._server.set_succeeded(FollowJointTrajectoryResult(error_string="empty trajectory"))
            return
        with self._lock:
            self._goal_count += 1
            self.head.set_trajectory(trajectory)
        end_s = start + trajectory.duration_s + GOAL_SETTLE_S
        rate = rospy.Rate(JOINT_STATE_RATE_HZ)
        while not rospy.is_shutdown():
            now = rospy.get_time()
            if self._server.is_preempt_requested():
                with self._lock:
                    if not self._server.is_new_goal_available():
                        self.head.cancel(now)
                self._server.set_preempted(FollowJointTrajectoryResult(error_string="preempted"))
                return
            with self._lock:
                sample = self.head.step(now)
            feedback = FollowJointTrajectoryFeedback()
            feedback.joint_names = list(conv.HEAD_JOINT_NAMES)
            feedback.actual.positions = [sample.pitch_rad, sample.yaw_rad]
            self._server.publish_feedback(feedback)
            if now >= end_s:
                break
            try:
                rate.sleep()
            except rospy.ROSInterruptException:
                return
        self._server.set_succeeded(FollowJointTrajectoryResult(error_code=0, error_string="ok"))


def run(config: Config, argv: Optional[List[str]] = None) -> int:
    parser = argparse.ArgumentParser(prog="overt-attention standin-robot", description=__doc__.splitlines()[0])
    parser.add_argument("--x", type=float, default=0.0, help="start x in metres")
    parser.add_argument("--y", type=float, default=0.0, help="start y in metres")
    parser.add_argument("--theta-deg", type=float, default=0.0, help="start heading in degrees")
    args = parser.parse_args(argv)
    import math

    rospy.init_node(NODE_NAME)
    StandinRobot(config, start_pose=RobotPose(0.0, args.x, args.y, math.radians(args.theta_deg)))
    rospy.spin()
    return 0
