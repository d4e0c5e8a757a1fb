"""Soak: the core in-process for 8 simulated hours of people coming and going, in every mode.

What the controller holds (objects reachable from it, :func:`retained_size`) is sampled every
simulated hour; nothing may grow with time. About 480 people pass in 8 hours, each with a label
never seen before, so a memory keyed by label or a list appended per shift, turn or decision shows
up as hundreds of objects an hour. The tick is coarse (10 s of simulated time) to keep the run
short; ``bench/bench_soak.py`` runs the same at 1-2 s and reports the time per tick hour by hour.
"""

from __future__ import annotations

import pytest

from overt_attention.settings.config import DEFAULT_CONFIG_PATH, load_config
from overt_attention.control.controller import AttentionController
from overt_attention.sim.soak import SOAK_MODES, SoakRun, retained_size

HOURS = 8
TICK_S = 10.0


def hourly_sizes(mode: str, *, seed: int = 0, tick_s: float = TICK_S, hours: int = HOURS):
    controller = AttentionController(load_config(DEFAULT_CONFIG_PATH))
    run = SoakRun(controller, mode, seed=seed, tick_s=tick_s)
    sizes = []
    for hour in range(1, hours + 1):
        run.run_until(hour * 3600.0)
        sizes.append(retained_size(controller)[0])
    return sizes, run


def grows(sizes) -> bool:
    """True when the second half holds clearly more than the first half ever did."""
    half = len(sizes) // 2
    return max(sizes[half:]) > 1.2 * max(sizes[:half]) + 50


def test_growth_is_detected():
    assert grows([300, 400, 500, 600, 700, 800, 900, 1000])
    assert not grows([1114, 1256, 1325, 1154, 1141, 1295, 997, 1294])


@pytest.mark.parametrize("mode", SOAK_MODES)
def test_memory_stays_flat_for_eight_hours(mode):
    sizes, run = hourly_sizes(mode)
    assert run.room.arrivals >= 300  # people did come and go: each a new label
    assert run.ticks == int(HOURS * 3600 / TICK_S)
    assert not grows(sizes), sizes
