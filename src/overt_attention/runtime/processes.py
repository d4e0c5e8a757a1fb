"""Stopping a child process the same way everywhere: a signal, a wait, then its whole group killed.

The programs that start others (the demo, the live view, the benchmarks, the integration tests)
start each child in a session of its own, so a child that hangs is killed with everything it started.
"""

from __future__ import annotations

import os
import signal
import subprocess
from typing import Optional


def stop_process(process: subprocess.Popen, *, sig: int = signal.SIGTERM, timeout_s: float = 15.0,
                 whole_group: bool = False) -> Optional[int]:
    """Send ``sig`` (to the process, or with ``whole_group`` to its group), wait ``timeout_s``, then
    kill the group; the exit code (negative: ended by a signal)."""
    if process.poll() is None:
        if whole_group:
            os.killpg(process.pid, sig)
        else:
            process.send_signal(sig)
        try:
            process.wait(timeout_s)
        except subprocess.TimeoutExpired:
            os.killpg(process.pid, signal.SIGKILL)
            process.wait(5.0)
    return process.returncode
