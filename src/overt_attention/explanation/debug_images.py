"""The three debug images, drawn from plain data (no ROS): what the robot sees, and why it looks there.

* :func:`render_camera`: the camera image with the focus of attention, the faces with their
  scores (the chosen one highlighted), the voice direction, and the mode and status;
* :func:`render_saliency`: the bottom-up saliency map, as a colour map;
* :func:`render_attention`: the map the winner is taken from, with habituation (blue) and
  inhibition of return (red) over it and the winner marked.

All take and return ``(H, W, 3)`` uint8 RGB arrays. The ROS shell publishes them on
``/overtAttention/debug/*``; the same functions serve the verbose mode's windows and the tests.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional, Sequence, Tuple

import cv2
import numpy as np

#: Colours (RGB). The focus is green so it stands out on skin, walls and the saliency colour map.
FOCUS_RGB = (0, 255, 0)
FACE_RGB = (255, 200, 0)
CHOSEN_FACE_RGB = (255, 0, 255)
VOICE_RGB = (0, 200, 255)
TEXT_RGB = (255, 255, 255)
HABITUATION_RGB = (40, 90, 255)
INHIBITED_RGB = (255, 30, 30)
FOCUS_RADIUS_PX = 12
#: Maps are drawn at least this wide, so a 64-pixel map is readable in rqt_image_view.
MIN_MAP_WIDTH_PX = 320


@dataclass(frozen=True)
class FaceMark:
    """A face on the camera image: its box centre and size (pixels), its label and its score."""

    x_px: float
    y_px: float
    width_px: float
    height_px: float
    label: str
    score: float = math.nan
    chosen: bool = False


@dataclass(frozen=True)
class CameraOverlay:
    """What is drawn over the camera image.

    ``focus_px`` is where the core aims, projected into this image (None: outside it or no target);
    ``voice_x_px`` the image column of the voice direction (None: no voice, or outside the view),
    ``voice_azimuth_deg`` its angle, written beside it.
    """

    mode: str
    status: str
    focus_px: Optional[Tuple[float, float]] = None
    faces: Tuple[FaceMark, ...] = ()
    voice_x_px: Optional[float] = None
    voice_azimuth_deg: Optional[float] = None
    note: str = ""


def _as_rgb(pixels: np.ndarray) -> np.ndarray:
    image = np.asarray(pixels)
    if image.ndim == 2:
        image = np.repeat(image[:, :, None], 3, axis=2)
    if image.ndim != 3 or image.shape[2] != 3:
        raise ValueError(f"expected an (H, W) or (H, W, 3) image; got shape {image.shape}")
    if image.dtype != np.uint8:
        image = np.clip(image, 0, 255).astype(np.uint8)
    return np.ascontiguousarray(image).copy()


def _point(x: float, y: float) -> Tuple[int, int]:
    """The integer pixel of a continuous (x, y) point (the pixel whose square holds it)."""
    return int(math.floor(x)), int(math.floor(y))


def _text(image: np.ndarray, text: str, origin: Tuple[int, int], scale: float = 0.45) -> None:
    """White text on a dark box, readable on any background (an outline would drift: Hershey
    glyphs advance further at a greater thickness)."""
    (width, height), baseline = cv2.getTextSize(text, cv2.FONT_HERSHEY_SIMPLEX, scale, 1)
    x, y = origin
    cv2.rectangle(image, (x - 2, y - height - 2), (x + width + 2, y + baseline), (0, 0, 0), -1)
    cv2.putText(image, text, origin, cv2.FONT_HERSHEY_SIMPLEX, scale, TEXT_RGB, 1, cv2.LINE_AA)


def draw_focus(image: np.ndarray, x_px: float, y_px: float, radius_px: int = FOCUS_RADIUS_PX,
               colour: Tuple[int, int, int] = FOCUS_RGB) -> None:
    """A ring with a cross through it, centred on the pixel that holds (x, y)."""
    centre = _point(x_px, y_px)
    cv2.circle(image, centre, radius_px, colour, 2, cv2.LINE_8)
    arm = radius_px + radius_px // 2
    cv2.line(image, (centre[0] - arm, centre[1]), (centre[0] - radius_px // 2, centre[1]), colour, 2)
    cv2.line(image, (centre[0] + radius_px // 2, centre[1]), (centre[0] + arm, centre[1]), colour, 2)
    cv2.line(image, (centre[0], centre[1] - arm), (centre[0], centre[1] - radius_px // 2), colour, 2)
    cv2.line(image, (centre[0], centre[1] + radius_px // 2), (centre[0], centre[1] + arm), colour, 2)


def _draw_face(image: np.ndarray, face: FaceMark) -> None:
    half_w = max(face.width_px, 8.0) / 2.0
    half_h = max(face.height_px, 8.0) / 2.0
    colour = CHOSEN_FACE_RGB if face.chosen else FACE_RGB
    top_left = _point(face.x_px - half_w, face.y_px - half_h)
    bottom_right = _point(face.x_px + half_w, face.y_px + half_h)
    cv2.rectangle(image, top_left, bottom_right, colour, 3 if face.chosen else 1)
    label = face.label if math.isnan(face.score) else f"{face.label} {face.score:.2f}"
    _text(image, label, (top_left[0], max(top_left[1] - 4, 12)))


def _draw_voice(image: np.ndarray, x_px: float, azimuth_deg: Optional[float]) -> None:
    column = _point(x_px, 0.0)[0]
    height = image.shape[0]
    for y in range(0, height, 12):  # a dashed vertical line: the voice's direction
        cv2.line(image, (column, y), (column, min(y + 6, height - 1)), VOICE_RGB, 2)
    label = "voice" if azimuth_deg is None else f"voice {azimuth_deg:+.0f} deg"
    _text(image, label, (min(column + 4, image.shape[1] - 90), height - 24))


def render_camera(pixels: np.ndarray, overlay: CameraOverlay) -> np.ndarray:
    """The camera image with the overlay drawn (a new array; the input is not changed)."""
    image = _as_rgb(pixels)
    for face in overlay.faces:
        _draw_face(image, face)
    if overlay.voice_x_px is not None and 0.0 <= overlay.voice_x_px < image.shape[1]:
        _draw_voice(image, overlay.voice_x_px, overlay.voice_azimuth_deg)
    if overlay.focus_px is not None:
        x, y = overlay.focus_px
        if math.isfinite(x) and math.isfinite(y):
            draw_focus(image, x, y)
    _text(image, f"mode {overlay.mode}  status {overlay.status}", (6, 16))
    if overlay.note:
        _text(image, overlay.note, (6, image.shape[0] - 8))
    return image


def _normalised(values: np.ndarray) -> np.ndarray:
    """``values`` scaled to [0, 1] by their finite range; a flat or empty map gives zeros."""
    array = np.asarray(values, dtype=float)
    finite = np.isfinite(array)
    out = np.zeros(array.shape, dtype=float)
    if not finite.any():
        return out
    low, high = float(array[finite].min()), float(array[finite].max())
    if high > low:
        out[finite] = (array[finite] - low) / (high - low)
    return out


def _display_size(shape: Sequence[int], min_width_px: int) -> Tuple[int, int]:
    rows, cols = int(shape[0]), int(shape[1])
    factor = max(1, int(math.ceil(min_width_px / max(cols, 1))))
    return cols * factor, rows * factor


def _upscale(image: np.ndarray, size: Tuple[int, int]) -> np.ndarray:
    if (image.shape[1], image.shape[0]) == size:
        return image
    return cv2.resize(image, size, interpolation=cv2.INTER_NEAREST)


def _map_point(x_px: float, y_px: float, shape: Sequence[int], size: Tuple[int, int]) -> Tuple[float, float]:
    """A map pixel coordinate in the upscaled image's pixels."""
    return x_px * size[0] / shape[1], y_px * size[1] / shape[0]


def render_saliency(saliency: np.ndarray, *, winner_px: Optional[Tuple[float, float]] = None,
                    min_width_px: int = MIN_MAP_WIDTH_PX) -> np.ndarray:
    """The saliency map as a colour map (dark: low, bright yellow: high), the winner ringed."""
    array = np.asarray(saliency, dtype=float)
    if array.ndim != 2 or array.size == 0:
        raise ValueError(f"expected a non-empty (H, W) map; got shape {array.shape}")
    grey = (_normalised(array) * 255.0).astype(np.uint8)
    coloured = cv2.cvtColor(cv2.applyColorMap(grey, cv2.COLORMAP_INFERNO), cv2.COLOR_BGR2RGB)
    size = _display_size(array.shape, min_width_px)
    image = np.ascontiguousarray(_upscale(coloured, size))
    if winner_px is not None:
        draw_focus(image, *_map_point(winner_px[0], winner_px[1], array.shape, size))
    return image


def render_attention(attention: np.ndarray, *, habituation: Optional[np.ndarray] = None,
                     inhibited: Optional[np.ndarray] = None, winner_px: Optional[Tuple[float, float]] = None,
                     min_width_px: int = MIN_MAP_WIDTH_PX) -> np.ndarray:
    """The attention map in grey, habituation tinting it blue by its strength, inhibited places red.

    ``habituation`` is the salience subtracted (same shape, ≥ 0); ``inhibited`` a boolean mask of
    the places inhibition of return blocks; ``winner_px`` the winner in map pixels (x, y).
    """
    array = np.asarray(attention, dtype=float)
    if array.ndim != 2 or array.size == 0:
        raise ValueError(f"expected a non-empty (H, W) map; got shape {array.shape}")
    grey = _normalised(array)
    rgb = np.repeat(grey[:, :, None], 3, axis=2) * 0.8
    if habituation is not None:
        strength = np.clip(_normalised(np.maximum(np.asarray(habituation, dtype=float), 0.0)), 0.0, 1.0)
        strength = np.where(np.asarray(habituation) > 0, np.maximum(strength, 0.35), 0.0)[:, :, None]
        rgb = rgb * (1.0 - strength) + np.array(HABITUATION_RGB, dtype=float)[None, None, :] / 255.0 * strength
    if inhibited is not None:
        mask = np.asarray(inhibited, dtype=bool)
        rgb[mask] = 0.25 * rgb[mask] + 0.75 * np.array(INHIBITED_RGB, dtype=float) / 255.0
    image = np.clip(rgb * 255.0, 0, 255).astype(np.uint8)
    size = _display_size(array.shape, min_width_px)
    image = np.ascontiguousarray(_upscale(image, size))
    if winner_px is not None:
        draw_focus(image, *_map_point(winner_px[0], winner_px[1], array.shape, size))
    return image


def focus_in_image(dyaw_rad: float, dpitch_rad: float, camera) -> Optional[Tuple[float, float]]:
    """The pixel of a gaze target seen at (dyaw, dpitch) from the camera's axis, or None outside.

    ``camera`` is a :class:`~overt_attention.perception.geometry.CameraModel` at the image's resolution.
    """
    x, y = camera.angles_to_pixel(dyaw_rad, dpitch_rad)
    if not (math.isfinite(x) and math.isfinite(y)) or not camera.contains(x, y):
        return None
    return float(x), float(y)
