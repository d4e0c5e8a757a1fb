"""Spectral residual against OpenCV's implementation, and where the two differ."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np
import pytest

from overt_attention.saliency import SpectralResidual
from overt_attention.saliency._base import resize_map

OSIE_DIR = Path(__file__).resolve().parents[2].parent / "shared" / "data" / "osie-dev"


def _varied_images():
    """Photographs (every 35th OSIE image) and synthetic scenes (discs, boxes, smooth noise)."""
    rng = np.random.default_rng(11)
    images = []
    for path in sorted((OSIE_DIR / "stimuli").glob("*.jpg"))[::35]:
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


def test_identical_configuration_matches_opencv(images):
    # OpenCV: linear resize to 64 x 64, log, 3 x 3 mean (reflected border), blur 5 x 5 sigma 8, then square.
    same = SpectralResidual(
        working_height_px=64, interpolation="linear", blur_sigma_px=8.0, blur_ksize_px=5,
        square_before_blur=False, blur_border="reflect",
    )
    r = _pearson_vs_opencv(same, images)
    assert np.median(r) >= 0.99 and r.min() >= 0.95


def test_paper_smoothing_on_opencv_samples_agrees_at_r_0_9(images):
    # Same input samples as OpenCV, but the paper's order (square, then Gaussian sigma 2.5 with zero
    # padding, as in the authors' code): the smoothing choices alone keep r >= 0.9.
    paper_smoothing = SpectralResidual(working_height_px=64, interpolation="linear")
    r = _pearson_vs_opencv(paper_smoothing, images)
    assert np.median(r) >= 0.9


def test_antialiased_resampling_is_the_main_remaining_difference(images):
    # The default resizes with area averaging (as MATLAB's imresize does) and keeps the aspect ratio;
    # OpenCV's linear 64 x 64 resize samples every k-th pixel, so fine texture aliases into its map.
    default = _pearson_vs_opencv(SpectralResidual(), images)
    same_samples = _pearson_vs_opencv(SpectralResidual(working_height_px=64, interpolation="linear"), images)
    assert np.median(same_samples) - np.median(default) >= 0.05
    assert np.median(default) >= 0.7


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
