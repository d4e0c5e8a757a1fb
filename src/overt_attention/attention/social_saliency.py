"""The social saliency map: faces weighted by proximity and the voice, on a float map of the image.

Why a map at all: D5.3 §3.6 picks the focus of attention by winner-take-all on a map of faces and
voices; the original built it as an 8-bit image read as float (defect D2: the head went to a
byte-shifted pixel, farther faces could win and the voice lost to faces). Here the map is float32
of the face image's size, ``(H, W)`` in (row, col) order, with

* each face's box filled with its weight ``1 / max(depth, 1 m)`` (closer is more salient, at most
  1.0), multiplied by its habituation factor; where boxes overlap the larger value stays;
* the voice, when its direction lies inside the image, as a vertical band (a voice has no
  elevation) of weight :data:`VOICE_WEIGHT` (more than any face), *added* to what lies under it,
  so the face of the person who speaks is the most salient spot of all.

A second ``int16`` map says which stimulus owns each pixel (a face index, :data:`VOICE_OWNER`, or
:data:`NO_OWNER`), so the winner is a stimulus, not only a pixel. Ties go to the first maximum in
row-major order (smaller row, then smaller column), as ``cv::minMaxLoc`` did.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional, Sequence, Tuple

import numpy as np

#: Saliency of a voice inside the field of view: above any face (faces weigh at most 1.0).
VOICE_WEIGHT = 2.0
#: Depth at and below which a face has the full weight 1.0.
FULL_WEIGHT_DEPTH_M = 1.0
#: Owner value of pixels no stimulus covers.
NO_OWNER = -1
#: Owner value of pixels only the voice band covers.
VOICE_OWNER = -2
#: Smallest box drawn for a face (pixels), so a face without a box size still occupies the map.
MIN_BOX_PX = 4.0


def proximity_weight(depth_m: float) -> float:
    """Weight of a face at ``depth_m``: 1 / max(depth, 1 m); closer faces are more salient."""
    if not np.isfinite(depth_m) or depth_m <= 0.0:
        raise ValueError(f"`depth_m` must be a positive distance in metres; got {depth_m!r}")
    return 1.0 / max(float(depth_m), FULL_WEIGHT_DEPTH_M)


@dataclass(frozen=True)
class MapFace:
    """A face as drawn on the map: box centre and size in pixels, and its salience."""

    x_px: float
    y_px: float
    width_px: float
    height_px: float
    salience: float


@dataclass(frozen=True)
class MapWinner:
    """The winner-take-all result: the stimulus, its salience and the winning pixel (x, y)."""

    owner: int
    """Index into the faces, or :data:`VOICE_OWNER`."""
    salience: float
    x_px: float
    y_px: float
    voice_under: bool
    """The voice band covers the winning pixel (a face that wins with it is the speaker)."""


def social_saliency_map(
    shape: Tuple[int, int], faces: Sequence[MapFace], *,
    voice_columns_px: Optional[Tuple[float, float]] = None, voice_salience: float = VOICE_WEIGHT,
) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Build the map.

    Args:
        shape: (H, W) of the face image, pixels.
        faces: the faces to draw; a box is clipped to the image.
        voice_columns_px: (x_left, x_right) of the voice band in continuous pixel coordinates, or
            ``None`` when there is no voice in view.
        voice_salience: the band's value (habituation may have lowered it).

    Returns:
        (salience float32 (H, W), owner int16 (H, W), voice bool (H, W) where the band lies).
    """
    height, width = int(shape[0]), int(shape[1])
    if height <= 0 or width <= 0:
        raise ValueError(f"`shape` must be (H, W) with both positive; got {shape!r}")
    salience = np.zeros((height, width), dtype=np.float32)
    owner = np.full((height, width), NO_OWNER, dtype=np.int16)
    for index, face in enumerate(faces):
        rows, cols = _box_slices(face, height, width)
        patch = salience[rows, cols]
        better = patch < np.float32(face.salience)
        patch[better] = np.float32(face.salience)
        owner[rows, cols][better] = index
    voice = np.zeros((height, width), dtype=bool)
    if voice_columns_px is not None:
        left = int(np.clip(np.floor(voice_columns_px[0]), 0, width))
        right = int(np.clip(np.ceil(voice_columns_px[1]), 0, width))
        if right > left:
            voice[:, left:right] = True
            band = salience[:, left:right]
            band += np.float32(voice_salience)
            band_owner = owner[:, left:right]
            band_owner[band_owner == NO_OWNER] = VOICE_OWNER
    return salience, owner, voice


def _box_slices(face: MapFace, height: int, width: int) -> Tuple[slice, slice]:
    half_w = max(face.width_px, MIN_BOX_PX) / 2.0
    half_h = max(face.height_px, MIN_BOX_PX) / 2.0
    left = int(np.clip(np.floor(face.x_px - half_w), 0, width - 1))
    right = int(np.clip(np.ceil(face.x_px + half_w), left + 1, width))
    top = int(np.clip(np.floor(face.y_px - half_h), 0, height - 1))
    bottom = int(np.clip(np.ceil(face.y_px + half_h), top + 1, height))
    return slice(top, bottom), slice(left, right)


def winner_take_all(salience: np.ndarray, owner: np.ndarray, voice: np.ndarray) -> Optional[MapWinner]:
    """The first maximum in row-major order; ``None`` when nothing is salient (an empty map)."""
    flat = int(np.argmax(salience))
    row, col = divmod(flat, salience.shape[1])
    value = float(salience[row, col])
    if value <= 0.0 or owner[row, col] == NO_OWNER:
        return None
    return MapWinner(int(owner[row, col]), value, col + 0.5, row + 0.5, bool(voice[row, col]))
