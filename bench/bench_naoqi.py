#!/usr/bin/env python3
"""Benchmark of the NAOqi shell against the stand-in NAOqi: setMode latency and idle CPU.

Baseline, measured in the same run: a qi service in its own process whose ``setMode`` does
nothing, registered in the same session and called the same way. The shell's latency is printed
next to it as a ratio; the target is a ``setMode`` answer in ≤ 20 ms (median and 95th
percentile). A missed target is reported, not fatal. It also reports the shell's CPU in disabled
mode: its reader threads poll the robot at 50 Hz and the camera at 10 Hz whatever the mode.

Run: ``.venv/bin/python bench/bench_naoqi.py [--quick] [--json-out FILE]`` (or in ``make bench``)
"""

from __future__ import annotations

import os
import re
import subprocess
import tempfile
import textwrap
import time
from pathlib import Path
from typing import List

import numpy as np
import qi

from overt_attention.runtime.processes import stop_process
from _harness import Row, cli  # the bench folder is on sys.path

REPO = Path(__file__).resolve().parents[1]
VENV_BIN = REPO / ".venv" / "bin"
CALLS = 200
TARGET_MS = 20.0
IDLE_SECONDS = 5.0

BASELINE = textwrap.dedent(
    """
    import sys, time, qi

    class Baseline:
        @qi.bind(qi.Int32, [qi.String, qi.Double, qi.Double, qi.Double])
        def setMode(self, state, x, y, z):
            return 1

    session = qi.Session()
    session.connect(sys.argv[1])
    session.listen("tcp://127.0.0.1:0")
    session.registerService("Baseline", Baseline())
    print("registered", flush=True)
    while True:
        time.sleep(1)
    """
)


def cpu_seconds(pid: int) -> float:
    fields = open(f"/proc/{pid}/stat").read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def start(args, log_dir: Path, name: str) -> subprocess.Popen:
    log = open(log_dir / f"{name}.log", "w")
    env = dict(os.environ, PYTHONUNBUFFERED="1", PATH=f"{VENV_BIN}:{os.environ.get('PATH', '')}")
    return subprocess.Popen(args, stdout=log, stderr=subprocess.STDOUT, env=env, cwd=str(REPO), start_new_session=True)


def wait_for(predicate, timeout_s: float, what: str) -> None:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if predicate():
            return
        time.sleep(0.05)
    raise RuntimeError(f"timed out waiting for {what}")


def latencies_ms(service, requests) -> np.ndarray:
    out = []
    for request in requests:
        start_s = time.perf_counter()
        answer = service.setMode(*request)
        out.append((time.perf_counter() - start_s) * 1e3)
        assert answer in (0, 1)
    return np.array(out)


def measure(calls: int, idle_s: float):
    """(setMode latencies of the baseline and of the shell in ms, the shell's idle CPU in % of a core)."""
    log_dir = Path(tempfile.mkdtemp(prefix="bench-naoqi-"))
    processes = []
    session = qi.Session()
    try:
        robot = start([str(VENV_BIN / "overt-attention"), "standin-naoqi", "empty_room"], log_dir, "standin")
        processes.append(robot)
        wait_for(lambda: "listening on" in (log_dir / "standin.log").read_text(), 60, "the stand-in")
        url = re.search(r"listening on (\S+)", (log_dir / "standin.log").read_text()).group(1)
        shell = start([str(VENV_BIN / "overt-attention"), "naoqi", "--url", url], log_dir, "shell")
        processes.append(shell)
        processes.append(start([str(VENV_BIN / "python"), "-c", BASELINE, url], log_dir, "baseline"))
        session.connect(url)
        wait_for(lambda: {"OvertAttention", "Baseline"} <= {s["name"] for s in session.services()}, 60, "the services")
        time.sleep(2.0)
        cpu0, wall0 = cpu_seconds(shell.pid), time.monotonic()
        time.sleep(idle_s)
        idle_percent = 100.0 * (cpu_seconds(shell.pid) - cpu0) / (time.monotonic() - wall0)
        requests = [("disabled", 0.0, 0.0, 0.0), ("location", 2.0, 0.5, 1.2), ("nonsense", 0.0, 0.0, 0.0)] * (calls // 3)
        baseline = latencies_ms(session.service("Baseline"), requests)
        node = latencies_ms(session.service("OvertAttention"), requests)
    finally:
        session.close()
        for process in reversed(processes):
            stop_process(process)
    return baseline, node, idle_percent


def run(quick: bool) -> List[Row]:
    baseline, node, idle_percent = measure(30 if quick else CALLS, 2.0 if quick else IDLE_SECONDS)
    label = "do-nothing qi service"
    return [
        Row("naoqi", "setMode median", float(np.median(node)), "ms", float(np.median(baseline)), label,
            target_max=TARGET_MS),
        Row("naoqi", "setMode p95", float(np.percentile(node, 95)), "ms", float(np.percentile(baseline, 95)), label,
            target_max=TARGET_MS),
        Row("naoqi", "CPU, disabled mode (polls the robot at 50 Hz)", idle_percent, "% core"),
    ]


if __name__ == "__main__":
    cli(run, __doc__)
