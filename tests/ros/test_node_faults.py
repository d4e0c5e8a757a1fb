"""One test per fault the node must survive (guarantees 5 and 7), each against real processes.

The head action server absent at start-up and then appearing is tested in
``test_head_goal_kept.py`` (the kept goal is sent on its arrival).
"""

from __future__ import annotations

import re
import signal
import subprocess
import sys
import threading
import time
import xmlrpc.client

import pytest

from overt_attention.settings.config import DEFAULT_CONFIG_PATH, load_config

from conftest import (
    REPO, VENV_BIN, Process, TopicWatcher, child_env, free_port, overt_attention, start_master, wait_until,
)

pytestmark = pytest.mark.ros

TOPICS = load_config(DEFAULT_CONFIG_PATH).topics
SERVER_SCRIPT = str(REPO / "tests" / "ros" / "faulty_head_server.py")


def faulty_server(name: str, *args: str, **env: str) -> Process:
    return Process(name, [str(VENV_BIN / "python"), SERVER_SCRIPT, TOPICS.head, *args], **env)


def goal_lines(server: Process):
    return [(float(m.group(1)), m.group(2)) for m in re.finditer(r"^goal (\S+) (\w+)$", server.log(), re.M)]


class Inputs:
    """Joint states and the pose from the test process at 20 Hz, until closed."""

    def __init__(self, rospy) -> None:
        from geometry_msgs.msg import Pose2D
        from sensor_msgs.msg import JointState

        self._joints = rospy.Publisher(TOPICS.joint_states, JointState, queue_size=10)
        self._pose = rospy.Publisher(TOPICS.robot_pose, Pose2D, queue_size=10)
        self._messages = (JointState(name=["HeadPitch", "HeadYaw"], position=[-0.2, 0.0], velocity=[0.0, 0.0]),
                          Pose2D(0.0, 0.0, 0.0))
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)
        self._thread.start()

    def _run(self) -> None:
        while not self._stop.wait(0.05):
            self._joints.publish(self._messages[0])
            self._pose.publish(self._messages[1])

    def close(self) -> None:
        self._stop.set()
        self._thread.join(2)
        self._joints.unregister()
        self._pose.unregister()


def set_mode_proxy(rospy):
    from overt_attention.ros.messages import setMode

    rospy.wait_for_service("/overtAttention/set_mode", timeout=30)
    return rospy.ServiceProxy("/overtAttention/set_mode", setMode)


def test_rejected_and_aborted_goals_are_retried_with_a_growing_delay(ros_client):
    server = faulty_server("server-reject", "--reject", "2", "--abort", "1")
    node = Process("node-reject", overt_attention("node"))
    inputs = Inputs(ros_client)
    try:
        wait_until(lambda: "server up" in server.log(), 20, "the server did not start")
        assert set_mode_proxy(ros_client)("location", 3.0, 1.0, 1.2).mode_set_success == 1
        wait_until(lambda: len(goal_lines(server)) >= 4, 30, "the node did not retry\n" + node.log())
        (t1, a), (t2, b), (t3, c), (t4, d) = goal_lines(server)[:4]
        assert (a, b, c, d) == ("rejected", "rejected", "aborted", "succeeded")
        gaps = (t2 - t1, t3 - t2, t4 - t3)
        print(f"\nretry gaps {gaps}")
        assert gaps[0] >= 0.2 and gaps[1] >= 0.45 and gaps[2] >= 0.9, gaps  # 0.25, 0.5, 1 s nominal
        assert "head goal rejected" in node.log() and "head goal aborted" in node.log()
    finally:
        inputs.close()
        code = node.stop()
        server.stop()
    assert code == 0, node.log()


def test_a_server_dying_mid_goal_is_noticed_and_the_goal_re_planned_for_its_successor(ros_client):
    # A hung server answers nothing, not even a cancel: the node's goal is still active when it dies
    # (a cancel answered before the kill would end the goal, and nothing would be lost).
    first = faulty_server("server-hang", "--hang", "--deaf")
    node = Process("node-dying-server", overt_attention("node"))
    inputs = Inputs(ros_client)
    second = None
    try:
        wait_until(lambda: "server up" in first.log(), 20, "the server did not start")
        assert set_mode_proxy(ros_client)("location", 3.0, -1.0, 1.2).mode_set_success == 1
        wait_until(lambda: goal_lines(first), 20, "no goal reached the first server\n" + node.log())
        print("first server before its death:", first.log())
        first.stop(signal.SIGKILL)
        wait_until(lambda: "lost" in node.log(), 10, "the node did not notice the server die\n" + node.log())
        second = faulty_server("server-successor")
        wait_until(lambda: goal_lines(second), 30, "no goal reached the new server\n" + node.log())
        assert goal_lines(second)[0][1] == "succeeded"
        assert "head goal lost" in node.log()
    finally:
        inputs.close()
        code = node.stop()
        first.stop()
        if second is not None:
            second.stop()
    assert code == 0, node.log()


def test_stale_inputs_are_not_acted_on_and_reported_stale(ros_client):
    from diagnostic_msgs.msg import DiagnosticArray

    server = faulty_server("server-stale")
    node = Process("node-stale", overt_attention("node"))
    diagnostics = TopicWatcher(ros_client, "/diagnostics", DiagnosticArray)
    inputs = Inputs(ros_client)
    try:
        assert set_mode_proxy(ros_client)("location", 3.0, 1.0, 1.2).mode_set_success == 1
        wait_until(lambda: goal_lines(server), 20, "no goal while the inputs were fresh\n" + node.log())
        inputs.close()
        time.sleep(1.5)  # beyond the 1 s age limit of the pose and joint states
        assert set_mode_proxy(ros_client)("location", 3.0, -2.0, 1.2).mode_set_success == 1
        before = len(goal_lines(server))
        time.sleep(2.0)
        assert len(goal_lines(server)) == before, "a goal was planned from a stale pose"
        assert "location mode is waiting for /robotLocalization/pose" in node.log()
        entries = {s.name: s for s in diagnostics.latest().status}
        pose = entries["overtAttention: input RobotPose"]
        assert pose.level == 3 and pose.message.startswith("stale"), pose
    finally:
        inputs.close()
        diagnostics.close()
        code = node.stop()
        server.stop()
    assert code == 0, node.log()


def test_a_restarted_master_makes_the_node_exit_3_for_roslaunch_to_respawn_it():
    port = free_port()
    uri = f"http://127.0.0.1:{port}"
    master = start_master("master-restart-1", port)
    node = Process("node-master-restart", overt_attention("node"), ROS_MASTER_URI=uri)
    second = None
    try:
        wait_until(lambda: "initialisation complete" in node.log(), 30, "node not up")
        time.sleep(1.5)  # the node has seen the first master's pid
        master.stop()
        time.sleep(1.0)
        second = start_master("master-restart-2", port)
        node.popen.wait(20)
    finally:
        code = node.stop()
        (second or master).stop()
        master.stop()
    assert code == 3, node.log()
    assert "the ROS master was restarted" in node.log() and "exiting with code 3" in node.log()


CLOCK_SCRIPT = """
import time, rospy
from rosgraph_msgs.msg import Clock
rospy.init_node("clock", anonymous=True)
pub = rospy.Publisher("/clock", Clock, queue_size=10)
t, start, jumped = 1000.0, time.monotonic(), False
while not rospy.is_shutdown():
    if not jumped and time.monotonic() - start > 4.0:
        t, jumped = 10.0, True
        print("jumped", flush=True)
    pub.publish(Clock(rospy.Time.from_sec(t)))
    t += 0.01
    time.sleep(0.01)
"""


def diagnostics_ticks(env) -> int:
    echo = subprocess.run(["rostopic", "echo", "-n", "1", "/diagnostics"], capture_output=True, text=True,
                          env=env, timeout=30)
    match = re.search(r'key: "ticks"\s+value: "(\d+)"', echo.stdout)
    assert match, echo.stdout + echo.stderr
    return int(match.group(1))


def test_clock_going_back_the_node_resumes_and_says_so():
    port = free_port()
    uri = f"http://127.0.0.1:{port}"
    master = start_master("master-clock", port)
    xmlrpc.client.ServerProxy(uri).setParam("/test", "/use_sim_time", True)
    clock = Process("clock", [sys.executable, "-c", CLOCK_SCRIPT], ROS_MASTER_URI=uri)
    node = Process("node-clock", overt_attention("node"), ROS_MASTER_URI=uri)
    env = child_env(ROS_MASTER_URI=uri)
    try:
        wait_until(lambda: "initialisation complete" in node.log(), 30, "node not up")
        wait_until(lambda: "jumped" in clock.log(), 20, "the clock did not jump")
        wait_until(lambda: "the ROS clock went back from" in node.log(), 10, "the node did not say so\n" + node.log())
        first = diagnostics_ticks(env)
        time.sleep(1.5)
        assert diagnostics_ticks(env) > first, "the loop stopped after the clock went back"
        call = subprocess.run(["rosservice", "call", "/overtAttention/set_mode", "--", "social", "0", "0", "0"],
                              capture_output=True, text=True, env=env, timeout=30)
        assert "mode_set_success: 1" in call.stdout, call.stdout + call.stderr
        assert "ROSTimeMovedBackwardsException" not in node.log()
    finally:
        code = node.stop()
        clock.stop()
        master.stop()
    assert code == 0, node.log()
