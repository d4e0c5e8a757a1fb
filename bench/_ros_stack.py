"""A private ROS master on a free loopback port and the processes of one benchmark, stopped together."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import tempfile
import time
import xmlrpc.client
from pathlib import Path
from typing import List

from overt_attention.ros.loopback import free_port

REPO = Path(__file__).resolve().parents[1]
VENV_BIN = REPO / ".venv" / "bin"


class RosStack:
    """``with RosStack("bench-x") as stack: stack.start([...])``: the master starts on entry.

    This process's environment points at the master too, so it can ``rospy.init_node`` afterwards.
    """

    def __init__(self, name: str) -> None:
        self.log_dir = Path(tempfile.mkdtemp(prefix=f"{name}-"))
        self.uri = f"http://127.0.0.1:{free_port()}"
        self.env = dict(os.environ, ROS_MASTER_URI=self.uri, ROS_HOSTNAME="127.0.0.1",
                        ROS_HOME=str(self.log_dir), ROS_LOG_DIR=str(self.log_dir))
        generated = str(REPO / "build" / "python")
        self.env["PYTHONPATH"] = generated + (":" + self.env["PYTHONPATH"] if self.env.get("PYTHONPATH") else "")
        self.processes: List[subprocess.Popen] = []

    def __enter__(self) -> "RosStack":
        os.environ.update({k: self.env[k] for k in ("ROS_MASTER_URI", "ROS_HOSTNAME", "ROS_HOME", "ROS_LOG_DIR")})
        sys.path.insert(0, str(REPO / "build" / "python"))
        self.start(["rosmaster", "--core", "-p", self.uri.rsplit(":", 1)[1]])
        proxy = xmlrpc.client.ServerProxy(self.uri)
        deadline = time.monotonic() + 20.0
        while True:
            try:
                proxy.getSystemState("/bench")
                return self
            except OSError:
                if time.monotonic() > deadline:
                    raise RuntimeError(f"the ROS master at {self.uri} did not start") from None
                time.sleep(0.05)

    def start(self, command: List[str]) -> subprocess.Popen:
        log = open(self.log_dir / f"{len(self.processes)}.log", "w")
        process = subprocess.Popen(command, env=self.env, stdout=log, stderr=subprocess.STDOUT, cwd=str(REPO))
        self.processes.append(process)
        return process

    def __exit__(self, *exc_info) -> None:
        for process in reversed(self.processes):
            if process.poll() is None:
                process.send_signal(signal.SIGTERM)
                try:
                    process.wait(15)
                except subprocess.TimeoutExpired:
                    process.kill()
