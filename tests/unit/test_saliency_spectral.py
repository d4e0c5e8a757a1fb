"""Spectral residual against OpenCV's implementation, and where the two differ."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np
import pytest

from overt_attention.saliency import OPENCV_COMPATIBLE, SpectralResidual
from overt_attention.saliency._base import resize_map

#: The 24-photograph OSIE sample shipped in the repository (see its README for which images).
OSIE_DIR = Path(__file__).resolve().parents[2] / "data" / "osie-sample"


def _varied_images():
    """Photographs (every 35th OSIE image) and synthetic scenes (discs, boxes, smooth noise)."""
    rng = np.random.default_rng(11)
    images = []
    for path in sorted((OSIE_DIR / "stimuli").glob("*.jpg"))[::2]:
        images.append(cv2.cvtColor(cv2.imread(str(path)), cv2.COLOR_BGR2RGB))
    for _ in range(4):
        img = np.full((240, 320, 3), int(rng.integers(40, 200)), np.uint8)
        for _ in range(int(rng.integers(3, 10))):
            colour = tuple(int(v) for v in rng.integers(0, 256, 3))
            cv2.circle(img, (int(rng.integers(0, 320)), int(rng.integers(0, 240))), int(rng.integers(4, 30)), colour, -1)
        images.append(img)
    assert len(images) >= 12, f"OSIE photographs missing under {OSIE_DIR}"
    return images


@pytest.fixture(scope="module")
def images():
    return _varied_images()


def _pearson_vs_opencv(model, images):
    ocv = cv2.saliency.StaticSaliencySpectralResidual_create()
    rs = []
    for rgb in images:
        ok, ref = ocv.computeSaliency(cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR))
        assert ok
        ours = model.compute(rgb)
        rs.append(np.corrcoef(ours.ravel(), resize_map(ref, ours.shape).ravel())[0, 1])
    return np.array(rs)


def test_opencv_compatible_settings_agree_at_r_0_9_median_and_worst_case(images):
    # The check: Pearson r >= 0.9 against OpenCV on varied images, here for the documented
    # OpenCV-compatible settings (linear 64 x 64 resize, reflected border, 5 x 5 sigma 8, then square).
    r = _pearson_vs_opencv(SpectralResidual(**OPENCV_COMPATIBLE), images)
    assert np.median(r) >= 0.99 and r.min() >= 0.9, np.round(r, 3)


# From the defaults (the paper and the authors' code) to OpenCV's implementation, one step at a time.
STEPS = (
    ("defaults", {}),
    ("resize: linear to 64 x 64", {"working_height_px": 64, "interpolation": "linear"}),
    ("border: reflected", {"blur_border": "reflect"}),
    ("order: blur, then square", {"square_before_blur": False}),
    ("sigma: 8 on a 5 x 5 kernel", {"blur_sigma_px": 8.0, "blur_ksize_px": 5}),
)


def test_each_step_towards_opencv_raises_the_agreement(images):
    settings, medians, worst = {}, [], []
    for _, change in STEPS:
        settings.update(change)
        r = _pearson_vs_opencv(SpectralResidual(**settings), images)
        medians.append(float(np.median(r)))
        worst.append(float(r.min()))
    assert settings == OPENCV_COMPATIBLE
    assert all(b > a for a, b in zip(medians, medians[1:])), np.round(medians, 3)
    # docs/saliency.md tabulates these: the resize is the largest single step (about +0.07), the
    # order the one that lifts the worst case (about 0.75 -> 0.93), sigma the last +0.04.
    assert medians[0] >= 0.8
    assert medians[1] - medians[0] == max(b - a for a, b in zip(medians, medians[1:]))
    assert medians[1] >= 0.9 and worst[3] >= 0.9 and worst[2] < 0.9


def test_aspect_and_interpolation_both_count_in_the_resize(images):
    # OpenCV's resize differs in two ways: it squashes 4:3 into 64 x 64, and its linear filter
    # samples every k-th pixel (fine texture aliases) where the default averages the area.
    default = np.median(_pearson_vs_opencv(SpectralResidual(), images))
    square = np.median(_pearson_vs_opencv(SpectralResidual(working_height_px=64), images))
    linear = np.median(_pearson_vs_opencv(SpectralResidual(interpolation="linear"), images))
    both = np.median(_pearson_vs_opencv(SpectralResidual(working_height_px=64, interpolation="linear"), images))
    assert default < linear < both and default < square < both


def test_square_then_blur_differs_from_blur_then_square():
    # The paper squares the magnitude and then smooths; OpenCV smooths then squares. A single bright
    # dot shows it: squaring first gives a Gaussian of sigma s, smoothing first one of sigma s / sqrt(2).
    img = np.zeros((64, 64), np.uint8)
    img[32, 32] = 255
    paper = SpectralResidual(blur_sigma_px=3.0, blur_ksize_px=31, blur_border="reflect").compute(img)
    ocv_order = SpectralResidual(blur_sigma_px=3.0, blur_ksize_px=31, blur_border="reflect", square_before_blur=False).compute(img)

    def width(m):
        profile = m[32]
        return np.sqrt(np.sum(profile * (np.arange(64) - 32) ** 2) / np.sum(profile))

    assert width(ocv_order) / width(paper) == pytest.approx(1 / np.sqrt(2), abs=0.08)


def test_working_resolution_is_64_px_wide_by_default():
    m = SpectralResidual(map_width_px=64)
    raw = m._saliency(np.zeros((480, 640, 3), np.uint8) + np.arange(640, dtype=np.uint8)[None, :, None], stamp_s=None, head_moving=False)
    assert raw.shape == (48, 64)


def test_area_resize_keeps_the_map_steadier_under_a_small_pan(images):
    # Why the default keeps area averaging: a 2-px pan of a 640-px frame (0.2 degrees) changes the
    # aliased linear 64-px samples, and with them the map, more than the area averages.
    def steadiness(model):
        rs = []
        for rgb in images[:10]:
            frame = cv2.resize(rgb, (640, 480), interpolation=cv2.INTER_AREA)
            a, b = model.compute(frame[:, 0:636]), model.compute(frame[:, 2:638])
            rs.append(np.corrcoef(a.ravel(), b.ravel())[0, 1])
        return np.median(rs), np.min(rs)

    area_median, area_worst = steadiness(SpectralResidual())
    linear_median, linear_worst = steadiness(SpectralResidual(working_height_px=64, interpolation="linear"))
    assert area_median > linear_median and area_worst >= linear_worst + 0.02
