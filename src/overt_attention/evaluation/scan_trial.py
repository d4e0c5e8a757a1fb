"""A scanning trial in a synthetic scene: the real controller and motion layer, a simulated head.

Why here and not in a test: the coverage tests, the documentation's figures and anyone checking a
change to scanning run the same trial, so the numbers in ``docs/saliency.md`` come from the code the
tests run. Each camera frame is rendered from the head pose and base heading of the moment
(:func:`overt_attention.evaluation.coverage.render_scene`), so objects stay put in the world while the head
moves; a person's face is reported by an ideal detector when its centre is in the image.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Dict, List, Optional, Tuple

import numpy as np

from ..settings.config import DEFAULT_CONFIG_PATH, load_config
from ..control.controller import AttentionController
from .coverage import CoverageReport, Scene, coverage_report, faces_in_view, render_scene
from ..attention.object_attention import ObjectAttentionSettings
from ..sim.plants import HeadPlant
from ..types import CameraFrame, Face, FaceFrame, HeadPose, Percepts, RobotPose

DEFAULT_IMAGE_SIZE_PX = (160, 120)
DEFAULT_CAMERA_RATE_HZ = 15.0


@dataclass(frozen=True)
class ScanTrialResult:
    """The fixations of one trial (world yaw, pitch in degrees, in shift order) and their score."""

    fixations_deg: Tuple[Tuple[float, float], ...]
    report: CoverageReport
    head_goals: Tuple[HeadPose, ...]


def run_scan_trial(
    scene: Scene,
    *,
    n_fixations: Optional[int] = None,
    max_seconds: float = 40.0,
    camera_rate_hz: float = DEFAULT_CAMERA_RATE_HZ,
    image_size_px: Tuple[int, int] = DEFAULT_IMAGE_SIZE_PX,
    heading_rad: float = 0.0,
    overrides: Optional[Dict[str, str]] = None,
    noise_seed: int = 0,
    object_settings: Optional[ObjectAttentionSettings] = None,
) -> ScanTrialResult:
    """Scan ``scene`` until ``n_fixations`` gaze shifts (default 2 N) or ``max_seconds`` have passed.

    ``overrides`` are configuration keys (as strings) applied over the shipped defaults.
    """
    wanted = 2 * scene.n_objects if n_fixations is None else int(n_fixations)
    config = load_config(DEFAULT_CONFIG_PATH, dict(overrides or {}))
    controller = AttentionController(config)
    camera = controller.resolver.camera_model(*image_size_px)
    plant = HeadPlant(initial=HeadPose(pitch_rad=-0.2, yaw_rad=0.0))
    rng = np.random.default_rng(noise_seed)
    dt = 1.0 / camera_rate_hz
    now_s = 0.0
    pose = RobotPose(0.0, 0.0, 0.0, heading_rad)

    def tick(image: bool) -> None:
        joints = plant.step(now_s)
        frame = faces = None
        if image:
            pixels = render_scene(scene, camera, joints.pose, heading_rad, rng=rng)
            frame = CameraFrame(now_s, pixels)
            boxes = faces_in_view(scene, camera, joints.pose, heading_rad)
            faces = FaceFrame(now_s, tuple(Face(b.name, b.x_px, b.y_px, 0.0, b.width_px, b.height_px)
                                           for b in boxes)) if boxes else None
        percepts = Percepts(joints=joints, pose=RobotPose(now_s, pose.x_m, pose.y_m, heading_rad), image=frame,
                            faces=faces)
        decision = controller.step(percepts, now_s)
        if decision.head is not None:
            plant.set_trajectory(decision.head)

    tick(False)  # the disabled mode's first tick
    if not controller.set_mode("scanning").success:
        raise RuntimeError("the controller refused scanning mode")
    shifts: list = []
    while now_s < max_seconds and len(shifts) < wanted:
        now_s += dt
        tick(True)
        mode = controller.active_mode
        if object_settings is not None and hasattr(mode, "object_settings"):
            mode.object_settings = object_settings
        shifts = getattr(mode, "shifts", shifts)  # the mode switches on this tick
    shifts = list(shifts)[:wanted]  # the mode keeps a bounded deque
    fixations = tuple((math.degrees(s.yaw_world_rad), math.degrees(s.pitch_rad)) for s in shifts)
    return ScanTrialResult(fixations, coverage_report(scene.objects, fixations), tuple(s.goal for s in shifts))


def summarise(results: List[ScanTrialResult]) -> Dict[str, float]:
    """Mean covered fraction, the worst trial's, the revisit share and the on-object share over trials."""
    reports = [r.report for r in results]
    fixations = sum(len(r.visited) for r in reports)
    counted = sum(r.counted_fixations for r in reports)
    return {
        "trials": float(len(reports)),
        "covered_mean": float(np.mean([r.covered_fraction for r in reports])),
        "covered_min": float(np.min([r.covered_fraction for r in reports])),
        "revisit_fraction": sum(r.revisits_before_cover for r in reports) / counted if counted else 0.0,
        "hit_fraction": sum(sum(1 for v in r.visited if v is not None) for r in reports) / fixations if fixations else 0.0,
        "distance_p90_deg": float(np.percentile([d for r in reports for d in r.distances_deg], 90)) if fixations else 0.0,
    }
