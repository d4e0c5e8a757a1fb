"""The package in a catkin workspace, built by Debian's catkin and run with Debian's python3, no venv.

A temporary workspace links this repository and the vendored control_msgs into ``src/``,
``catkin_make`` builds the messages, the service and the action, and everything afterwards runs
from ``source devel/setup.bash`` with ``PATH=/usr/bin:/bin`` (no venv, no pyenv shim). The pip
packages rosdep lacks (numpy, OpenCV) come from ``build/system-pydeps``, as ``pip3 install --user``
provides them on ROS Noetic.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import tempfile
import time
from pathlib import Path

import pytest

from conftest import BUILD, REPO, wait_until
from test_messages import EXPECTED_MD5

pytestmark = pytest.mark.ros

LAUNCH_FILES = sorted(p.name for p in (REPO / "launch").glob("*.launch"))


def _clean_env() -> dict:
    """What a user of a Noetic workspace has: the system's python3 only, the test's loopback master."""
    keep = ("ROS_MASTER_URI", "ROS_HOSTNAME", "ROS_HOME", "ROS_LOG_DIR", "HOME", "LANG")
    env = {k: os.environ[k] for k in keep if k in os.environ}
    env["PATH"] = "/usr/bin:/bin"
    env["PYTHONUNBUFFERED"] = "1"
    return env


class Workspace:
    def __init__(self, root: Path) -> None:
        self.root = root

    def command(self, script: str) -> list:
        return ["bash", "-c", f"source {self.root}/devel/setup.bash && "
                f"export PYTHONPATH=\"$PYTHONPATH:{BUILD / 'system-pydeps'}\" && {script}"]

    def run(self, script: str, timeout_s: float = 60.0) -> subprocess.CompletedProcess:
        return subprocess.run(self.command(script), env=_clean_env(), capture_output=True, text=True,
                              timeout=timeout_s, cwd=str(self.root))


@pytest.fixture(scope="module")
def workspace():
    root = Path(tempfile.mkdtemp(prefix="overt-attention-catkin-"))
    (root / "src").mkdir()
    (root / "src" / "overt_attention").symlink_to(REPO)
    (root / "src" / "control_msgs").symlink_to(REPO / "third_party" / "control_msgs")
    start = time.monotonic()
    build = subprocess.run(["catkin_make", "-DPYTHON_EXECUTABLE=/usr/bin/python3"], cwd=str(root), env=_clean_env(),
                           capture_output=True, text=True, timeout=600)
    elapsed = time.monotonic() - start
    print(f"catkin_make: {elapsed:.1f} s")
    assert build.returncode == 0, build.stdout[-4000:] + build.stderr[-4000:]
    yield Workspace(root)
    shutil.rmtree(root, ignore_errors=True)


def test_catkin_make_generates_the_messages_the_service_and_the_action(workspace):
    site = workspace.root / "devel" / "lib" / "python3" / "dist-packages"
    for path in ("overt_attention/msg/_Status.py", "overt_attention/msg/_face_detection_msg_file.py",
                 "overt_attention/srv/_setMode.py", "control_msgs/msg/_FollowJointTrajectoryAction.py"):
        assert (site / path).is_file(), path
    probe = workspace.run(
        "python3 -c 'import sys, genpy.message as g, overt_attention.ros.messages as m; "
        "print(sys.executable); print(m.Status.__module__, sys.modules[\"overt_attention.msg\"].__file__); "
        + "; ".join(f"print(\"{name}\", (g.get_message_class(\"{name}\") or g.get_service_class(\"{name}\"))._md5sum)"
                    for name in EXPECTED_MD5) + "'")
    assert probe.returncode == 0, probe.stderr
    lines = probe.stdout.splitlines()
    assert lines[0] == "/usr/bin/python3"
    assert str(site) in lines[1], "the node's message types must be catkin's, not the repository's build/"
    assert dict(line.split() for line in lines[2:]) == EXPECTED_MD5


def test_rosrun_starts_the_node_and_it_answers_the_service(workspace, ros_master):
    node = subprocess.Popen(workspace.command("exec rosrun overt_attention overtAttention"), env=_clean_env(),
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, start_new_session=True)
    try:
        wait_until(lambda: "set_mode" in workspace.run("rosservice list", 20).stdout, 40.0,
                   "the node from rosrun did not advertise /overtAttention/set_mode")
        assert os.path.realpath(f"/proc/{node.pid}/exe").startswith("/usr/bin/python3")
        answer = workspace.run("rosservice call /overtAttention/set_mode scanning 0 0 0")
        assert answer.returncode == 0, answer.stderr
        assert "mode_set_success: 1" in answer.stdout
        refused = workspace.run("rosservice call /overtAttention/set_mode dancing 0 0 0")
        assert "mode_set_success: 0" in refused.stdout
        status = workspace.run("rostopic echo -n 1 /overtAttention/mode")
        assert 'state: "scanning"' in status.stdout, status.stdout + status.stderr
    finally:
        node.send_signal(2)
        try:
            output, _ = node.communicate(timeout=20)
        except subprocess.TimeoutExpired:
            os.killpg(node.pid, 9)
            output, _ = node.communicate()
    assert "initialisation complete" in output, output[-3000:]


@pytest.mark.parametrize("launch_file", [f for f in LAUNCH_FILES if f != "overtAttentionLaunchRobot.launch"])
def test_every_launch_file_finds_its_nodes_in_the_workspace(workspace, launch_file):
    nodes = workspace.run(f"roslaunch --nodes overt_attention {launch_file}")
    assert nodes.returncode == 0, nodes.stdout + nodes.stderr
    names = nodes.stdout.split()
    assert names, launch_file
    for name in names:
        args = workspace.run(f"roslaunch --args {name} overt_attention {launch_file}")
        assert args.returncode == 0, args.stdout + args.stderr
        executable = Path(args.stdout.split()[0])
        # catkin_install_python's relay in the devel space, which runs the script in scripts/
        assert executable.parent == workspace.root / "devel" / "lib" / "overt_attention", args.stdout
        assert os.access(executable, os.X_OK)
        assert (REPO / "scripts" / executable.name).is_file()


def test_the_robot_launch_names_the_missing_pepper_driver(workspace):
    result = workspace.run("roslaunch --nodes overt_attention overtAttentionLaunchRobot.launch")
    assert result.returncode != 0
    assert "naoqi_driver" in result.stdout + result.stderr
