"""OpenCV contrib's fine-grained saliency (Montabone & Soto 2010), wrapped."""

from __future__ import annotations

from typing import Optional

import cv2
import numpy as np

from ._base import DEFAULT_MAP_WIDTH_PX, SaliencyModel, check_non_negative, check_positive_int, resize_to_width


class FineGrained(SaliencyModel):
    """``cv2.saliency.StaticSaliencyFineGrained``: on/off centre-surround contrast over six scales.

    The original node's choice. Its centre-surround scales are fixed in pixels, so it is meant for
    the camera's own resolution (the original node ran it on the 640 x 480 image); the image is
    resized to ``width_px`` (640; cost grows with the pixel count). Its raw map is sharp and
    edge-like; a Gaussian of ``blur_sigma_fraction`` of the image width (5 %: about 2.8 degrees of
    visual angle on Pepper's 56-degree camera) turns it into a fixation-scale map. Both values come
    from a sweep on one half of the development photographs, reported on the other half
    (``docs/saliency.md``).

    Parameters:
        width_px: width the image is resized to before OpenCV's model runs.
        blur_sigma_fraction: Gaussian smoothing of the map, as a fraction of the image width (0: none).
        map_width_px: output width (see the package docstring).
    """

    name = "fineGrained"

    def __init__(
        self,
        *,
        width_px: int = 640,
        blur_sigma_fraction: float = 0.05,
        map_width_px: int = DEFAULT_MAP_WIDTH_PX,
    ) -> None:
        super().__init__(map_width_px=map_width_px)
        self.width_px = check_positive_int(width_px, name="width_px", minimum=16)
        self.blur_sigma_fraction = check_non_negative(blur_sigma_fraction, name="blur_sigma_fraction")
        self._model = cv2.saliency.StaticSaliencyFineGrained_create()

    def _saliency(self, image: np.ndarray, *, stamp_s: Optional[float], head_moving: bool) -> np.ndarray:
        small = resize_to_width(image, self.width_px)
        if small.dtype != np.uint8:  # OpenCV's model takes 8-bit images
            scale = 255.0 / 65535.0 if small.dtype == np.uint16 else 255.0
            small = np.clip(np.round(small.astype(np.float32) * scale), 0, 255).astype(np.uint8)
        if small.ndim == 3 and small.shape[2] == 3:
            small = cv2.cvtColor(small, cv2.COLOR_RGB2BGR)
        elif small.ndim == 3:
            small = small[:, :, 0]
        ok, raw = self._model.computeSaliency(np.ascontiguousarray(small))
        if not ok:
            raise RuntimeError("cv2.saliency.StaticSaliencyFineGrained failed on this image")
        raw = raw.astype(np.float32)
        sigma = self.blur_sigma_fraction * raw.shape[1]
        if sigma > 0:
            k = 2 * int(np.ceil(3.0 * sigma)) + 1
            raw = cv2.GaussianBlur(raw, (k, k), sigma, borderType=cv2.BORDER_CONSTANT)
        return raw
