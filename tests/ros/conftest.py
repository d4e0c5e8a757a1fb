"""Integration-test harness: a real ROS master on a free loopback port, nodes as real processes.

The test process itself is one rospy client node (``rospy.init_node`` works once per process), the
nodes under test run as subprocesses of the installed ``overt-attention`` command, and the real
``rosservice``/``rostopic`` tools are run as a user would run them.
"""

from __future__ import annotations

import math
import os
import sys
import tempfile
import threading
import time
import xmlrpc.client
from pathlib import Path
from typing import List

import pytest

from overt_attention.ros.loopback import free_port

REPO = Path(__file__).resolve().parents[2]
BUILD = REPO / "build"
VENV_BIN = REPO / ".venv" / "bin"
_TMP = Path(tempfile.mkdtemp(prefix="overt-attention-ros-"))


PORT = free_port()
os.environ.update(
    ROS_MASTER_URI=f"http://127.0.0.1:{PORT}",
    ROS_HOSTNAME="127.0.0.1",
    ROS_HOME=str(_TMP / "ros_home"),
    ROS_LOG_DIR=str(_TMP / "ros_log"),
)
os.environ.pop("ROS_IP", None)
sys.path.insert(0, str(BUILD / "python"))
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from processes import LoggedProcess, wait_until  # noqa: E402  (the tests folder, just put on the path)


def child_env(**extra: str) -> dict:
    """The environment of a process under test: loopback master, generated types, the venv first."""
    env = dict(os.environ)
    env["PYTHONPATH"] = str(BUILD / "python") + (":" + env["PYTHONPATH"] if env.get("PYTHONPATH") else "")
    env["ROS_PACKAGE_PATH"] = f"{REPO}:{BUILD / 'share'}"
    env["PATH"] = f"{VENV_BIN}:{env.get('PATH', '')}"
    env["PYTHONUNBUFFERED"] = "1"  # a process killed after a timeout leaves its whole log
    env.update(extra)
    return env


class Process(LoggedProcess):
    """A node under test (see :class:`processes.LoggedProcess`), with the loopback master's environment."""

    def __init__(self, name: str, args: List[str], **env: str) -> None:
        super().__init__(name, args, child_env(**env), _TMP, REPO)


def start_master(name: str, port: int) -> Process:
    """A bare rosmaster on ``port``, once it answers."""
    master = Process(name, ["rosmaster", "--core", "-p", str(port)])
    proxy = xmlrpc.client.ServerProxy(f"http://127.0.0.1:{port}")

    def up() -> bool:
        try:
            proxy.getSystemState("/test")
            return True
        except OSError:
            return False

    wait_until(up, 20.0, "the ROS master did not come up")
    return master


@pytest.fixture(scope="session")
def ros_master():
    """A bare rosmaster on a free port (with /run_id set, so roslaunch works without --wait)."""
    master = start_master("rosmaster", PORT)
    xmlrpc.client.ServerProxy(os.environ["ROS_MASTER_URI"]).setParam("/test", "/run_id", "overt-attention-tests")
    yield os.environ["ROS_MASTER_URI"]
    master.stop()


@pytest.fixture(scope="session")
def ros_client(ros_master):
    """This test process as a rospy node (one per process, signals left to pytest)."""
    import rospy

    rospy.init_node("overt_attention_tests", anonymous=True, disable_signals=True)
    return rospy


def overt_attention(*args: str) -> List[str]:
    return [str(VENV_BIN / "overt-attention"), *args]


class TopicWatcher:
    """Keeps every message of a topic with its arrival time."""

    def __init__(self, rospy, topic: str, msg_type) -> None:
        self._lock = threading.Lock()
        self.messages: List[tuple] = []
        self._time = time.monotonic
        self.subscriber = rospy.Subscriber(topic, msg_type, self._on_message, queue_size=50)

    def _on_message(self, msg) -> None:
        with self._lock:
            self.messages.append((self._time(), msg))
            if len(self.messages) > 5000:
                del self.messages[:1000]

    def latest(self):
        with self._lock:
            return self.messages[-1][1] if self.messages else None

    def since(self, start: float) -> list:
        with self._lock:
            return [m for t, m in self.messages if t >= start]

    def close(self) -> None:
        self.subscriber.unregister()


def head_of(joint_msg) -> tuple:
    names = list(joint_msg.name)
    return joint_msg.position[names.index("HeadPitch")], joint_msg.position[names.index("HeadYaw")]


def settled(watcher: TopicWatcher, window_s: float = 0.4, tolerance_rad: float = 1e-4) -> bool:
    """True when the head has not moved by more than ``tolerance_rad`` for ``window_s``."""
    recent = watcher.since(time.monotonic() - window_s)
    if len(recent) < window_s * 30:
        return False
    values = [head_of(m) for m in recent]
    return all(max(abs(a[i] - values[-1][i]) for a in values) < tolerance_rad for i in (0, 1))


def degrees(value: float) -> float:
    return math.degrees(value)
