"""Start-up without inputs, configuration errors, parameters, shutdown paths and roslaunch."""

from __future__ import annotations

import signal
import subprocess
import time

import pytest

from conftest import REPO, Process, TopicWatcher, child_env, head_of, overt_attention, settled, wait_until

pytestmark = pytest.mark.ros


def shipped_config_with(key: str, value: str) -> str:
    """The shipped configuration text with one key's value replaced."""
    lines = (REPO / "config" / "overtAttentionConfiguration.ini").read_text().splitlines()
    replaced = [f"{key} {value}" if line.split()[:1] == [key] else line for line in lines]
    assert replaced != lines, f"{key} not in the shipped configuration"
    return "\n".join(replaced) + "\n"


@pytest.fixture(autouse=True)
def clear_private_parameters(ros_client):
    """Private parameters given as ``_key:=value`` stay on the parameter server after the node exits."""
    yield
    if ros_client.has_param("/overtAttention"):
        ros_client.delete_param("/overtAttention")


def service_proxy(rospy):
    from overt_attention.ros.messages import setMode

    rospy.wait_for_service("/overtAttention/set_mode", timeout=30)
    return rospy.ServiceProxy("/overtAttention/set_mode", setMode)


def test_node_alone_serves_at_once_and_says_what_it_waits_for(ros_client):
    node = Process("node-alone", overt_attention("node"))
    try:
        set_mode = service_proxy(ros_client)
        assert set_mode("location", 3.0, 3.0, 1.0).mode_set_success == 1
        wait_until(lambda: "location mode is waiting for /robotLocalization/pose" in node.log(), 10,
                   "no waiting message for the pose")
        from diagnostic_msgs.msg import DiagnosticArray

        diagnostics = TopicWatcher(ros_client, "/diagnostics", DiagnosticArray)
        try:
            wait_until(lambda: diagnostics.latest() is not None, 5, "no /diagnostics")
            entries = {status.name: status for status in diagnostics.latest().status}
        finally:
            diagnostics.close()
        joints = entries["overtAttention: input JointStates"]
        assert (joints.level, joints.message) == (1, "no message yet")
        assert dict((v.key, v.value) for v in joints.values)["topic"] == "/joint_states"
        loop = entries["overtAttention: control loop"]
        assert loop.level == 0 and loop.message == "running"
        assert dict((v.key, v.value) for v in loop.values)["mode"] == "location"
        assert entries["overtAttention: head action server"].message.startswith("NOT connected")
        assert set_mode("disabled", 0, 0, 0).mode_set_success == 1
        assert node.popen.poll() is None
    finally:
        code = node.stop()
    assert code == 0, node.log()
    assert "head action server not connected" in node.log()


def test_bad_configuration_exits_non_zero_naming_file_line_and_key(tmp_path):
    config = tmp_path / "bad.ini"
    config.write_text(shipped_config_with("camera", "FishEye"))
    result = subprocess.run(overt_attention("node", "--config", str(config)), capture_output=True, text=True,
                            env=child_env(), timeout=60)
    assert result.returncode == 1
    line = next(i for i, text in enumerate(config.read_text().splitlines(), 1) if text.startswith("camera"))
    assert f"{config}:{line}: key 'camera': 'FishEye' is not one of: FrontCamera, RealSenseCamera, StereoCamera" in result.stderr


def test_check_config_validates_without_ros(tmp_path):
    good = subprocess.run(overt_attention("check-config", str(REPO / "config" / "overtAttentionConfiguration.ini")),
                          capture_output=True, text=True, timeout=60)
    assert good.returncode == 0 and good.stdout.rstrip().endswith(": OK")
    bad = tmp_path / "bad.ini"
    bad.write_text("camera FrontCamera\nfoo bar\n")
    result = subprocess.run(overt_attention("check-config", str(bad)), capture_output=True, text=True, timeout=60)
    assert result.returncode == 1
    assert f"{bad}:2: unknown key 'foo'" in result.stderr and "3 problem(s)" in result.stderr


def test_private_parameter_overrides_a_key(ros_client):
    node = Process("node-param", overt_attention("node", "__name:=overtAttention", "_camera:=RealSenseCamera"))
    try:
        service_proxy(ros_client)
        wait_until(lambda: "subscribed to /camera/color/image_raw" in node.log(), 10, "camera override not applied")
    finally:
        assert node.stop() == 0, node.log()


@pytest.fixture()
def robot(ros_client):
    from sensor_msgs.msg import JointState

    process = Process("standin-robot-lifecycle", overt_attention("standin-robot"))
    joints = TopicWatcher(ros_client, "/joint_states", JointState)
    wait_until(lambda: joints.latest() is not None, 20, "no joint states")
    yield joints
    joints.close()
    process.stop()


@pytest.mark.parametrize("how", ["SIGINT", "SIGTERM", "rosnode kill"])
def test_shutdown_centres_the_head_and_exits_zero(ros_client, robot, how):
    node = Process(f"node-{how.replace(' ', '-')}", overt_attention("node"))
    set_mode = service_proxy(ros_client)
    wait_until(lambda: "follow_joint_trajectory connected" in node.log(), 15, "node not connected to the head")
    assert set_mode("location", 2.0, 2.0, 1.6).mode_set_success == 1
    time.sleep(0.3)
    wait_until(lambda: settled(robot), 10, "head did not settle at the location")
    pitch, yaw = head_of(robot.latest())
    assert abs(yaw) > 0.3  # looking away from centre before the shutdown
    if how == "rosnode kill":
        subprocess.run(["rosnode", "kill", "/overtAttention"], capture_output=True, env=child_env(), timeout=30)
        node.popen.wait(20)
        code = node.stop()
    else:
        code = node.stop(getattr(signal, how))
    assert code == 0, node.log()
    time.sleep(0.3)
    wait_until(lambda: settled(robot), 10, "head did not settle after shutdown")
    pitch, yaw = head_of(robot.latest())
    assert (pitch, yaw) == (pytest.approx(-0.2, abs=0.01), pytest.approx(0.0, abs=0.01))
    assert "shutting down: centring the head and stopping the base" in node.log()


def test_roslaunch_starts_the_node(ros_client):
    launch = Process("roslaunch", ["roslaunch", "--no-summary", "overt_attention", "overtAttention.launch"])
    try:
        set_mode = service_proxy(ros_client)
        assert set_mode("disabled", 0, 0, 0).mode_set_success == 1
        import rosnode

        assert "/overtAttention" in rosnode.get_node_names()
    finally:
        code = launch.stop(signal.SIGINT)
    assert code == 0, launch.log()


def test_config_parameter_selects_the_file(ros_client, tmp_path):
    config = tmp_path / "other.ini"
    config.write_text(shipped_config_with("statusRate", "20"))
    node = Process("node-config-param", overt_attention("node", f"_config:={config}"))
    try:
        service_proxy(ros_client)
        wait_until(lambda: f"configuration file: {config}" in node.log(), 10, "~config not used")
        assert "publishing /overtAttention/mode at 20 Hz" in node.log()
    finally:
        assert node.stop() == 0, node.log()


def test_location_from_a_robot_pose_away_from_the_origin(ros_client):
    import math

    import numpy as np
    from geometry_msgs.msg import Pose2D
    from sensor_msgs.msg import JointState

    from overt_attention.settings.config import DEFAULT_CONFIG_PATH, load_config
    from overt_attention.perception.geometry import CAMERAS, axis_miss_angle_rad, world_to_base
    from overt_attention.types import HeadPose, RobotPose

    robot = Process("standin-robot-offset", overt_attention("standin-robot", "--x", "2.0", "--y", "6.6",
                                                            "--theta-deg", "60"))
    node = Process("node-offset", overt_attention("node"))
    joints = TopicWatcher(ros_client, "/joint_states", JointState)
    poses = TopicWatcher(ros_client, "/robotLocalization/pose", Pose2D)
    camera = CAMERAS[load_config(DEFAULT_CONFIG_PATH).camera]
    try:
        set_mode = service_proxy(ros_client)
        wait_until(lambda: poses.latest() is not None and joints.latest() is not None, 20, "no pose")
        wait_until(lambda: "follow_joint_trajectory connected" in node.log(), 15, "node not connected")
        for target in ((2.0, 7.8, 0.82), (4.0, 8.0, 1.5), (0.5, 6.0, 1.0)):
            assert set_mode("location", *target).mode_set_success == 1
            time.sleep(0.3)
            wait_until(lambda: settled(joints) and settled_pose(poses), 15, f"no rest at {target}")
            pose_msg = poses.latest()
            pose = RobotPose(0.0, pose_msg.x, pose_msg.y, math.radians(pose_msg.theta))
            pitch, yaw = head_of(joints.latest())
            point = world_to_base(np.array(target), pose)
            assert math.degrees(axis_miss_angle_rad(HeadPose(pitch, yaw), camera, point)) < 0.5, target
    finally:
        joints.close()
        poses.close()
        assert node.stop() == 0, node.log()
        robot.stop()


def settled_pose(poses) -> bool:
    recent = poses.since(time.monotonic() - 0.4)
    return len(recent) >= 4 and max(abs(m.theta - recent[-1].theta) for m in recent) < 0.01
