"""The node and the stand-in robot over a real master, driven through the service and the real CLI."""

from __future__ import annotations

import math
import subprocess
import time

import numpy as np
import pytest

from overt_attention.settings.config import DEFAULT_CONFIG_PATH, load_config
from overt_attention.perception.geometry import CAMERAS, axis_miss_angle_rad, world_to_base
from overt_attention.types import HeadPose, RobotPose

from conftest import Process, TopicWatcher, child_env, head_of, overt_attention, settled, wait_until

pytestmark = pytest.mark.ros

CAMERA = CAMERAS[load_config(DEFAULT_CONFIG_PATH).camera]


@pytest.fixture(scope="module")
def system(ros_client):
    """The stand-in robot and the node, running for the whole module."""
    import rospy
    from geometry_msgs.msg import Pose2D
    from sensor_msgs.msg import JointState

    from overt_attention.ros.messages import Status, setMode

    robot = Process("standin-robot", overt_attention("standin-robot"))
    node = Process("node", overt_attention("node"))
    joints = TopicWatcher(rospy, "/joint_states", JointState)
    poses = TopicWatcher(rospy, "/robotLocalization/pose", Pose2D)
    status = TopicWatcher(rospy, "/overtAttention/mode", Status)
    rospy.wait_for_service("/overtAttention/set_mode", timeout=30)
    set_mode = rospy.ServiceProxy("/overtAttention/set_mode", setMode, persistent=True)
    wait_until(lambda: joints.latest() is not None and poses.latest() is not None, 20, "no joints or pose")
    wait_until(lambda: "head action server connected" in node.log() or status.latest() is not None, 20, "node not up")

    class System:
        pass

    s = System()
    s.robot, s.node, s.joints, s.poses, s.status, s.set_mode = robot, node, joints, poses, status, set_mode
    yield s
    set_mode.close()
    for watcher in (joints, poses, status):
        watcher.close()
    node_code = node.stop()
    robot.stop()
    assert node_code == 0, node.log()


def current_pose(system) -> RobotPose:
    msg = system.poses.latest()
    return RobotPose(0.0, msg.x, msg.y, math.radians(msg.theta))


def wait_settled(system, timeout_s: float = 12.0) -> None:
    def still() -> bool:
        recent = system.poses.since(time.monotonic() - 0.4)
        base_still = len(recent) >= 4 and max(abs(m.theta - recent[-1].theta) for m in recent) < 0.01
        return base_still and settled(system.joints)

    wait_until(still, timeout_s, "the head and base did not come to rest")


def miss_deg(system, target) -> float:
    pitch, yaw = head_of(system.joints.latest())
    point = world_to_base(np.array(target, dtype=float), current_pose(system))
    return math.degrees(axis_miss_angle_rad(HeadPose(pitch, yaw), CAMERA, point))


def test_service_and_status_types(system):
    import rostopic
    import rosservice

    assert rosservice.get_service_type("/overtAttention/set_mode") == "overt_attention/setMode"
    assert rostopic.get_topic_type("/overtAttention/mode")[0] == "overt_attention/Status"
    from overt_attention.ros.messages import Status, setMode

    assert setMode._md5sum == "6b429c994e2d4c561fbf8e50b20b7da9"
    assert Status._md5sum == "14f48fc5467cd57e2fed677327127beb"


def test_real_cli_location_then_status(system):
    call = subprocess.run(
        ["rosservice", "call", "/overtAttention/set_mode", "--", "location", "3", "3", "1"],
        capture_output=True, text=True, env=child_env(), timeout=30,
    )
    assert call.returncode == 0, call.stderr
    assert "mode_set_success: 1" in call.stdout
    echo = subprocess.run(
        ["rostopic", "echo", "-n", "1", "/overtAttention/mode"],
        capture_output=True, text=True, env=child_env(), timeout=30,
    )
    assert 'state: "location"' in echo.stdout and "value: -1" in echo.stdout, echo.stdout + echo.stderr
    time.sleep(0.3)
    wait_settled(system)
    assert miss_deg(system, (3, 3, 1)) < 0.5


TARGETS = {
    "front": (3.0, 0.2, 1.2),
    "high": (1.5, -0.2, 2.0),
    "low": (2.0, 0.3, 0.4),
    "side": (0.6, 1.5, 1.0),       # yaw ~68 deg: beyond the 50 deg threshold, the base turns
    "behind": (-2.0, 1.0, 1.0),     # behind: the base turns
    "behind right": (-1.0, -2.0, 1.3),
}


@pytest.mark.parametrize("name", list(TARGETS))
def test_location_puts_the_target_on_the_camera_axis(system, name):
    target = TARGETS[name]
    heading_before = current_pose(system).theta_rad
    response = system.set_mode(state="location", location_x=target[0], location_y=target[1], location_z=target[2])
    assert response.mode_set_success == 1
    time.sleep(0.3)
    wait_settled(system)
    assert miss_deg(system, target) < 0.5
    pitch, yaw = head_of(system.joints.latest())
    assert abs(math.degrees(yaw)) <= 50.0 + 1e-6  # the head ends inside the realignment threshold
    if name in ("side", "behind", "behind right"):
        turned = abs(math.remainder(current_pose(system).theta_rad - heading_before, 2 * math.pi))
        assert turned > math.radians(10), "the base should have turned"


def test_unknown_state_answers_zero_and_keeps_the_mode(system):
    assert system.set_mode(state="location", location_x=3, location_y=0, location_z=1.2).mode_set_success == 1
    for bad in ("scan", "Social", "", "foo"):
        assert system.set_mode(state=bad).mode_set_success == 0
    assert system.set_mode(state="location", location_x=float("nan"), location_y=0, location_z=0).mode_set_success == 0
    start = time.monotonic()
    wait_until(lambda: len(system.status.since(start)) >= 3, 2.0, "no status")
    assert all(m.state == "location" for m in system.status.since(start))
    assert "expected one of: disabled, location" in system.node.log()


def test_seek_is_an_alias_of_seeking(system):
    for state in ("seek", "seeking"):
        assert system.set_mode(state="disabled").mode_set_success == 1
        requested = time.monotonic()
        assert system.set_mode(state=state).mode_set_success == 1
        wait_until(lambda: any(m.state == "seeking" for m in system.status.since(requested)), 2.0,
                   f"{state!r} did not start seeking")
    assert system.set_mode(state="disabled").mode_set_success == 1


def test_disabled_centres_the_head_and_stays_still(system, ros_client):
    from overt_attention.ros.messages import FollowJointTrajectoryAction  # noqa: F401  (types generated)
    from control_msgs.msg import FollowJointTrajectoryActionGoal

    assert system.set_mode(state="location", location_x=2, location_y=1.5, location_z=1.4).mode_set_success == 1
    wait_settled(system)
    goals = TopicWatcher(ros_client, "/pepper_dcm/Head_controller/follow_joint_trajectory/goal",
                         FollowJointTrajectoryActionGoal)
    time.sleep(0.3)
    try:
        requested = time.monotonic()
        assert system.set_mode(state="disabled").mode_set_success == 1
        time.sleep(0.3)
        wait_settled(system)
        pitch, yaw = head_of(system.joints.latest())
        assert (pitch, yaw) == (pytest.approx(-0.2, abs=1e-3), pytest.approx(0.0, abs=1e-3))
        start = time.monotonic()
        time.sleep(1.5)
        window = [head_of(m) for m in system.joints.since(start)]
        assert len(window) > 50
        assert max(abs(p - pitch) + abs(y - yaw) for p, y in window) < 1e-6
        assert len(goals.since(requested)) == 1, "disabled sends exactly one centring goal"
        centring = goals.since(requested)[0]
        planned_s, sent_s = centring.goal.trajectory.header.stamp.to_sec(), centring.header.stamp.to_sec()
        assert planned_s > 0.0, "a goal starts when it was planned (headGoalStart planned)"
        assert 0.0 <= sent_s - planned_s <= 0.1
        assert goals.since(start) == []
        states = {(m.state, m.value) for m in system.status.since(start)}
        assert states == {("disabled", 0)}
    finally:
        goals.close()


def test_status_is_published_at_the_configured_rate(system):
    start = time.monotonic()
    time.sleep(2.0)
    count = len(system.status.since(start))
    assert 17 <= count <= 23, count  # 10 Hz


def test_disabled_mode_costs_almost_no_cpu(system):
    assert system.set_mode(state="disabled").mode_set_success == 1
    wait_settled(system)

    def cpu_s() -> float:
        fields = open(f"/proc/{system.node.pid}/stat").read().rsplit(")", 1)[1].split()
        return (int(fields[11]) + int(fields[12])) / 100.0  # utime + stime in clock ticks

    before, start = cpu_s(), time.monotonic()
    time.sleep(3.0)
    share = (cpu_s() - before) / (time.monotonic() - start)
    assert share < 0.10, f"the idle node used {share:.1%} of a core"
