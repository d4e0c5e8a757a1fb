"""Seeking benchmark: simulated time to report success or failure per scenario, next to the original.

Each scenario runs in-process in simulation time: ``SimWorld`` (pybullet scene, face-detector
stand-in with its latency) and the ``AttentionController`` closed at 50 Hz. The original's
schedule (``original-node.md`` §3.8) is computed, not simulated: 17 head moves of 1 s, each
followed by a 3 s sleep, 4 base rotations each followed by a 4 s sleep, so failure comes after
at least 84 s, and the face stream is sampled once per 4 s step, so success is reported at the end
of the step in which the person is first seen.

Run: ``.venv/bin/python bench/bench_seeking.py [--quick]`` (needs ``make setup`` for the simulator
model; ``--quick`` runs one scenario). The rows compare simulated times with the original's.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Dict, List, Optional

import numpy as np

from _harness import Row, cli  # noqa: E402  (the bench folder is on sys.path)
from overt_attention.settings.config import DEFAULT_CONFIG_PATH, load_config
from overt_attention.control.controller import AttentionController
from overt_attention.perception.geometry import wrap_angle_rad
from overt_attention.sim.world import SimWorld
from overt_attention.types import CameraFrame, ModeStatus, Percepts

TICK_S = 0.02
SCENARIOS = ("person_behind", "empty_room", "seeking_facing_away", "seeking_far_person")

#: The original's schedule (original-node.md §3.8): per step a 1 s move and a 3 s sleep; per
#: rotation a 4 s sleep; 17 head moves and 4 rotations before failure.
ORIGINAL_STEP_S = 4.0
ORIGINAL_ROTATION_S = 4.0
ORIGINAL_FAILURE_S = 17 * ORIGINAL_STEP_S + 4 * ORIGINAL_ROTATION_S


@dataclass
class SeekRun:
    """The outcome of one simulated search."""

    status: ModeStatus
    result_s: Optional[float]
    heading_error_deg: float
    centre_error_deg: Optional[float]
    """Angle of the found person's face from the optical axis at the end (ground truth)."""
    wall_s: float


def run_seek(scenario: str, *, seed: int = 0, settle_s: float = 2.0, max_s: float = 60.0,
             overrides: Optional[Dict[str, str]] = None) -> SeekRun:
    """Seek in ``scenario`` until a result plus ``settle_s``, or ``max_s`` of simulated time."""
    config = load_config(DEFAULT_CONFIG_PATH, dict(overrides or {}))
    controller = AttentionController(config)
    started = time.perf_counter()
    with SimWorld.from_scenario(scenario, seed=seed) as world:
        size = world.scenario.camera
        image = CameraFrame(0.0, np.zeros((size.height_px, size.width_px, 3), dtype=np.uint8))
        start_heading = world.robot_pose().theta_rad
        faces = None
        t, result_s, status = 0.0, None, ModeStatus.IDLE
        step = 0
        while t <= max_s and (result_s is None or t < result_s + settle_s):
            world.step(t)
            for frame in world.poll_faces(t):
                faces = frame
            if step == 1:
                assert controller.set_mode("seek").success
            percepts = Percepts(joints=world.joint_state(), pose=world.robot_pose(), faces=faces, image=image)
            decision = controller.step(percepts, t)
            world.apply_decision(decision, t)
            status = decision.status
            if result_s is None and status in (ModeStatus.SUCCESS, ModeStatus.FAILURE):
                result_s = t
            step += 1
            t = round(step * TICK_S, 9)
        truth = world.ground_truth(world.now_s)
        centre = None
        if status is ModeStatus.SUCCESS:
            centre = min(math.degrees(p.angle_from_axis_rad) for p in truth.people)
        heading_error = math.degrees(wrap_angle_rad(truth.robot.theta_rad - start_heading))
    # The request is made at the second tick: times count from there.
    return SeekRun(status, None if result_s is None else result_s - TICK_S, heading_error, centre,
                   time.perf_counter() - started)


def original_success_s(first_seen_step: int) -> float:
    """The original's report time for a person first visible at head move ``first_seen_step`` (1-based).

    The face stream is read between steps, so the report comes at the end of that step, plus the
    rotation sleeps before it (a rotation precedes steps 6, 10, 14).
    """
    rotations = sum(1 for s in (6, 10, 14) if s <= first_seen_step)
    return first_seen_step * ORIGINAL_STEP_S + rotations * ORIGINAL_ROTATION_S


def run(quick: bool) -> List[Row]:
    # person_behind (135 deg): the original's first view is step 8 (+40 deg after the first
    # rotation: 130 deg, the person 5 deg off the axis); the others never succeed.
    original = {"person_behind": ("success", original_success_s(8)), "empty_room": ("failure", ORIGINAL_FAILURE_S),
                "seeking_facing_away": ("failure", ORIGINAL_FAILURE_S),
                "seeking_far_person": ("failure", ORIGINAL_FAILURE_S)}
    print(f"{'scenario':22s} {'result':8s} {'time s':>7s} {'original s':>10s} {'ratio':>6s} "
          f"{'heading err deg':>15s} {'centre err deg':>14s} {'wall s':>6s}")
    rows = []
    for name in SCENARIOS[:1] if quick else SCENARIOS:
        run = run_seek(name, seed=0)
        kind, original_s = original[name]
        ratio = original_s / run.result_s if run.result_s else float("nan")
        centre = f"{run.centre_error_deg:.2f}" if run.centre_error_deg is not None else "-"
        result = f"{run.result_s:.2f}" if run.result_s is not None else "none"
        print(f"{name:22s} {run.status.value:8s} {result:>7s} {'>= ' if kind == 'failure' else ''}{original_s:>7.0f} "
              f"{ratio:6.2f} {run.heading_error_deg:15.2f} {centre:>14s} {run.wall_s:6.1f}")
        rows.append(Row("seeking", f"{name}: {run.status.value} after (simulated)", run.result_s or float("nan"), "s",
                        original_s, f"original{' at least' if kind == 'failure' else ''}"))
    return rows


if __name__ == "__main__":
    cli(run, __doc__)
