"""The ``overtAttentionDriver`` node: the robot's pose from its odometry and a known starting pose.

D5.3's Option 2 for a robot without the robotLocalization node: the robot is placed at a measured
pose (x, y in metres, theta in degrees, in the world frame) and the odometry's motion since start-up
is added to it. It publishes ``geometry_msgs/Pose2D`` on the pose topic the node reads
(``/robotLocalization/pose``, theta in degrees like robotLocalization), once per odometry message.

Run ``overtAttentionDriver X Y THETA`` or with the private parameters ``~initial_robot_x``,
``~initial_robot_y``, ``~initial_robot_theta`` (degrees); ``~odometry_topic`` (default
``/naoqi_driver/odom``) and ``~pose_topic`` (default ``/robotLocalization/pose``).
"""

from __future__ import annotations

import argparse
import math
import sys
from typing import List, Optional, Tuple

#: (x_m, y_m, theta_rad)
Pose = Tuple[float, float, float]


def yaw_from_quaternion(x: float, y: float, z: float, w: float) -> float:
    """The rotation about z (rad) of a unit quaternion, as REP-103 frames use it."""
    return math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


def compose_from_start(initial: Pose, odom_start: Pose, odom_now: Pose) -> Pose:
    """The world pose: the odometry's motion since ``odom_start``, expressed in the robot's start frame,
    applied to ``initial``."""
    dx, dy = odom_now[0] - odom_start[0], odom_now[1] - odom_start[1]
    c, s = math.cos(-odom_start[2]), math.sin(-odom_start[2])
    local_x, local_y = c * dx - s * dy, s * dx + c * dy
    ci, si = math.cos(initial[2]), math.sin(initial[2])
    theta = initial[2] + (odom_now[2] - odom_start[2])
    theta = math.atan2(math.sin(theta), math.cos(theta))
    return (initial[0] + ci * local_x - si * local_y, initial[1] + si * local_x + ci * local_y, theta)


def run(argv: Optional[List[str]] = None) -> int:
    import rospy

    argv = rospy.myargv(argv if argv is not None else sys.argv)
    parser = argparse.ArgumentParser(prog="overtAttentionDriver", description=__doc__.splitlines()[0])
    parser.add_argument("pose", nargs="*", type=float, help="initial robot x (m), y (m), theta (deg)")
    args = parser.parse_args(argv[1:])
    if len(args.pose) not in (0, 3):
        parser.error("give the initial pose as three numbers: X Y THETA (metres, metres, degrees)")
    from geometry_msgs.msg import Pose2D

    from .publishing import publish_unless_shutting_down
    from . import messages  # noqa: F401  (puts the generated nav_msgs on the path outside catkin)
    from nav_msgs.msg import Odometry

    rospy.init_node("overtAttentionDriver")
    if args.pose:
        x0, y0, theta0_deg = args.pose
    else:
        x0 = float(rospy.get_param("~initial_robot_x", 0.0))
        y0 = float(rospy.get_param("~initial_robot_y", 0.0))
        theta0_deg = float(rospy.get_param("~initial_robot_theta", 0.0))
    if not all(math.isfinite(v) for v in (x0, y0, theta0_deg)):
        rospy.logfatal("%s: the initial pose must be finite numbers", rospy.get_name())
        return 2
    initial = (x0, y0, math.radians(theta0_deg))
    odometry_topic = rospy.get_param("~odometry_topic", "/naoqi_driver/odom")
    publisher = rospy.Publisher(rospy.get_param("~pose_topic", "/robotLocalization/pose"), Pose2D, queue_size=5)
    state = {"start": None}

    def on_odometry(msg) -> None:
        p, q = msg.pose.pose.position, msg.pose.pose.orientation
        now = (p.x, p.y, yaw_from_quaternion(q.x, q.y, q.z, q.w))
        if not all(math.isfinite(v) for v in now):
            return
        if state["start"] is None:
            state["start"] = now
        x, y, theta = compose_from_start(initial, state["start"], now)
        publish_unless_shutting_down(publisher, Pose2D(x, y, math.degrees(theta) % 360.0))

    rospy.Subscriber(odometry_topic, Odometry, on_odometry, queue_size=10)
    rospy.loginfo("%s: pose from %s and the initial pose (%.3f m, %.3f m, %.1f deg)", rospy.get_name(),
                  odometry_topic, x0, y0, theta0_deg)
    rospy.spin()
    return 0
