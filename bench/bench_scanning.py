#!/usr/bin/env python3
"""Time of the whole scanning step per camera frame at 320 x 240 and 640 x 480, on one core.

    .venv/bin/python bench/bench_scanning.py [--quick]

One step = ``AttentionController.step`` with a new image, two faces and the scanning mode active:
saliency (the configured model plus the motion channel), viewing rays, memory aging and
rendering, the face boxes, winner-take-all, and the motion layer's shift planning when a shift
is due. The mode analyses the image a shift is chosen from and otherwise at most one image
every ``ANALYSIS_PERIOD_S``: the step row is the median over the images analysed, the CPU row
the mean over every camera frame (what the node pays at 30 Hz). Ratios are against the saliency
model alone (static + motion) on every frame, measured in the same run, so the selection's own
cost is visible whatever the machine. The last column gives the CPU share of one core at the
camera's 30 Hz.
"""

from __future__ import annotations

import statistics
import time
from typing import List

import numpy as np

from _harness import Row, cli  # noqa: E402  (the bench folder is on sys.path; puts src first)
from bench_saliency import _natural_like  # noqa: E402

from overt_attention.settings.config import DEFAULT_CONFIG_PATH, load_config  # noqa: E402
from overt_attention.control.controller import AttentionController  # noqa: E402
from overt_attention.settings.keys.scanning import ScanningSettings  # noqa: E402
from overt_attention.modes.scanning import make_scan_saliency  # noqa: E402
from overt_attention.types import CameraFrame, Face, FaceFrame, JointStateSample, Percepts, RobotPose  # noqa: E402

SIZES = ((320, 240), (640, 480), (1280, 960))
MODEL = "spectralResidual"
CAMERA_RATE_HZ = 30.0


def _median_ms(samples: List[float]) -> float:
    return statistics.median(samples) * 1e3


def time_saliency(images: List[np.ndarray], settings: ScanningSettings, frames: int) -> float:
    model = make_scan_saliency(settings)
    samples = []
    for k in range(frames + 3):
        start = time.perf_counter()
        model.compute(images[k % len(images)], stamp_s=k / CAMERA_RATE_HZ)
        if k >= 3:
            samples.append(time.perf_counter() - start)
    return _median_ms(samples)


def time_scanning(images: List[np.ndarray], overrides: dict, frames: int) -> tuple:
    """(median step of the frames analysed, ms; mean CPU per frame over all frames, ms; shifts; frames analysed)."""
    config = load_config(DEFAULT_CONFIG_PATH, overrides)
    controller = AttentionController(config)
    h, w = images[0].shape[:2]
    faces = (Face("f001", 0.3 * w, 0.4 * h, 0.0, 0.08 * w, 0.08 * w), Face("f002", 0.7 * w, 0.35 * h, 2.5, 0.06 * w, 0.06 * w))
    controller.step(Percepts(joints=JointStateSample(0.0, -0.2, 0.0), pose=RobotPose(0.0, 0.0, 0.0, 0.0)), 0.0)
    controller.set_mode("scanning")
    samples, every, cpu_start, shifts, analysed = [], [], time.process_time(), 0, 0
    for k in range(1, frames + 4):
        now = k / CAMERA_RATE_HZ
        percepts = Percepts(
            joints=JointStateSample(now, -0.2, 0.0), pose=RobotPose(now, 0.0, 0.0, 0.0),
            image=CameraFrame(now, images[k % len(images)]), faces=FaceFrame(now, faces),
        )
        start = time.perf_counter()
        decision = controller.step(percepts, now)
        elapsed = time.perf_counter() - start
        shifts += decision.head is not None
        if k == 3:
            cpu_start = time.process_time()
        if k > 3:
            every.append(elapsed)
            if getattr(controller.active_mode, "analysed_s", None) == now:  # the mode starts on a tick
                samples.append(elapsed)
                analysed += 1
    cpu_s = time.process_time() - cpu_start
    return _median_ms(samples or every), cpu_s / frames * 1e3, shifts, analysed


def run(quick: bool) -> List[Row]:
    frames = 5 if quick else 300
    try:
        import cv2

        cv2.setNumThreads(1)
    except ImportError:  # pragma: no cover - OpenCV is a dependency
        pass
    overrides = {"saliencyModel": MODEL}
    settings = load_config(DEFAULT_CONFIG_PATH, overrides).scanning
    print(f"scanning step, saliencyModel={MODEL}, motion weight {settings.motion_weight:g}, {frames} frames per size")
    print(f"{'size':10s} {'saliency ms':>12s} {'step ms':>9s} {'ratio':>6s} {'cpu ms/frame':>13s} "
          f"{'core at 30 Hz':>14s} {'shifts':>7s} {'analysed':>9s}")
    print("-" * 88)
    rows = []
    for width, height in SIZES:
        images = [_natural_like(width, height, seed) for seed in range(4)]
        base_ms = time_saliency(images, settings, frames)
        step_ms, cpu_ms, shifts, analysed = time_scanning(images, overrides, frames)
        share = cpu_ms * CAMERA_RATE_HZ / 1e3 * 100.0
        print(f"{width}x{height:<6d} {base_ms:12.3f} {step_ms:9.3f} {step_ms / base_ms:6.2f} {cpu_ms:13.3f} "
              f"{share:13.1f}% {shifts:7d} {analysed:9d}")
        rows.append(Row("scanning", f"core step {width}x{height} (an image analysed)", step_ms, "ms", base_ms,
                        "saliency alone"))
        rows.append(Row("scanning", f"core CPU per camera frame {width}x{height}", cpu_ms, "ms", base_ms,
                        "saliency alone", note=f"{share:.1f} % of a core at 30 Hz; {analysed} of {frames} analysed"))
    return rows


if __name__ == "__main__":
    cli(run, __doc__)
