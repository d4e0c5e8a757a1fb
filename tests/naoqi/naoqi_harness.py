"""Runs the stand-in NAOqi and the NAOqi shell as processes and talks to them over qi, as a user would.

One :class:`NaoqiRun` is one scenario: ``overt-attention standin-naoqi SCENARIO --hold`` (the
world waits at t = 0), then ``overt-attention naoqi --url ...`` against it, then a client session
that finds the ``OvertAttention`` service. ``start_world()`` starts the scenario's clock; a
sampler thread records the ground truth at :data:`TRUTH_RATE_HZ` from then on.
"""

from __future__ import annotations

import json
import math
import os
import re
import sys
import tempfile
import threading
import time
from pathlib import Path
from typing import List, Optional, Tuple

import numpy as np
import qi

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from processes import LoggedProcess, wait_until  # noqa: E402  (the tests folder, just put on the path)

REPO = Path(__file__).resolve().parents[2]
VENV_BIN = REPO / ".venv" / "bin"
_TMP = Path(tempfile.mkdtemp(prefix="overt-attention-naoqi-"))
TRUTH_RATE_HZ = 20.0


def child_env(**extra: str) -> dict:
    env = dict(os.environ)
    env["PATH"] = f"{VENV_BIN}:{env.get('PATH', '')}"
    env["PYTHONUNBUFFERED"] = "1"
    env.update(extra)
    return env


class Process(LoggedProcess):
    """A process under test (see :class:`processes.LoggedProcess`)."""

    def __init__(self, name: str, args: List[str], **env: str) -> None:
        super().__init__(name, args, child_env(**env), _TMP, REPO)


def overt_attention(*args: str) -> List[str]:
    return [str(VENV_BIN / "overt-attention"), *args]


def angle_between_deg(a, b) -> float:
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    cos = float(np.dot(a, b) / (np.linalg.norm(a) * np.linalg.norm(b)))
    return math.degrees(math.acos(max(-1.0, min(1.0, cos))))


def axis_miss_deg(truth: dict, point_m) -> float:
    """Angle between the camera's optical axis and the ray from the camera to ``point_m``."""
    return angle_between_deg(truth["camera_axis"], np.asarray(point_m) - np.asarray(truth["camera_position_m"]))


def person(truth: dict, name: str) -> dict:
    return next(p for p in truth["people"] if p["name"] == name)


class NaoqiRun:
    """The stand-in robot, the shell and a client session for one scenario."""

    def __init__(self, scenario: str, *shell_args: str, seed: int = 0, without: str = "") -> None:
        self.scenario = scenario
        self.robot = Process(f"standin-{scenario}", overt_attention("standin-naoqi", scenario, "--hold", "--seed", str(seed),
                                                                    "--without", without))
        self.shell: Optional[Process] = None
        self.session: Optional[qi.Session] = None
        self.truths: List[dict] = []
        self.signals: List[Tuple[float, str, int]] = []
        self._sampling = threading.Event()
        self._sampler: Optional[threading.Thread] = None
        try:
            self.url = self._wait_for_url()
            self.session = qi.Session()
            self.session.connect(self.url)
            self.world = self.session.service("StandInWorld")
            self.shell = Process(f"shell-{scenario}", overt_attention("naoqi", "--url", self.url, *shell_args))
            wait_until(self._service_up, 30.0, "the shell registered no OvertAttention service\n" + self.logs())
            self.oa = self.session.service("OvertAttention")
            self.oa.modeChanged.connect(lambda state, value: self.signals.append((time.monotonic(), state, value)))
        except BaseException:
            self.close()
            raise

    def _wait_for_url(self) -> str:
        found: List[str] = []

        def listening() -> bool:
            match = re.search(r"listening on (tcp://\S+)", self.robot.log())
            if match:
                found.append(match.group(1))
            return bool(found) or self.robot.popen.poll() is not None

        wait_until(listening, 60.0, "the stand-in NAOqi did not start")
        assert found, "the stand-in NAOqi exited:\n" + self.robot.log()
        return found[0]

    def _service_up(self) -> bool:
        assert self.shell is not None
        assert self.shell.popen.poll() is None, "the shell exited:\n" + self.shell.log()
        return any(s["name"] == "OvertAttention" for s in self.session.services())

    # -- the world ---------------------------------------------------------------------------------------
    def truth(self) -> dict:
        return json.loads(self.world.groundTruth())

    def calls(self, service: str) -> List[dict]:
        return json.loads(self.world.calls(service))

    def start_world(self) -> None:
        """Start the scenario clock and record the ground truth from then on."""
        self.world.start()
        self._sampling.set()
        self._sampler = threading.Thread(target=self._sample, daemon=True)
        self._sampler.start()

    def _sample(self) -> None:
        period = 1.0 / TRUTH_RATE_HZ
        while self._sampling.is_set():
            try:
                truth = self.truth()
                truth["wall_s"] = time.monotonic()
                self.truths.append(truth)
            except RuntimeError:
                return  # the robot went away
            time.sleep(period)

    def sim_now(self) -> float:
        return self.truth()["stamp_s"]

    def wait_sim(self, until_s: float, timeout_s: float = 120.0) -> None:
        wait_until(lambda: self.sim_now() >= until_s, timeout_s, f"simulation time {until_s} s not reached", 0.05)

    def mode(self) -> Tuple[str, int]:
        state, value = self.oa.getMode()
        return state, int(value)

    def logs(self) -> str:
        parts = [f"--- {self.robot.name}\n{self.robot.log()[-4000:]}"]
        if self.shell is not None:
            parts.append(f"--- {self.shell.name}\n{self.shell.log()[-6000:]}")
        return "\n".join(parts)

    def stop_shell(self) -> Optional[int]:
        return self.shell.stop() if self.shell is not None else None

    def close(self) -> None:
        self._sampling.clear()
        if self._sampler is not None:
            self._sampler.join(timeout=2.0)
        if self.shell is not None:
            self.shell.stop()
        if self.session is not None:
            self.session.close()
        self.robot.stop()
