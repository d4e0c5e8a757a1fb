#!/usr/bin/env python3
"""Benchmark of a long run: the core for 8 simulated hours per mode, memory and time per tick by hour.

The controller is closed through the simulated head and base with a synthetic room
(:class:`overt_attention.sim.soak.SoakRun`): people arrive about once a minute, each with a new
label, stay 20-240 s, some look at the robot and speak. Every simulated hour the bench records what
the controller holds (objects and bytes reachable from it) and the mean CPU time of a tick in that
hour (``time.process_time``: other work on a shared machine does not count). Targets: the last hour
holds at most 1.2x the first hour's objects plus 50, and its mean tick takes at most 1.5x the first
hour's.

Run: ``.venv/bin/python bench/bench_soak.py [--quick]``: 8 hours at a 4 s tick (2 minutes on two
shared cores; the quick run: 2 hours at a 20 s tick).
"""

from __future__ import annotations

import time
from typing import List

from _harness import Row, cli  # noqa: E402  (the bench folder is on sys.path; puts src first)
from overt_attention.settings.config import DEFAULT_CONFIG_PATH, load_config  # noqa: E402
from overt_attention.control.controller import AttentionController  # noqa: E402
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


def run(quick: bool) -> List[Row]:
    hours, tick_s = (2, 20.0) if quick else (8, 4.0)
    out = []
    for mode in SOAK_MODES:
        rows, run = soak(mode, hours=hours, tick_s=tick_s, seed=0)
        print(f"== {mode}: {hours} h at a {tick_s:g} s tick, {run.ticks} ticks, {run.room.arrivals} people")
        print(f"{'hour':>5}{'objects':>10}{'kB':>10}{'cpu ms/tick':>13}")
        for hour, objects, size, ms in rows:
            print(f"{hour:5d}{objects:10d}{size / 1000.0:10.1f}{ms:13.3f}")
        first, last = rows[0], rows[-1]
        out.append(Row("soak", f"{mode}: objects held, hour {hours}", last[1], "objects", first[1], "hour 1",
                       target_max=1.2 * first[1] + 50))
        out.append(Row("soak", f"{mode}: CPU per tick, hour {hours}", last[3], "ms", first[3], "hour 1",
                       target_max=1.5, target_on="ratio"))
    return out


if __name__ == "__main__":
    cli(run, __doc__)
