"""Generated message types: the MD5 sums the robot side expects, and a generator that reproduces them."""

import filecmp
import subprocess
import sys
from pathlib import Path

import pytest

from conftest import BUILD, REPO, child_env

pytestmark = pytest.mark.ros

EXPECTED_MD5 = {
    "overt_attention/Status": "14f48fc5467cd57e2fed677327127beb",
    "overt_attention/setMode": "6b429c994e2d4c561fbf8e50b20b7da9",
    "overt_attention/face_detection_msg_file": "a597e3b06c47c64945965f179fe34189",
    # the project's own events type: a change of its definition changes this on purpose
    "overt_attention/AttentionEvent": "015c5de28b2efc56fc6a043af1d13254",
    "overt_attention/TickTrace": "39a21d7a7cabba12b2bf1429a0a0c5af",
    "control_msgs/FollowJointTrajectoryAction": "bc4f9b743838566551c0390c65f1a248",
    "control_msgs/FollowJointTrajectoryActionGoal": "cff5c1d533bf2f82dd0138d57f4304bb",
    "control_msgs/FollowJointTrajectoryGoal": "69636787b6ecbde4d61d711979bc7ecb",
    "control_msgs/FollowJointTrajectoryResult": "493383b18409bfb604b4e26c676401d2",
    "control_msgs/FollowJointTrajectoryFeedback": "10817c60c2486ef6b33e97dcd87f4474",
    "control_msgs/JointTolerance": "f544fe9c16cf04547e135dd6063ff5be",
}


@pytest.mark.parametrize("type_name", sorted(EXPECTED_MD5))
def test_md5_matches_the_robot_side(type_name):
    import importlib

    import overt_attention.ros.messages  # noqa: F401  (puts the generated classes on the path)

    package, name = type_name.split("/")
    module = importlib.import_module(f"{package}.{'srv' if name == 'setMode' else 'msg'}")
    assert getattr(module, name)._md5sum == EXPECTED_MD5[type_name]


def test_action_expands_into_seven_messages():
    names = sorted(p.stem for p in (BUILD / "defs" / "control_msgs" / "msg").glob("FollowJointTrajectory*.msg"))
    assert names == sorted(
        f"FollowJointTrajectory{suffix}"
        for suffix in ("Action", "ActionGoal", "ActionResult", "ActionFeedback", "Goal", "Result", "Feedback")
    )


def test_regeneration_reproduces_the_build(tmp_path):
    result = subprocess.run(
        [sys.executable, "-m", "overt_attention.ros.msggen", "--repo", str(REPO), "--out", str(tmp_path / "build")],
        capture_output=True, text=True, timeout=120,
    )
    assert result.returncode == 0, result.stderr
    for package in ("overt_attention/msg", "overt_attention/srv", "control_msgs/msg"):
        fresh, built = tmp_path / "build" / "python" / package, BUILD / "python" / package
        comparison = filecmp.dircmp(fresh, built)
        assert comparison.left_only == [] and comparison.right_only == [] and comparison.diff_files == [], package
    again = subprocess.run(
        [sys.executable, "-m", "overt_attention.ros.msggen", "--repo", str(REPO), "--out", str(tmp_path / "build")],
        capture_output=True, text=True, timeout=120,
    )
    assert "up to date" in again.stdout


def test_rosmsg_and_rossrv_show_find_the_definitions():
    env = child_env()
    shown = subprocess.run(["rosmsg", "show", "overt_attention/Status"], capture_output=True, text=True, env=env, timeout=60)
    assert shown.returncode == 0, shown.stderr
    assert "string state" in shown.stdout and "int64 value" in shown.stdout
    service = subprocess.run(["rossrv", "show", "overt_attention/setMode"], capture_output=True, text=True, env=env, timeout=60)
    assert "float64 location_x" in service.stdout and "uint8 mode_set_success" in service.stdout
    goal = subprocess.run(["rosmsg", "show", "control_msgs/FollowJointTrajectoryActionGoal"],
                          capture_output=True, text=True, env=env, timeout=60)
    assert "actionlib_msgs/GoalID goal_id" in goal.stdout and "trajectory_msgs/JointTrajectory trajectory" in goal.stdout


def test_setup_bash_gives_the_cli_the_package(tmp_path):
    script = f"source {BUILD / 'setup.bash'} && python3 -c 'import overt_attention.msg as m; print(m.Status._md5sum)' && python3 -c 'import rospkg; print(rospkg.RosPack().get_path(\"overt_attention\"))'"
    result = subprocess.run(["bash", "-c", script], capture_output=True, text=True, timeout=60,
                            env={"PATH": "/usr/bin:/bin", "HOME": str(tmp_path), "ROS_HOME": str(tmp_path)})
    assert result.returncode == 0, result.stderr
    lines = result.stdout.split()
    assert lines[0] == EXPECTED_MD5["overt_attention/Status"]
    assert Path(lines[1]).resolve() == REPO.resolve()


def test_a_tick_trace_goes_through_its_message_unchanged():
    from overt_attention.runtime.offline import TracedTick
    from overt_attention.ros.tick_trace import message_checksum, trace_from_msg, trace_to_msg

    tick = TracedTick(12.345678901234, 3, "location", (3.0, -1.0, 1.2), True,
                      {"JointStates": 12.3, "FaceDetection": 12.31, "RobotPose": 12.29},
                      {"JointStates": 12.2999999}, {"FaceDetection": 4_000_000_000, "RobotPose": 7})
    msg = trace_to_msg(tick)
    again = type(msg)()
    import io
    buffer = io.BytesIO()
    msg.serialize(buffer)
    again.deserialize(buffer.getvalue())
    assert trace_from_msg(again) == tick
    assert message_checksum(again) == message_checksum(msg) != 0
