#!/usr/bin/env python3
"""Benchmark of a long run: the core for 8 simulated hours per mode, memory and time per tick by hour.

The controller is closed through the simulated head and base with a synthetic room
(:class:`overt_attention.sim.soak.SoakRun`): people arrive about once a minute, each with a new
label, stay 20-240 s, some look at the robot and speak. Every simulated hour the bench records what
the controller holds (objects and bytes reachable from it) and the mean CPU time of a tick in that
hour (``time.process_time``: other work on a shared machine does not count). Targets: the last hour
holds at most 1.2x the first hour's objects plus 50, and a tick at the end of the run takes at most
1.5x one after the first hour: the run as it was then (a copy kept) and as it is at the end go on
in turns of two simulated minutes, both timed under the same load (the hours, timed one after
another, a second or two each, moved by up to 2x from one to the next with no trend).

Run: ``.venv/bin/python bench/bench_soak.py [--quick]``: 8 hours at a 4 s tick (2 minutes on two
shared cores; the quick run: 2 hours at a 20 s tick).
"""

from __future__ import annotations

import copy
import statistics
import time
from typing import List, Tuple

from _harness import Row, cli  # noqa: E402  (the bench folder is on sys.path; puts src first)
from overt_attention.settings.config import DEFAULT_CONFIG_PATH, load_config  # noqa: E402
from overt_attention.control.controller import AttentionController  # noqa: E402
from overt_attention.sim.soak import SOAK_MODES, SoakRun, retained_size  # noqa: E402

#: The CPU per tick is compared side by side: the run as it was after its first hour (a copy) and
#: as it is at its end, each going on for this many turns of this many simulated seconds.
SIDE_BY_SIDE_ROUNDS, SIDE_BY_SIDE_BLOCK_S = 10, 120.0


def soak(mode: str, *, hours: int, tick_s: float, seed: int):
    """Per hour (objects held, bytes held, CPU ms per tick), and the run."""
    controller = AttentionController(load_config(DEFAULT_CONFIG_PATH))
    run = SoakRun(controller, mode, seed=seed, tick_s=tick_s)
    rows, first_hour = [], None
    for hour in range(1, hours + 1):
        ticks = run.ticks
        started = time.process_time()  # this process's CPU time: other work on a shared machine does not count
        run.run_until(hour * 3600.0)
        elapsed = time.process_time() - started
        objects, size = retained_size(controller)
        rows.append((hour, objects, size, elapsed / max(run.ticks - ticks, 1) * 1000.0))
        if hour == 1:
            first_hour = copy.deepcopy(run)
    return rows, run, first_hour


def tick_ms_side_by_side(first: SoakRun, last: SoakRun, rounds: int, block_s: float) -> Tuple[float, float]:
    """Median CPU ms per tick of the run as it was after its first hour and as it is at its end,
    going on in turns of ``block_s`` simulated seconds: both under the same load of the machine
    (an hour after another, each a second or two, moved one hour's mean by up to 2x with no trend)."""
    samples: Tuple[List[float], List[float]] = ([], [])
    for _ in range(rounds):
        for run, out in ((first, samples[0]), (last, samples[1])):
            ticks, started = run.ticks, time.process_time()
            run.run_until(run.now_s + block_s)
            out.append((time.process_time() - started) / max(run.ticks - ticks, 1) * 1000.0)
    return statistics.median(samples[0]), statistics.median(samples[1])


def run(quick: bool) -> List[Row]:
    hours, tick_s = (2, 20.0) if quick else (8, 4.0)
    out = []
    for mode in SOAK_MODES:
        rows, run, first_hour = soak(mode, hours=hours, tick_s=tick_s, seed=0)
        first_ms, last_ms = tick_ms_side_by_side(first_hour, run, SIDE_BY_SIDE_ROUNDS, SIDE_BY_SIDE_BLOCK_S)
        print(f"== {mode}: side by side, CPU ms per tick after hour 1 {first_ms:.3f}, after hour {hours} {last_ms:.3f}")
        print(f"== {mode}: {hours} h at a {tick_s:g} s tick, {run.ticks} ticks, {run.room.arrivals} people")
        print(f"{'hour':>5}{'objects':>10}{'kB':>10}{'cpu ms/tick':>13}")
        for hour, objects, size, ms in rows:
            print(f"{hour:5d}{objects:10d}{size / 1000.0:10.1f}{ms:13.3f}")
        first, last = rows[0], rows[-1]
        out.append(Row("soak", f"{mode}: objects held, hour {hours}", last[1], "objects", first[1], "hour 1",
                       target_max=1.2 * first[1] + 50))
        out.append(Row("soak", f"{mode}: CPU per tick, after hour {hours}", last_ms, "ms", first_ms, "after hour 1",
                       target_max=1.5, target_on="ratio", note="side by side"))
    return out


if __name__ == "__main__":
    cli(run, __doc__)
