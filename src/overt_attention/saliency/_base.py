"""The saliency-model interface and the input checks every model shares.

Conventions, written down once:

* ``image`` is an ``(H, W, 3)`` RGB array (channel order R, G, B, as a camera driver delivers it, not
  OpenCV's BGR) or an ``(H, W)`` grey array, of dtype ``uint8`` (0..255), ``uint16`` (0..65535) or
  float (``float32``/``float64``, values in [0, 1]). Inputs are never modified.
* Every model returns a ``float32`` map of shape ``(h, w)`` with values in [0, 1], at the *working
  size*: ``w = map_width_px`` (default :data:`DEFAULT_MAP_WIDTH_PX`) and ``h = round(H * w / W)``, so
  the aspect ratio of the camera image is kept. Map pixel ``(row, col)`` covers the image pixels around
  ``((row + 0.5) * H / h - 0.5, (col + 0.5) * W / w - 0.5)``.
* A map with no structure (a constant image, no motion) is all zeros, never amplified noise.
"""

from __future__ import annotations

import abc
import contextlib
import contextvars
from typing import Dict, Iterator, Optional, Tuple

import cv2
import numpy as np

DEFAULT_MAP_WIDTH_PX = 64
"""Width of every model's output map: the spectral-residual model's own working width (Hou & Zhang 2007)."""

MIN_IMAGE_SIDE_PX = 8
"""Smallest image side accepted: below this no model has a meaningful neighbourhood."""

_ACCEPTED_DTYPES = (np.uint8, np.uint16, np.float32, np.float64)


def check_image(image: object, *, name: str = "image") -> np.ndarray:
    """Validate a camera image and return it unchanged (as an ndarray view).

    Args:
        image: candidate image, ndarray of shape (H, W, 3) RGB or (H, W) grey.
        name: parameter name used in error messages.

    Returns:
        The same array (not a copy).

    Raises:
        TypeError: if ``image`` is not an ndarray or has an unsupported dtype.
        ValueError: if the shape is not (H, W) or (H, W, 3), a side is below 8 px, or float values
            are non-finite or outside [0, 1].
    """
    if not isinstance(image, np.ndarray):
        raise TypeError(
            f"`{name}` must be a numpy ndarray of shape (H, W, 3) RGB or (H, W) grey; "
            f"got {type(image).__name__}"
        )
    if image.dtype.type not in _ACCEPTED_DTYPES:
        raise TypeError(
            f"dtype of `{name}` must be one of uint8, uint16, float32, float64; got {image.dtype}"
        )
    if image.ndim == 3 and image.shape[2] == 1:
        pass  # a grey image with a channel axis, accepted and squeezed later
    elif not (image.ndim == 2 or (image.ndim == 3 and image.shape[2] == 3)):
        raise ValueError(
            f"`{name}` must have shape (H, W, 3) RGB or (H, W) grey; got shape {image.shape}"
            + (" (RGBA? drop the alpha channel)" if image.ndim == 3 and image.shape[2] == 4 else "")
        )
    if min(image.shape[:2]) < MIN_IMAGE_SIDE_PX:
        raise ValueError(
            f"`{name}` must be at least {MIN_IMAGE_SIDE_PX}x{MIN_IMAGE_SIDE_PX} px; got shape {image.shape}"
        )
    if image.dtype.kind == "f":
        lo, hi = float(np.min(image)), float(np.max(image))
        if not (np.isfinite(lo) and np.isfinite(hi)):
            raise ValueError(f"`{name}` contains NaN or infinite values")
        if lo < 0.0 or hi > 1.0:
            raise ValueError(
                f"float `{name}` must have values in [0, 1]; got range [{lo:.4g}, {hi:.4g}] "
                "(0..255 data? pass it as uint8)"
            )
    return image


def check_positive_int(value: object, *, name: str, minimum: int = 1) -> int:
    """Return ``value`` as an int, or raise naming the parameter, the range and the value."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or int(value) < minimum:
        raise ValueError(f"`{name}` must be an integer >= {minimum}; got {value!r}")
    return int(value)


def check_non_negative(value: object, *, name: str) -> float:
    """Return ``value`` as a float, or raise naming the parameter and the value."""
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise ValueError(f"`{name}` must be a number >= 0; got {value!r}")
    out = float(value)
    if not np.isfinite(out) or out < 0.0:
        raise ValueError(f"`{name}` must be a finite number >= 0; got {value!r}")
    return out


def to_float(image: np.ndarray) -> np.ndarray:
    """Return a new float32 copy of a checked image with values in [0, 1] (channel axis squeezed)."""
    if image.ndim == 3 and image.shape[2] == 1:
        image = image[:, :, 0]
    if image.dtype == np.uint8:
        return image.astype(np.float32) * np.float32(1.0 / 255.0)
    if image.dtype == np.uint16:
        return image.astype(np.float32) * np.float32(1.0 / 65535.0)
    return image.astype(np.float32)  # astype copies, so the caller's array is never touched


def to_grey(image: np.ndarray) -> np.ndarray:
    """Return a float32 grey copy in [0, 1] of a checked RGB or grey image (ITU-R BT.601 weights)."""
    img = to_float(image)
    if img.ndim == 3:
        return cv2.cvtColor(img, cv2.COLOR_RGB2GRAY)
    return img


_SHARED_RESIZES: "contextvars.ContextVar[Optional[Dict[tuple, np.ndarray]]]" = contextvars.ContextVar(
    "shared_resizes", default=None)


@contextlib.contextmanager
def shared_resizes() -> Iterator[None]:
    """Within this block, :func:`resize` of one image to one size is done once and shared.

    For the channels of one frame (:class:`CombinedSaliency`): each used to shrink the full camera
    image itself, the costliest step of a scanning frame. The result is shared, so a consumer must
    not change it in place (every one copies: ``to_grey``, ``to_float``).
    """
    token = _SHARED_RESIZES.set({})
    try:
        yield
    finally:
        _SHARED_RESIZES.reset(token)


def resize(image: np.ndarray, size_wh: Tuple[int, int], interpolation: int) -> np.ndarray:
    """``cv2.resize``, shared within a :func:`shared_resizes` block (the image lives through it)."""
    memo = _SHARED_RESIZES.get()
    if memo is None:
        return cv2.resize(image, size_wh, interpolation=interpolation)
    key = (id(image), tuple(size_wh), interpolation)
    if key not in memo:
        memo[key] = cv2.resize(image, size_wh, interpolation=interpolation)
    return memo[key]


def resize_to_width(image: np.ndarray, width_px: int) -> np.ndarray:
    """Resize keeping the aspect ratio; area averaging when shrinking (anti-aliased), linear when growing."""
    h, w = image.shape[:2]
    size = working_shape(h, w, width_px=width_px)
    if size == (h, w):
        return image
    interp = cv2.INTER_AREA if width_px < w else cv2.INTER_LINEAR
    return resize(image, (size[1], size[0]), interp)


def working_shape(height_px: int, width_px_in: int, *, width_px: int) -> Tuple[int, int]:
    """Shape (h, w) of an image of ``height_px`` x ``width_px_in`` resized to ``width_px`` wide."""
    h = max(1, int(round(height_px * width_px / float(width_px_in))))
    return h, int(width_px)


def normalise01(saliency: np.ndarray) -> np.ndarray:
    """Min-max scale to [0, 1] as float32; a flat map (no structure) becomes all zeros."""
    s = np.asarray(saliency, dtype=np.float32)
    lo = float(s.min())
    span = float(s.max()) - lo
    if not np.isfinite(span) or span <= 1e-12 * max(1.0, abs(lo)):
        return np.zeros(s.shape, np.float32)
    out = (s - np.float32(lo)) * np.float32(1.0 / span)
    np.clip(out, 0.0, 1.0, out=out)
    return out


def resize_map(saliency: np.ndarray, shape: Tuple[int, int]) -> np.ndarray:
    """Resize a float map to ``shape`` = (rows, cols): area averaging down, linear up."""
    if saliency.shape == tuple(shape):
        return saliency
    interp = cv2.INTER_AREA if shape[1] < saliency.shape[1] else cv2.INTER_LINEAR
    return cv2.resize(saliency, (int(shape[1]), int(shape[0])), interpolation=interp)


class SaliencyModel(abc.ABC):
    """Base of every saliency model: validates the input, calls :meth:`_saliency`, sizes the map.

    Subclasses implement only :meth:`_saliency` (and :meth:`reset` if they keep state between
    frames). :meth:`compute` owns the checks and the output contract, so every model, including a
    user's plug-in, returns the same thing: a float32 ``(h, w)`` map in [0, 1] at the working size
    (see the module docstring), never modifying ``image``.
    """

    name: str = "custom"
    """Registry name, as used in the ``saliencyModel`` configuration key."""

    def __init__(self, *, map_width_px: int = DEFAULT_MAP_WIDTH_PX) -> None:
        self.map_width_px = check_positive_int(map_width_px, name="map_width_px", minimum=4)

    def map_shape(self, image_shape: Tuple[int, ...]) -> Tuple[int, int]:
        """Shape (h, w) of the map :meth:`compute` returns for an image of ``image_shape``."""
        return working_shape(image_shape[0], image_shape[1], width_px=self.map_width_px)

    def compute(
        self, image: np.ndarray, *, stamp_s: Optional[float] = None, head_moving: bool = False
    ) -> np.ndarray:
        """Saliency of one camera frame.

        Args:
            image: ndarray of shape (H, W, 3) RGB or (H, W) grey; uint8, uint16 or float in [0, 1].
                Not modified.
            stamp_s: capture time of the frame in seconds (used by models with state, e.g. motion).
            head_moving: True while the head (camera) is moving; models that compare frames
                suppress their output then.

        Returns:
            ndarray of shape (h, w), float32, values in [0, 1], ``w = map_width_px``.
        """
        check_image(image)
        if stamp_s is not None and (
            isinstance(stamp_s, bool) or not isinstance(stamp_s, (int, float)) or not np.isfinite(stamp_s)
        ):
            raise ValueError(f"`stamp_s` must be a finite time in seconds or None; got {stamp_s!r}")
        raw = self._saliency(image, stamp_s=stamp_s, head_moving=bool(head_moving))
        raw = np.asarray(raw, dtype=np.float32)
        if raw.ndim != 2:
            raise ValueError(
                f"model {self.name!r} returned a map of shape {raw.shape}; expected a 2-D (h, w) map"
            )
        out = self._finish(resize_map(raw, self.map_shape(image.shape)))
        return out

    def _finish(self, saliency: np.ndarray) -> np.ndarray:
        """Bring a raw map at the working size into [0, 1]; min-max by default."""
        return normalise01(saliency)

    def reset(self) -> None:
        """Forget any state kept between frames (stateless models: nothing to do)."""

    @abc.abstractmethod
    def _saliency(self, image: np.ndarray, *, stamp_s: Optional[float], head_moving: bool) -> np.ndarray:
        """Raw saliency of a validated image, any non-negative scale, any size with its aspect ratio."""

    def __repr__(self) -> str:
        return f"{type(self).__name__}(map_width_px={self.map_width_px})"
