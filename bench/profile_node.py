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
"""

from __future__ import annotations

import argparse
import collections
import subprocess
import time
from pathlib import Path
from typing import Dict, List, Tuple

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


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--modes", nargs="+", default=["social", "scanning"])
    parser.add_argument("--seconds", type=float, default=15.0)
    parser.add_argument("--top", type=int, default=15)
    parser.add_argument("--out", type=Path, default=REPO / "output" / "bench")
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    from overt_attention.settings.config import DEFAULT_CONFIG_PATH, load_config

    config = load_config(DEFAULT_CONFIG_PATH)
    with RosStack("profile-node") as stack:
        stack.start_standin_robot()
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
