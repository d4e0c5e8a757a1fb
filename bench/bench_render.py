#!/usr/bin/env python3
"""Time the simulator's camera frames (busy_room, the robot's top camera).

    .venv/bin/python bench/bench_render.py [--quick]

Per image size, the median time of one frame while the head moves (every frame from a new camera
pose, as in a scanning or social run) and while it is still, next to the baseline measured in the
same run the same way: pybullet's software renderer drawing an empty scene of the same size (its
fixed cost per frame: clearing and copying the buffers). Each is measured as this process's CPU
time and as wall time; on a machine shared with other work the wall time includes the waits for a
core, so the targets apply to the CPU time: <= 15 ms at 320 x 240 (the frames set the pace of
every end-to-end test and of the demo); <= 100 ms at 640 x 480.
"""

from __future__ import annotations

from dataclasses import replace
from typing import List

import numpy as np
import pybullet as pb

from _harness import Row, cli, median_call_ms  # noqa: E402  (the bench folder is on sys.path)
from overt_attention.sim.render import CameraRenderer
from overt_attention.sim.scenario import load_scenario
from overt_attention.sim.world import SimWorld
from overt_attention.types import HeadTrajectory, TrajectoryPoint

SIZES = ((320, 240), (640, 480), (1280, 960))
TARGETS_MS = {(320, 240): 15.0, (640, 480): 100.0}


def empty_scene_ms(width: int, height: int, hfov_rad: float, vfov_rad: float, frames: int, clock: str) -> float:
    client = pb.connect(pb.DIRECT)
    try:
        renderer = CameraRenderer(client, width, height, hfov_rad, vfov_rad)
        return median_call_ms(lambda: renderer.render(0.0, np.zeros(3), np.eye(3)), frames, clock=clock)
    finally:
        pb.disconnect(client)


def moving_frames_ms(world: SimWorld, frames: int, clock: str) -> float:
    """Median time of frames rendered while the head sweeps (a new camera pose for every frame)."""
    t = world.now_s
    world.apply_head_goal(HeadTrajectory(t, (TrajectoryPoint(1.0, -0.25, 0.6), TrajectoryPoint(2.0, 0.1, -0.6))))
    samples = []
    for k in range(frames):
        world.step(t + (k + 1) * 2.0 / frames)
        samples.append(median_call_ms(world.render, 1, warmup=0, clock=clock))
    return float(np.median(samples))


def run(quick: bool) -> List[Row]:
    frames_of_size = {320: 30, 640: 15, 1280: 5}
    base = load_scenario("busy_room")
    rows: List[Row] = []
    for width, height in SIZES:
        scenario = replace(base, camera=replace(base.camera, width_px=width, height_px=height))
        target = TARGETS_MS.get((width, height))
        size = f"{width}x{height}"
        frames = 1 if quick else frames_of_size[width]
        for clock in ("cpu", "wall"):
            with SimWorld(scenario, seed=0) as world:
                world.step(10.0)
                still_ms = median_call_ms(world.render, frames, clock=clock)
                moving_ms = moving_frames_ms(world, frames, clock)
                model = world.camera_model
            empty_ms = empty_scene_ms(width, height, model.hfov_rad, model.vfov_rad, frames, clock)
            print(f"{size} {clock}: head moving {moving_ms:.2f} ms, head still {still_ms:.2f} ms, "
                  f"empty scene {empty_ms:.2f} ms")
            checked = dict(target_max=target) if clock == "cpu" else {}
            rows.append(Row("render", f"frame {size}, head moving, {clock}", moving_ms, "ms", empty_ms, "empty scene",
                            **checked))
            if clock == "cpu":
                rows.append(Row("render", f"frame {size}, head still, cpu", still_ms, "ms", empty_ms, "empty scene",
                                **checked))
    return rows


if __name__ == "__main__":
    cli(run, __doc__)
