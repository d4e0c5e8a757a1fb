#!/usr/bin/env python3
"""How fast the simulated world runs relative to real time, without images and with 320 x 240 images.

Usage::

    .venv/bin/python bench/bench_sim.py [--quick]

Steps a :class:`SimWorld` (busy_room) through 10 s of simulation time (1 s with ``--quick``) in
steps of 5 ms (the ROS node's default), with the head following a goal and the base turning, as the simulator node
does: once without rendering (plants, people, face detector on every camera frame, sound) and once
rendering every camera frame at 320 x 240. It prints simulation seconds per wall second (the
real-time factor; > 1 is faster than real time) and, as the baseline measured in the same run,
the ratio of the two runs' wall times.
"""

from __future__ import annotations

import time
from dataclasses import replace
from typing import List

from _harness import Row, cli  # noqa: E402  (the bench folder is on sys.path)

from overt_attention.sim.scenario import load_scenario
from overt_attention.sim.world import SimWorld
from overt_attention.types import BaseRotation, HeadTrajectory, TrajectoryPoint


def run_once(scenario, *, render: bool, seconds: float, step_s: float) -> float:
    """Wall seconds to simulate ``seconds`` of the scenario (images rendered when ``render``)."""
    with SimWorld(scenario, seed=0, render_images=render) as world:
        world.apply_head_goal(HeadTrajectory(0.0, (TrajectoryPoint(1.0, -0.1, 0.5), TrajectoryPoint(2.5, 0.1, -0.4))))
        world.apply_base_command(BaseRotation(angle_rad=1.0), 0.0)
        steps = int(round(seconds / step_s))
        images = 0
        start = time.perf_counter()
        for k in range(1, steps + 1):
            now = k * step_s
            world.step(now)
            world.joint_state()
            world.poll_faces(now)
            world.poll_sound(now)
            images += len(world.poll_images(now))
        elapsed = time.perf_counter() - start
    if render and images == 0:
        raise RuntimeError("no image was rendered")
    return elapsed


def run(quick: bool) -> List[Row]:
    seconds, step_s = (1.0 if quick else 10.0), 0.005
    scenario = load_scenario("busy_room")
    scenario = replace(scenario, camera=replace(scenario.camera, width_px=320, height_px=240))
    print(f"scenario {scenario.name}: {seconds:g} s of simulation time in steps of {step_s * 1000:g} ms, "
          f"camera {scenario.camera.rate_hz:g} Hz, {len(scenario.people)} people")
    plain = run_once(scenario, render=False, seconds=seconds, step_s=step_s)
    images = run_once(scenario, render=True, seconds=seconds, step_s=step_s)
    print(f"  without images:        {plain:6.2f} s wall  -> {seconds / plain:6.1f}x real time")
    print(f"  with 320x240 images:   {images:6.2f} s wall  -> {seconds / images:6.1f}x real time")
    per_frame_ms = (images - plain) / (seconds * scenario.camera.rate_hz) * 1000
    return [
        Row("sim", "busy_room wall time per simulated s, 320x240 images", images / seconds, "s/s",
            plain / seconds, "without images", note=f"images add {per_frame_ms:.1f} ms per frame"),
    ]


if __name__ == "__main__":
    cli(run, __doc__)
