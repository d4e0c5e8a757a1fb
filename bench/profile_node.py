#!/usr/bin/env python3
"""Where the node's time goes: py-spy samples every thread of the running node in each mode.

    .venv/bin/python bench/profile_node.py [--modes social scanning] [--seconds 15] [--out DIR]

The node runs over a private master with the stand-in robot and the input streams of
``bench_node.py`` (camera 640 x 480 at 30 Hz, one moving face at 15 Hz, joint states at 50 Hz);
for each mode py-spy records the node for ``--seconds`` (only the thread holding the GIL: Python
work, not a thread blocked in a socket read) and this script prints the functions with the most
samples, by their own time and including what they call (shares of all samples), and the node's
CPU over the same window. The raw stacks go to
``DIR/profile-MODE.txt`` (py-spy's collapsed format, for flame graphs).

Before py-spy attaches, each thread's CPU (user and system, from ``/proc/PID/task``, named by
``py-spy dump``) is measured over ``--window`` seconds: py-spy sees only Python frames, and a
thread receiving camera images spends most of its CPU in the kernel. With ``--stages`` the node
runs as ``bench/stage_timed_node.py``, and the same window also gives each stage of the control
loop (calls per second, thread CPU per call, share of a core), split by timer and woken ticks.
"""

from __future__ import annotations

import argparse
import collections
import json
import os
import re
import subprocess
import time
from pathlib import Path
from typing import Dict, List, Optional, Tuple

from _harness import REPO, VENV_BIN, RosStack, cpu_seconds  # noqa: E402
from bench_node import Feeder  # noqa: E402

#: Frames of threads that wait (select, sleeps, condition waits): not work.
IDLE_MARKERS = ("wait (threading.py", "select (", "sleep", "_wait_for_tstate_lock", "accept (socket.py",
                "poll (", "read_some", "recv_into", "recv (", "_read_exact", "readinto (socket.py")


def summarise(collapsed: Path, top: int) -> Tuple[int, List[Tuple[str, float]], List[Tuple[str, float]]]:
    """(busy samples, [(function, own share)], [(function, inclusive share)]) of py-spy's raw output."""
    own: Dict[str, int] = collections.Counter()
    inclusive: Dict[str, int] = collections.Counter()
    busy = 0
    for line in collapsed.read_text().splitlines():
        stack, _, count_text = line.rpartition(" ")
        frames = stack.split(";")
        if not frames or any(marker in frames[-1] for marker in IDLE_MARKERS):
            continue
        count = int(count_text)
        busy += count
        own[frames[-1]] += count
        for frame in set(frames):
            inclusive[frame] += count
    share = lambda counter: [(name, n / max(busy, 1)) for name, n in counter.most_common(top)]  # noqa: E731
    return busy, share(own), share(inclusive)


def thread_names(pid: int) -> Dict[int, str]:
    """Thread id -> Python thread name, from ``py-spy dump``."""
    dump = subprocess.run([str(VENV_BIN / "py-spy"), "dump", "--pid", str(pid)], capture_output=True, text=True).stdout
    return {int(m.group(1)): m.group(2) for m in re.finditer(r'Thread (\d+) \([^)]*\): "([^"]*)"', dump)}


def task_cpu_s(pid: int) -> Dict[int, Tuple[float, float]]:
    """Thread id -> (user, system) CPU seconds so far."""
    ticks = os.sysconf("SC_CLK_TCK")
    times = {}
    for tid in os.listdir(f"/proc/{pid}/task"):
        try:
            fields = Path(f"/proc/{pid}/task/{tid}/stat").read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        times[int(tid)] = (int(fields[11]) / ticks, int(fields[12]) / ticks)
    return times


def read_stages(path: Path) -> Dict:
    """The stage counters ``stage_timed_node.py`` last wrote: {"clock_s": ..., "stages": {key: [calls, cpu_s]}}."""
    try:
        return json.loads(path.read_text())
    except (OSError, ValueError):
        return {"clock_s": 0.0, "stages": {}}


def print_window(pid: int, window_s: float, stages: Optional[Path]) -> None:
    """Each thread's CPU (and with ``stages`` each loop stage's) over ``window_s`` seconds."""
    names = thread_names(pid)
    before, t0 = task_cpu_s(pid), time.monotonic()
    stages_before = read_stages(stages) if stages else None
    time.sleep(window_s)
    after, elapsed = task_cpu_s(pid), time.monotonic() - t0
    stages_after = read_stages(stages) if stages else None
    rows = sorted(((u - before.get(tid, (0.0, 0.0))[0], s - before.get(tid, (0.0, 0.0))[1], tid)
                   for tid, (u, s) in after.items()), key=lambda row: -(row[0] + row[1]))
    print(f"   threads over {elapsed:.1f} s: user {sum(r[0] for r in rows) / elapsed:.1%}, "
          f"system {sum(r[1] for r in rows) / elapsed:.1%} of a core")
    for user, system, tid in rows[:8]:
        print(f"   {user / elapsed:6.1%} user {system / elapsed:6.1%} system  {names.get(tid, tid)}")
    if stages:  # the node writes its counters every ~2 s: rates over the counters' own interval
        span_s = max(stages_after["clock_s"] - stages_before["clock_s"], 1e-9)
        print(f"   loop stages (thread CPU, over {span_s:.1f} s):")
        for key, (calls_after, cpu_after) in sorted(stages_after["stages"].items()):
            calls_before, cpu_before = stages_before["stages"].get(key, [0, 0.0])
            calls, cpu_s = calls_after - calls_before, cpu_after - cpu_before
            if calls > 0:
                print(f"   {key:28s} {calls / span_s:6.1f}/s {cpu_s / calls * 1e3:7.3f} ms each "
                      f"{cpu_s / span_s:6.2%} of a core")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--modes", nargs="+", default=["social", "scanning"])
    parser.add_argument("--seconds", type=float, default=15.0)
    parser.add_argument("--top", type=int, default=15)
    parser.add_argument("--out", type=Path, default=REPO / "output" / "bench")
    parser.add_argument("--window", type=float, default=8.0, help="seconds of the per-thread (and stage) window")
    parser.add_argument("--stages", action="store_true", help="time the control loop's stages (stage_timed_node.py)")
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    from overt_attention.settings.config import DEFAULT_CONFIG_PATH, load_config

    config = load_config(DEFAULT_CONFIG_PATH)
    with RosStack("profile-node") as stack:
        stack.start_standin_robot()
        stages = args.out / "stage-times.json" if args.stages else None
        if stages is not None:
            stack.env["STAGE_TIMES_OUT"] = str(stages)
            node = stack.start([str(VENV_BIN / "python"), str(REPO / "bench" / "stage_timed_node.py")])
        else:
            node = stack.start_node()
        import rospy

        from overt_attention.ros.messages import setMode

        rospy.init_node("profile_node", anonymous=True, disable_signals=True)
        rospy.wait_for_service("/overtAttention/set_mode", timeout=30)
        set_mode = rospy.ServiceProxy("/overtAttention/set_mode", setMode)
        with Feeder(config.topics):
            for mode in args.modes:
                location = (3.0, 1.0, 1.0) if mode == "location" else (0.0, 0.0, 0.0)
                if set_mode(mode, *location).mode_set_success != 1:
                    raise RuntimeError(f"the node refused {mode}")
                time.sleep(2.0)
                print(f"\n== {mode}")
                print_window(node.pid, args.window, stages)
                raw = args.out / f"profile-{mode}.txt"
                cpu0, t0 = cpu_seconds(node.pid), time.monotonic()
                subprocess.run([str(VENV_BIN / "py-spy"), "record", "--pid", str(node.pid), "--duration",
                                f"{args.seconds:.0f}", "--rate", "200", "--format", "raw", "--threads", "--gil", "-o", str(raw)],
                               check=True, capture_output=True)
                share = (cpu_seconds(node.pid) - cpu0) / (time.monotonic() - t0)
                busy, own, inclusive = summarise(raw, args.top)
                print(f"\n== {mode}: node CPU {share:.1%} of a core (py-spy attached); {busy} busy samples at 200 Hz")
                print("   own time:")
                for name, fraction in own:
                    print(f"   {fraction:6.1%}  {name}")
                print("   including callees:")
                for name, fraction in inclusive:
                    print(f"   {fraction:6.1%}  {name}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
