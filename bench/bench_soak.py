#!/usr/bin/env python3
"""Benchmark of a long run: the core for 8 simulated hours per mode, memory and time per tick by hour.

The controller is closed through the simulated head and base with a synthetic room
(:class:`overt_attention.sim.soak.SoakRun`): people arrive about once a minute, each with a new
label, stay 20-240 s, some look at the robot and speak. Every simulated hour the bench records what
the controller holds (objects and bytes reachable from it) and the mean CPU time of a tick in that
hour (``time.process_time``: other work on a shared machine does not count). Targets: the last hour
holds at most 1.2x the first hour's objects plus 50, and its mean tick takes at most 1.5x the first
hour's.

Run: ``.venv/bin/python bench/bench_soak.py [--tick-s 2] [--hours 8] [--modes social,scanning]``
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "src"))

from overt_attention.config import DEFAULT_CONFIG_PATH, load_config  # noqa: E402
from overt_attention.controller import AttentionController  # noqa: E402
from overt_attention.sim.soak import SOAK_MODES, SoakRun, retained_size  # noqa: E402


def soak(mode: str, *, hours: int, tick_s: float, seed: int):
    controller = AttentionController(load_config(DEFAULT_CONFIG_PATH))
    run = SoakRun(controller, mode, seed=seed, tick_s=tick_s)
    rows = []
    for hour in range(1, hours + 1):
        ticks = run.ticks
        started = time.process_time()  # this process's CPU time: other work on a shared machine does not count
        run.run_until(hour * 3600.0)
        elapsed = time.process_time() - started
        objects, size = retained_size(controller)
        rows.append((hour, objects, size, elapsed / max(run.ticks - ticks, 1) * 1000.0))
    return rows, run


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--tick-s", type=float, default=2.0, help="simulated time per control tick (s)")
    parser.add_argument("--hours", type=int, default=8)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--modes", default=",".join(SOAK_MODES))
    args = parser.parse_args(argv)
    all_met = True
    for mode in args.modes.split(","):
        rows, run = soak(mode, hours=args.hours, tick_s=args.tick_s, seed=args.seed)
        print(f"== {mode}: {args.hours} h at a {args.tick_s:g} s tick, {run.ticks} ticks, {run.room.arrivals} people")
        print(f"{'hour':>5}{'objects':>10}{'kB':>10}{'cpu ms/tick':>13}")
        for hour, objects, size, ms in rows:
            print(f"{hour:5d}{objects:10d}{size / 1000.0:10.1f}{ms:13.3f}")
        first, last = rows[0], rows[-1]
        memory_ok = last[1] <= 1.2 * first[1] + 50
        time_ratio = last[3] / first[3] if first[3] > 0 else float("inf")
        met = memory_ok and time_ratio <= 1.5
        all_met &= met
        print(f"last/first hour: objects {last[1] / first[1]:.2f}, time per tick {time_ratio:.2f} -> "
              f"{'met' if met else 'NOT met'}")
    print(f"target (memory and time per tick flat in every mode) -> {'met' if all_met else 'NOT met'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
