#!/usr/bin/env python3
"""How fast the simulated world runs relative to real time, without images and with 320 x 240 images.

Usage::

    python bench/bench_sim.py [--scenario busy_room] [--seconds 10] [--step-s 0.005]

Steps a :class:`SimWorld` through ``--seconds`` of simulation time in steps of ``--step-s`` (the
ROS node's default), with the head following a goal and the base turning, as the simulator node
does: once without rendering (plants, people, face detector on every camera frame, sound) and once
rendering every camera frame at 320 x 240. It prints simulation seconds per wall second (the
real-time factor; > 1 is faster than real time) and, as the baseline measured in the same run,
the ratio of the two runs' wall times.
"""

from __future__ import annotations

import argparse
import sys
import time
from dataclasses import replace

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


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", default="busy_room")
    parser.add_argument("--seconds", type=float, default=10.0, help="simulation time per run (s)")
    parser.add_argument("--step-s", type=float, default=0.005, help="simulation step (s)")
    args = parser.parse_args(argv)
    scenario = load_scenario(args.scenario)
    scenario = replace(scenario, camera=replace(scenario.camera, width_px=320, height_px=240))
    print(f"scenario {scenario.name}: {args.seconds:g} s of simulation time in steps of {args.step_s * 1000:g} ms, "
          f"camera {scenario.camera.rate_hz:g} Hz, {len(scenario.people)} people")
    plain = run_once(scenario, render=False, seconds=args.seconds, step_s=args.step_s)
    images = run_once(scenario, render=True, seconds=args.seconds, step_s=args.step_s)
    print(f"  without images:        {plain:6.2f} s wall  -> {args.seconds / plain:6.1f}x real time")
    print(f"  with 320x240 images:   {images:6.2f} s wall  -> {args.seconds / images:6.1f}x real time")
    print(f"  images cost {images / plain:.1f}x the wall time of the run without them "
          f"({(images - plain) / (args.seconds * scenario.camera.rate_hz) * 1000:.1f} ms per frame)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
