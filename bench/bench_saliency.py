#!/usr/bin/env python3
"""Time per frame of every saliency model at 320 x 240 and 640 x 480, on one core.

    .venv/bin/python bench/bench_saliency.py [--quick]

Ratios are against OpenCV's spectral residual measured in the same run (the absolute times depend
on the machine; the ratios travel better). The models take turns frame by frame, so a burst of
other work falls on all of them alike. The last lines give the CPU share of one core that the
default model needs at the camera's 30 Hz, alone and with the motion channel.
"""

from __future__ import annotations

import statistics
import time
from typing import Callable, Dict, List

import cv2
import numpy as np

from _harness import Row, cli  # noqa: E402  (the bench folder is on sys.path; puts src first)
from overt_attention.saliency import DEFAULT_MODEL, CombinedSaliency, MotionSaliency, make_saliency_model  # noqa: E402

SIZES = ((320, 240), (640, 480))
CAMERA_RATE_HZ = 30.0
#: The default model may cost at most this many times the grey spectral residual per frame.
COST_RATIO_MAX = 3.0


def _natural_like(width: int, height: int, seed: int) -> np.ndarray:
    """A 1/f-spectrum colour texture with a few objects: a stand-in for a camera frame."""
    rng = np.random.default_rng(seed)
    fy = np.fft.fftfreq(height)[:, None]
    fx = np.fft.fftfreq(width)[None, :]
    amp = 1.0 / np.maximum(np.hypot(fx, fy), 1.0 / max(width, height))
    chans = [np.real(np.fft.ifft2(amp * np.exp(2j * np.pi * rng.random((height, width))))) for _ in range(3)]
    img = np.stack(chans, axis=2)
    img = (img - img.min()) / (img.max() - img.min()) * 200 + 20
    for _ in range(5):
        c = (int(rng.integers(0, width)), int(rng.integers(0, height)))
        cv2.circle(img, c, int(rng.integers(5, height // 8)), tuple(float(v) for v in rng.integers(0, 256, 3)), -1)
    return img.astype(np.uint8)


def _time_interleaved_ms(models: Dict[str, Callable[[np.ndarray], object]], frames: list,
                         repeats: Dict[str, int]) -> Dict[str, float]:
    """Median wall time per call of each model, the models taking turns frame by frame: a burst of
    other work on a shared machine then falls on all of them alike instead of on one model's block
    (the ratios between models are this benchmark's targets)."""
    for fn in models.values():
        for f in frames[:3]:
            fn(f)  # warm-up
    samples: Dict[str, List[float]] = {name: [] for name in models}
    for i in range(max(repeats.values())):
        for name, fn in models.items():
            if i >= repeats[name]:
                continue
            start = time.perf_counter()
            fn(frames[i % len(frames)])
            samples[name].append((time.perf_counter() - start) * 1e3)
    return {name: statistics.median(values) for name, values in samples.items()}


def run(quick: bool) -> List[Row]:
    frames_per_model = 4 if quick else 200
    cv2.setNumThreads(1)

    ocv_sr = cv2.saliency.StaticSaliencySpectralResidual_create()
    models: Dict[str, Callable[[np.ndarray], object]] = {
        "opencv SR (baseline)": lambda img: ocv_sr.computeSaliency(img),
    }
    for name in ("spectralResidual", "colourSpectralResidual", "fineGrained", "ittiKoch", "aim"):
        models[name] = make_saliency_model(name).compute
    combined = CombinedSaliency(make_saliency_model(DEFAULT_MODEL), MotionSaliency())
    stamp = [0.0]

    def _combined(img: np.ndarray) -> object:
        stamp[0] += 1.0 / CAMERA_RATE_HZ
        return combined.compute(img, stamp_s=stamp[0])

    models[f"{DEFAULT_MODEL}+motion"] = _combined

    results: Dict[str, Dict[tuple, float]] = {name: {} for name in models}
    for size in SIZES:
        frames = [_natural_like(size[0], size[1], seed) for seed in range(8)]
        repeats = {name: max(2 if quick else 20, frames_per_model // (4 if name in ("fineGrained", "aim", "ittiKoch") else 1))
                   for name in models}
        for name, median_ms in _time_interleaved_ms(models, frames, repeats).items():
            results[name][size] = median_ms

    header = f"{'model':32s}" + "".join(f"{f'{w}x{h} ms':>14s}{'ratio':>8s}" for w, h in SIZES)
    print(header)
    print("-" * len(header))
    base = results["opencv SR (baseline)"]
    for name, per in results.items():
        row = f"{name:32s}" + "".join(f"{per[s]:14.3f}{per[s] / base[s]:8.2f}" for s in SIZES)
        print(row)
    rows = []
    for name in dict.fromkeys(("spectralResidual", DEFAULT_MODEL, f"{DEFAULT_MODEL}+motion")):
        for s in SIZES:
            rows.append(Row("saliency", f"{name} {s[0]}x{s[1]}", results[name][s], "ms",
                            base[s], "OpenCV spectral residual"))
    if DEFAULT_MODEL != "spectralResidual":
        # The default's cost against the grey spectral residual it replaced (scanning's CPU budget).
        for s in SIZES:
            rows.append(Row("saliency", f"{DEFAULT_MODEL} vs spectralResidual {s[0]}x{s[1]}", results[DEFAULT_MODEL][s], "ms",
                            results["spectralResidual"][s], "spectralResidual", target_max=COST_RATIO_MAX, target_on="ratio"))
    return rows


if __name__ == "__main__":
    cli(run, __doc__)
