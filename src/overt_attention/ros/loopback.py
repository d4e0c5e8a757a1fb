"""Loopback helpers for the programs that start their own ROS master (the demo, tests, benchmarks).

No rospy here: a test's conftest imports it before it sets ``ROS_MASTER_URI``.
"""

from __future__ import annotations

import socket


def free_port() -> int:
    """A TCP port free on 127.0.0.1 now (the OS picks it; another process may take it later)."""
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return int(sock.getsockname()[1])
