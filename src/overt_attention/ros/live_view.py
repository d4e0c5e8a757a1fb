"""``overt-attention view``: a live view of the node's attention in the browser, with rerun.

It is a separate ROS node that only listens: the debug images (``/overtAttention/debug/*``), the
events, the mode, the head joint angles and the base pose. It logs them to a rerun server that it
starts on loopback (free ports unless given) and that serves rerun's web viewer, so a person on the
robot's machine opens one address and sees what the robot sees and decides. It adds nothing to the
node's control loop: the node renders a debug image only while someone (this view) subscribes.

``rerun-sdk`` is an optional dependency (``pip install 'overt-attention[view]'``); without it the
command says so and exits with status 2.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path
from typing import List, Optional

from .debug_topics import ATTENTION_IMAGE_TOPIC, CAMERA_IMAGE_TOPIC, EVENTS_TOPIC, SALIENCY_IMAGE_TOPIC
from ..runtime.processes import stop_process
from .loopback import free_port

NODE_NAME = "overtAttentionView"
BIND_ADDRESS = "127.0.0.1"
SERVER_START_TIMEOUT_S = 20.0
APPLICATION_ID = "overt_attention"


def viewer_url(web_port: int, ws_port: int, host: str = BIND_ADDRESS) -> str:
    """The address to open: rerun's web viewer, told where its data comes from."""
    return f"http://{host}:{web_port}/?url=ws://{host}:{ws_port}"


def _private_rerun_config() -> Path:
    """A rerun configuration folder of this process only, with rerun's usage analytics off."""
    folder = Path(tempfile.mkdtemp(prefix="overt-attention-rerun-"))
    (folder / "rerun").mkdir()
    (folder / "rerun" / "analytics.json").write_text(json.dumps({"analytics_enabled": False}))
    return folder


class RerunServer:
    """rerun's server as a child process: a TCP port for the SDK, the web viewer and its WebSocket."""

    def __init__(self, tcp_port: int, web_port: int, ws_port: int, memory_limit: str) -> None:
        self.tcp_port, self.web_port, self.ws_port = tcp_port, web_port, ws_port
        self._config = _private_rerun_config()
        env = dict(os.environ, XDG_CONFIG_HOME=str(self._config), XDG_DATA_HOME=str(self._config))
        args = [sys.executable, "-m", "rerun", "--serve-web", "--bind", BIND_ADDRESS,
                "--port", str(tcp_port), "--web-viewer-port", str(web_port), "--ws-server-port", str(ws_port),
                "--server-memory-limit", memory_limit]
        self.process = subprocess.Popen(args, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                                        start_new_session=True)

    def wait_ready(self, timeout_s: float = SERVER_START_TIMEOUT_S) -> None:
        """Return once the SDK port and the web viewer accept connections; raise if the server died."""
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            if self.process.poll() is not None:
                error = self.process.stderr.read().decode(errors="replace") if self.process.stderr else ""
                raise RuntimeError(f"the rerun server exited with status {self.process.returncode}: {error.strip()}")
            if all(_accepts(port) for port in (self.tcp_port, self.web_port, self.ws_port)):
                return
            time.sleep(0.1)
        raise RuntimeError(f"the rerun server did not open its ports within {timeout_s:.0f} s")

    def stop(self) -> None:
        stop_process(self.process, timeout_s=5.0, whole_group=True)
        shutil.rmtree(self._config, ignore_errors=True)


def _accepts(port: int) -> bool:
    with socket.socket() as sock:
        sock.settimeout(0.2)
        return sock.connect_ex((BIND_ADDRESS, port)) == 0


def parse_args(argv: List[str]) -> argparse.Namespace:
    parser = argparse.ArgumentParser(prog="overt-attention view", description=__doc__.splitlines()[0])
    parser.add_argument("--web-port", type=int, default=0, help="HTTP port of the web viewer (0: a free one)")
    parser.add_argument("--ws-port", type=int, default=0, help="WebSocket port the viewer reads from (0: a free one)")
    parser.add_argument("--tcp-port", type=int, default=0, help="port of the rerun server for the SDK (0: a free one)")
    parser.add_argument("--config", help="configuration file whose joint-state and pose topics to read")
    parser.add_argument("--memory-limit", default="1GB", help="the server drops the oldest data beyond this")
    parser.add_argument("--duration", type=float, default=0.0, help="stop after this many seconds (0: run until stopped)")
    return parser.parse_args(argv)


def run(argv: List[str], ros_args: List[str]) -> int:
    """Start the server, subscribe, log until stopped; returns the exit status."""
    args = parse_args(argv)
    try:
        import rerun  # noqa: F401
    except ImportError:
        print("overt-attention view needs the optional rerun-sdk: pip install 'overt-attention[view]'",
              file=sys.stderr)
        return 2
    from ..settings.config import load_config_for_command

    config = load_config_for_command(args.config)
    if config is None:
        return 1
    ports = [p or free_port() for p in (args.tcp_port, args.web_port, args.ws_port)]
    server = RerunServer(*ports, memory_limit=args.memory_limit)
    try:
        server.wait_ready()
        return _listen(server, config, ros_args, args.duration)
    except RuntimeError as error:
        print(f"overt-attention view: {error}", file=sys.stderr)
        return 1
    finally:
        server.stop()


def _listen(server: RerunServer, config, ros_args: List[str], duration_s: float) -> int:
    sys.argv = [sys.argv[0]] + ros_args
    import rospy

    from .view_logging import RerunLogger

    logger = RerunLogger(f"{BIND_ADDRESS}:{server.tcp_port}")
    rospy.init_node(NODE_NAME, anonymous=True, disable_signals=True)
    subscribers = logger.subscribe(rospy, config)
    url = viewer_url(server.web_port, server.ws_port)
    print(f"overt-attention view: open {url}", flush=True)
    rospy.loginfo("%s: serving the live view at %s (topics %s, %s, %s, %s)", rospy.get_name(), url,
                  CAMERA_IMAGE_TOPIC, SALIENCY_IMAGE_TOPIC, ATTENTION_IMAGE_TOPIC, EVENTS_TOPIC)
    stop = threading.Event()
    signal.signal(signal.SIGINT, lambda *_: stop.set())
    signal.signal(signal.SIGTERM, lambda *_: stop.set())
    deadline = time.monotonic() + duration_s if duration_s > 0 else math.inf
    while not stop.is_set() and not rospy.is_shutdown() and time.monotonic() < deadline:
        stop.wait(0.2)
        if server.process.poll() is not None:
            rospy.logerr("%s: the rerun server stopped", rospy.get_name())
            break
    for subscriber in subscribers:
        subscriber.unregister()
    logger.flush()
    rospy.signal_shutdown("view stopped")
    return 0


def main(argv: Optional[List[str]] = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    return run([a for a in argv if ":=" not in a], [a for a in argv if ":=" in a])
