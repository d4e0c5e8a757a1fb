"""Processes under test and waiting for a condition: shared by the ROS and the NAOqi integration tests."""

from __future__ import annotations

import signal
import subprocess
import time
from pathlib import Path
from typing import Callable, List, Mapping, Optional

from overt_attention.runtime.processes import stop_process


class LoggedProcess:
    """A process under test, its output in a log file (printed when a test fails), in its own group."""

    def __init__(self, name: str, args: List[str], env: Mapping[str, str], log_dir: Path, cwd: Path) -> None:
        self.name = name
        self.log_path = log_dir / f"{name}-{time.monotonic_ns()}.log"
        self._log = open(self.log_path, "w")
        self.popen = subprocess.Popen(
            args, stdout=self._log, stderr=subprocess.STDOUT, env=dict(env), cwd=str(cwd), start_new_session=True,
        )

    def log(self) -> str:
        if not self._log.closed:
            self._log.flush()
        return self.log_path.read_text()

    def stop(self, sig: int = signal.SIGTERM, timeout_s: float = 15.0) -> Optional[int]:
        """Signal, wait, kill the group if it hangs; the exit code (negative: killed)."""
        code = stop_process(self.popen, sig=sig, timeout_s=timeout_s)
        self._log.close()
        return code

    @property
    def pid(self) -> int:
        return self.popen.pid


def wait_until(predicate: Callable[[], bool], timeout_s: float, message: str, period_s: float = 0.02) -> None:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if predicate():
            return
        time.sleep(period_s)
    raise AssertionError(f"timed out after {timeout_s:.1f} s: {message}")
