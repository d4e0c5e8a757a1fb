#!/usr/bin/env python3
"""Time the simulator's camera rendering with pybullet's built-in renderer (issue 3 targets).

Usage::

    python bench/bench_render.py [--scenario busy_room] [--frames 30]

For 320 x 240 and 640 x 480 it prints the median time to render one frame of the scenario from the
robot's top camera (target <= 25 ms and <= 100 ms), and, measured in the same run as baselines, the
time of a plain numpy fill of an image of the same size and of one face-detector stand-in step
(projection, occlusion rays, message), with the ratios between them.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from dataclasses import replace
from typing import Callable, List

import numpy as np

from overt_attention.sim.scenario import load_scenario
from overt_attention.sim.world import SimWorld

TARGETS_MS = {(320, 240): 25.0, (640, 480): 100.0}


def _median_ms(fn: Callable[[], object], repeats: int) -> float:
    fn()  # warm up
    times: List[float] = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        times.append((time.perf_counter() - start) * 1000.0)
    return statistics.median(times)


def main(argv: List[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--scenario", default="busy_room")
    parser.add_argument("--frames", type=int, default=30)
    args = parser.parse_args(argv)
    base = load_scenario(args.scenario)
    failed = False
    print(f"scenario {args.scenario}: median of {args.frames} frames, built-in renderer (TinyRenderer)")
    for (width, height), target in TARGETS_MS.items():
        scenario = replace(base, camera=replace(base.camera, width_px=width, height_px=height))
        with SimWorld(scenario, seed=0) as world:
            world.step(10.0)
            render_ms = _median_ms(world.render, args.frames)
            fill_ms = _median_ms(lambda: np.full((height, width, 3), 127, dtype=np.uint8), args.frames)
            detect_ms = _median_ms(lambda: world.face_detector.detect(world.now_s, world.face_views()), args.frames)
        verdict = "ok" if render_ms <= target else "OVER TARGET"
        failed |= render_ms > target
        print(
            f"  {width}x{height}: render {render_ms:7.2f} ms (target <= {target:.0f} ms: {verdict}); "
            f"numpy fill {fill_ms:.3f} ms (render/fill {render_ms / fill_ms:,.0f}x); "
            f"face-detector step {detect_ms:.3f} ms (render/detect {render_ms / detect_ms:,.1f}x)"
        )
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
