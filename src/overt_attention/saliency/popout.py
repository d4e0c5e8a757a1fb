"""Synthetic pop-out displays: one singleton among distractors (SID4VAM / visual-search style).

Each display is a jittered grid of items that differ from each other only in one feature, except
the singleton: brighter (``luminance``), larger (``size``), rotated (``orientation``) or of another
hue at the same luminance (``colour``, so a grey-level model cannot see it). A model "finds" the
singleton when the maximum of its map (the first winner of a winner-take-all) lies on it.
Randomness comes only from the ``rng`` passed in.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Tuple

import cv2
import numpy as np

POPOUT_KINDS = ("luminance", "size", "orientation", "colour")
"""The feature dimensions a singleton can differ in."""

_GREY_WEIGHTS = np.array([0.299, 0.587, 0.114])
"""ITU-R BT.601 luma weights (R, G, B), the ones ``cv2.COLOR_RGB2GRAY`` uses."""


@dataclass(frozen=True)
class PopoutTrial:
    """One display and where its items are.

    Attributes:
        image: ndarray of shape (H, W, 3), uint8 RGB.
        kind: one of :data:`POPOUT_KINDS`.
        target_rc: (row, col) of the singleton's centre, image pixels.
        distractors_rc: ndarray of shape (N, 2), (row, col) of every distractor's centre.
        spacing_px: grid spacing, image pixels.
    """

    image: np.ndarray
    kind: str
    target_rc: Tuple[float, float]
    distractors_rc: np.ndarray
    spacing_px: float


def _isoluminant_pair(rng: np.random.Generator, luma: float) -> Tuple[np.ndarray, np.ndarray]:
    """Two RGB colours of clearly different hue and the same BT.601 luma (to within 1 grey level)."""
    while True:
        hue_a = rng.uniform(0.0, 2.0 * np.pi)
        hue_b = hue_a + rng.uniform(0.6, 1.4) * np.pi  # 110-250 degrees apart on the hue circle
        cols = []
        for hue in (hue_a, hue_b):
            # A direction in the chroma plane orthogonal to the luma axis, then shifted to `luma`.
            d = np.array([np.cos(hue), np.cos(hue - 2.0944), np.cos(hue + 2.0944)])
            d -= _GREY_WEIGHTS @ d / (_GREY_WEIGHTS @ np.ones(3))
            limit = min((255 - luma) / d.max() if d.max() > 0 else np.inf, luma / -d.min() if d.min() < 0 else np.inf)
            cols.append(np.clip(np.round(luma + 0.9 * limit * d), 0, 255))
        a, b = cols
        if abs(_GREY_WEIGHTS @ a - _GREY_WEIGHTS @ b) <= 1.0 and np.abs(a - b).max() >= 60:
            return a, b


def _jittered_grid(h: int, w: int, n_rows: int, n_cols: int, rng: np.random.Generator) -> Tuple[np.ndarray, float]:
    """Item centres (N, 2) as (row, col) on a grid centred in the image, each jittered; and the spacing."""
    spacing = min(h / (n_rows + 0.5), w / (n_cols + 0.5))
    r0 = (h - spacing * (n_rows - 1)) / 2.0
    c0 = (w - spacing * (n_cols - 1)) / 2.0
    rr, cc = np.meshgrid(np.arange(n_rows), np.arange(n_cols), indexing="ij")
    centres = np.stack([r0 + rr.ravel() * spacing, c0 + cc.ravel() * spacing], axis=1)
    centres += rng.uniform(-0.12, 0.12, centres.shape) * spacing
    return centres, spacing


def make_popout_trial(
    kind: str,
    rng: np.random.Generator,
    *,
    shape: Tuple[int, int] = (240, 320),
    grid: Tuple[int, int] = (4, 5),
) -> PopoutTrial:
    """Draw one pop-out display.

    Args:
        kind: one of :data:`POPOUT_KINDS`.
        rng: the only source of randomness.
        shape: (H, W) of the image in pixels.
        grid: (rows, cols) of item positions; the singleton takes a random one.

    Returns:
        The display and its item positions.
    """
    if kind not in POPOUT_KINDS:
        raise ValueError(f"unknown pop-out `kind` {kind!r}; expected one of: {', '.join(POPOUT_KINDS)}")
    h, w = int(shape[0]), int(shape[1])
    centres, spacing = _jittered_grid(h, w, int(grid[0]), int(grid[1]), rng)
    target = int(rng.integers(len(centres)))

    background = float(rng.uniform(30, 90))
    image = np.empty((h, w, 3), np.float64)
    image[:] = background
    radius = spacing * rng.uniform(0.13, 0.18)
    base_level = background + rng.uniform(50, 80)
    theta0 = rng.uniform(0.0, np.pi)
    colour_a, colour_b = _isoluminant_pair(rng, base_level) if kind == "colour" else (None, None)

    for i, (r, c) in enumerate(centres):
        odd = i == target
        level = np.full(3, base_level)
        rad = radius
        if kind == "luminance" and odd:
            level = np.full(3, min(255.0, base_level + rng.uniform(90, 120)))
        elif kind == "size" and odd:
            rad = radius * 2.0
        elif kind == "colour":
            level = colour_b if odd else colour_a
        centre = (int(round(c * 16)), int(round(r * 16)))  # 4 fractional bits: sub-pixel placement
        if kind == "orientation":
            theta = theta0 + (np.pi / 2.0 if odd else 0.0)
            half_len, half_wid = spacing * 0.28, spacing * 0.05
            box = ((c, r), (2 * half_len, 2 * half_wid), np.degrees(theta))
            pts = np.round(cv2.boxPoints(box) * 16).astype(np.int32)
            cv2.fillConvexPoly(image, pts, tuple(float(v) for v in level), lineType=cv2.LINE_AA, shift=4)
        else:
            cv2.circle(image, centre, int(round(rad * 16)), tuple(float(v) for v in level), -1, cv2.LINE_AA, shift=4)
    image += rng.normal(0.0, 2.0, image.shape)  # sensor noise, so no model sees exact plateaus
    out = np.clip(np.round(image), 0, 255).astype(np.uint8)
    distractors = np.delete(centres, target, axis=0)
    return PopoutTrial(out, kind, (float(centres[target, 0]), float(centres[target, 1])), distractors, float(spacing))


def winner_rc(saliency: np.ndarray, image_shape: Tuple[int, int]) -> Tuple[float, float]:
    """(row, col) in image pixels of the map's maximum (the first winner-take-all winner)."""
    idx = int(np.argmax(saliency))
    row, col = divmod(idx, saliency.shape[1])
    sy = image_shape[0] / saliency.shape[0]
    sx = image_shape[1] / saliency.shape[1]
    return ((row + 0.5) * sy - 0.5, (col + 0.5) * sx - 0.5)


def singleton_found(saliency: np.ndarray, trial: PopoutTrial) -> bool:
    """True if the map's maximum is nearer the singleton than any distractor, within half a spacing."""
    r, c = winner_rc(saliency, trial.image.shape[:2])
    d_target = np.hypot(r - trial.target_rc[0], c - trial.target_rc[1])
    d_other = np.hypot(trial.distractors_rc[:, 0] - r, trial.distractors_rc[:, 1] - c).min()
    return bool(d_target < d_other and d_target <= 0.5 * trial.spacing_px)
