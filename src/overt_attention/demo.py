"""``make demo``: a master, a robot and the node, driven through the service like a behaviour controller.

The robot is the stand-in (head action server, joints, base, pose). The demo cycles the modes
through ``/overtAttention/set_mode``, prints the status stream and what the head did, and stops
everything cleanly. A mode the node refuses is reported as unavailable and skipped.
"""

from __future__ import annotations

import math
import os
import signal
import socket
import subprocess
import sys
import tempfile
import threading
import time
import xmlrpc.client
from pathlib import Path
from typing import List, Optional, Tuple

REPO = Path(__file__).resolve().parents[2]
BUILD = REPO / "build"
VENV_BIN = REPO / ".venv" / "bin"

#: The behaviour controller's script: (state, location in metres, how long to stay, what it shows).
SCRIPT: Tuple[Tuple[str, Tuple[float, float, float], float, str], ...] = (
    ("disabled", (0.0, 0.0, 0.0), 2.0, "head centred, base still"),
    ("location", (3.0, 3.0, 1.0), 3.0, "look at an exhibit front-left"),
    ("location", (2.0, -1.0, 0.5), 3.0, "look down at a table to the right"),
    ("location", (-2.0, 1.0, 1.2), 7.0, "a point behind: the base turns, then the head"),
    ("scanning", (0.0, 0.0, 0.0), 4.0, "scan the room"),
    ("seeking", (0.0, 0.0, 0.0), 4.0, "seek mutual gaze"),
    ("social", (0.0, 0.0, 0.0), 4.0, "engage visitors"),
    ("disabled", (0.0, 0.0, 0.0), 2.0, "back to rest"),
)


def say(text: str) -> None:
    print(f"[demo] {text}", flush=True)


def _free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


def _master_up(uri: str) -> bool:
    try:
        xmlrpc.client.ServerProxy(uri).getSystemState("/demo")
        return True
    except OSError:
        return False


class Stack:
    """The processes the demo starts, stopped in reverse order whatever happens."""

    def __init__(self, log_dir: Path) -> None:
        self.log_dir = log_dir
        self.processes: List[Tuple[str, subprocess.Popen]] = []

    def start(self, name: str, args: List[str], env: dict) -> subprocess.Popen:
        log = open(self.log_dir / f"{name}.log", "w")
        process = subprocess.Popen(args, stdout=log, stderr=subprocess.STDOUT, env=env, cwd=str(REPO),
                                   start_new_session=True)
        self.processes.append((name, process))
        return process

    def stop(self) -> None:
        for name, process in reversed(self.processes):
            if process.poll() is None:
                process.send_signal(signal.SIGTERM)
                try:
                    process.wait(15)
                except subprocess.TimeoutExpired:
                    os.killpg(process.pid, signal.SIGKILL)
                    process.wait(5)
            say(f"stopped {name} (exit code {process.returncode})")


def _environment(master_uri: str, log_dir: Path) -> dict:
    env = dict(os.environ)
    env.update(
        ROS_MASTER_URI=master_uri,
        ROS_HOSTNAME=env.get("ROS_HOSTNAME", "127.0.0.1"),
        ROS_HOME=str(log_dir / "ros_home"),
        ROS_LOG_DIR=str(log_dir / "ros_log"),
    )
    env["PYTHONPATH"] = str(BUILD / "python") + (":" + env["PYTHONPATH"] if env.get("PYTHONPATH") else "")
    env["PATH"] = f"{VENV_BIN}:{env.get('PATH', '')}"
    return env


def main(output_dir: str = "output") -> int:
    """Run the demo; returns 0 when the stack came up and the script ran."""
    output = (REPO / output_dir) if not Path(output_dir).is_absolute() else Path(output_dir)
    output.mkdir(parents=True, exist_ok=True)
    log_dir = Path(tempfile.mkdtemp(prefix="logs-", dir=output))
    master_uri = os.environ.get("ROS_MASTER_URI", "")
    use_running = bool(master_uri) and _master_up(master_uri)
    if not use_running:
        master_uri = f"http://127.0.0.1:{_free_port()}"
    env = _environment(master_uri, log_dir)
    os.environ.update({k: env[k] for k in ("ROS_MASTER_URI", "ROS_HOSTNAME", "ROS_HOME", "ROS_LOG_DIR")})
    sys.path.insert(0, str(BUILD / "python"))
    stack = Stack(log_dir)
    try:
        if use_running:
            say(f"using the running ROS master at {master_uri}")
        else:
            port = master_uri.rsplit(":", 1)[1]
            stack.start("rosmaster", ["rosmaster", "--core", "-p", port], env)
            deadline = time.monotonic() + 20
            while not _master_up(master_uri):
                if time.monotonic() > deadline:
                    say("the ROS master did not start")
                    return 1
                time.sleep(0.1)
            xmlrpc.client.ServerProxy(master_uri).setParam("/demo", "/run_id", "overt-attention-demo")
            say(f"started a ROS master at {master_uri}")
        stack.start("standin-robot", [str(VENV_BIN / "overt-attention"), "standin-robot"], env)
        stack.start("overtAttention", [str(VENV_BIN / "overt-attention"), "node"], env)
        say("started the stand-in robot and the overtAttention node")
        return _drive(output, log_dir)
    finally:
        stack.stop()
        say(f"logs of every process are in {log_dir}")


def _drive(output: Path, log_dir: Path) -> int:
    import rospy
    from geometry_msgs.msg import Pose2D
    from sensor_msgs.msg import JointState

    from overt_attention.ros.messages import Status, setMode

    rospy.init_node("demo_behaviour_controller", disable_signals=True)
    state = {"joints": None, "pose": None, "status": None}
    lock = threading.Lock()

    def keep(key):
        def callback(msg):
            with lock:
                state[key] = msg
        return callback

    rospy.Subscriber("/joint_states", JointState, keep("joints"), queue_size=1)
    rospy.Subscriber("/robotLocalization/pose", Pose2D, keep("pose"), queue_size=1)
    rospy.Subscriber("/overtAttention/mode", Status, keep("status"), queue_size=10)
    try:
        rospy.wait_for_service("/overtAttention/set_mode", timeout=30)
    except rospy.ROSException:
        say(f"the node did not come up; see {log_dir / 'overtAttention.log'}")
        return 1
    set_mode = rospy.ServiceProxy("/overtAttention/set_mode", setMode)
    say("the node is up; driving the modes through /overtAttention/set_mode")
    for mode, location, duration_s, what in SCRIPT:
        started = time.monotonic()
        answer = set_mode(mode, *location).mode_set_success
        elapsed_ms = (time.monotonic() - started) * 1000.0
        where = f" ({location[0]:g}, {location[1]:g}, {location[2]:g}) m" if mode == "location" else ""
        if answer != 1:
            say(f"set_mode {mode}{where}: refused (mode_set_success 0 in {elapsed_ms:.0f} ms): not available yet, skipped")
            continue
        say(f"set_mode {mode}{where}: accepted in {elapsed_ms:.0f} ms: {what}")
        last_line = ""
        end = time.monotonic() + duration_s
        while time.monotonic() < end:
            time.sleep(0.5)
            with lock:
                joints, pose, status = state["joints"], state["pose"], state["status"]
            line = _status_line(joints, pose, status)
            if line != last_line:
                say("  " + line)
                last_line = line
    say("done")
    return 0


def _status_line(joints, pose, status) -> str:
    parts = []
    if status is not None:
        parts.append(f"status ({status.state}, {status.value})")
    if joints is not None:
        names = list(joints.name)
        pitch = joints.position[names.index("HeadPitch")]
        yaw = joints.position[names.index("HeadYaw")]
        parts.append(f"head yaw {math.degrees(yaw):6.1f} deg pitch {math.degrees(pitch):6.1f} deg")
    if pose is not None:
        parts.append(f"base heading {pose.theta % 360.0:6.1f} deg")
    return ", ".join(parts) if parts else "no data yet"


if __name__ == "__main__":
    sys.exit(main())
