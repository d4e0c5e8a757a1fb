"""Start-up without inputs, configuration errors, parameters, shutdown paths and roslaunch."""

from __future__ import annotations

import signal
import subprocess
import time

import pytest

from conftest import REPO, Process, TopicWatcher, child_env, head_of, overt_attention, settled, wait_until

pytestmark = pytest.mark.ros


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
        assert "no message yet on /joint_states" in node.log() or "subscribed to /joint_states" in node.log()
        assert set_mode("disabled", 0, 0, 0).mode_set_success == 1
        assert node.popen.poll() is None
    finally:
        code = node.stop()
    assert code == 0, node.log()
    assert "head action server not connected" in node.log()


def test_bad_configuration_exits_non_zero_naming_file_line_and_key(tmp_path):
    config = tmp_path / "bad.ini"
    config.write_text((REPO / "config" / "overtAttentionConfiguration.ini").read_text().replace(
        "camera                    FrontCamera", "camera                    FishEye"))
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
