"""The overtAttentionDriver node: /robotLocalization/pose from odometry and the initial pose."""

from __future__ import annotations

import math
import time

import pytest

from conftest import REPO, Process, TopicWatcher, wait_until

pytestmark = pytest.mark.ros


def test_pose_follows_odometry_from_the_initial_pose(ros_client):
    from geometry_msgs.msg import Pose2D
    from nav_msgs.msg import Odometry

    watcher = TopicWatcher(ros_client, "/robotLocalization/pose", Pose2D)
    odometry = ros_client.Publisher("/naoqi_driver/odom", Odometry, queue_size=10)
    driver = Process("pose-driver", [str(REPO / "scripts" / "overtAttentionDriver"), "1.5", "-2.0", "90"])
    try:
        wait_until(lambda: odometry.get_num_connections() > 0, 20.0, "the driver subscribes to the odometry")

        def send(x, y, yaw):
            msg = Odometry()
            msg.pose.pose.position.x, msg.pose.pose.position.y = x, y
            msg.pose.pose.orientation.z, msg.pose.pose.orientation.w = math.sin(yaw / 2), math.cos(yaw / 2)
            odometry.publish(msg)

        def first_pose() -> bool:
            send(10.0, 10.0, math.radians(30))  # the odometry's own origin is arbitrary
            return watcher.latest() is not None

        wait_until(first_pose, 10.0, "a first pose", period_s=0.1)
        start = watcher.latest()
        assert (start.x, start.y, start.theta) == pytest.approx((1.5, -2.0, 90.0), abs=1e-6)
        # 1 m forward along the robot's heading at start and a 45 deg turn left.
        send(10.0 + math.cos(math.radians(30)), 10.0 + math.sin(math.radians(30)), math.radians(75))
        wait_until(lambda: abs(watcher.latest().theta - 135.0) < 1e-3, 10.0, "the moved pose")
        moved = watcher.latest()
        assert (moved.x, moved.y) == pytest.approx((1.5, -1.0), abs=1e-6)
        time.sleep(0.1)
    finally:
        driver.stop()
        watcher.close()
        odometry.unregister()
    assert driver.popen.returncode in (0, -15), driver.log()
