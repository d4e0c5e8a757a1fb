"""Spectral residual on opponent colour channels: spectral residual that sees isoluminant colour.

Why: spectral residual works on grey only, so in a room an object of the wall's luminance (a yellow
box on beige plaster) is not salient to it and a scan never looks at it. The same residual taken on
a luminance and two colour-opponent channels (red-green, blue-yellow, the opponent axes of Itti,
Koch & Niebur 1998), each scaled to its own peak, keeps spectral residual's cost (the same 64-px
image, one FFT size, three channels at once) and finds such objects. The channels are combined by
their maximum: an object is as salient as its most distinct feature (Li 2002). Their mean was
measured and not taken: an object salient in luminance only then counts a third, and the scan of
seeded scenes takes it for "nothing new" (``docs/saliency.md``).
"""

from __future__ import annotations

from typing import Optional, Tuple

import cv2
import numpy as np

from ._base import DEFAULT_MAP_WIDTH_PX, SaliencyModel, check_non_negative, resize, to_float
from ._itti import normalise_n
from ._spectral import _INTERPOLATIONS, SpectralResidual, spectral_residual

COLOUR_SPACES = ("opponent", "lab")
"""``opponent``: BT.601 luminance, R - G, B - (R + G) / 2 (linear, from the camera's RGB);
``lab``: CIELAB L*, a*, b* divided by 100 (perceptual, from sRGB)."""

COMBINATIONS = ("mean", "max", "itti")
"""How the channel maps become one: their mean, their maximum, or Itti's N(.) on each, then the mean."""

_BT601 = np.array([0.299, 0.587, 0.114], np.float32)
_OPPONENT = np.array([[0.299, 0.587, 0.114], [1.0, -1.0, 0.0], [-0.5, -0.5, 1.0]], np.float32)
"""Rows: luminance, red-green, blue-yellow, applied to (R, G, B) in [0, 1]."""


def opponent_channels(rgb: np.ndarray, colour_space: str = "opponent") -> np.ndarray:
    """(h, w, 3) float32 RGB in [0, 1] -> (h, w, 3) float32 luminance and two opponent channels.

    Luminance spans [0, 1]; the opponent channels about [-1, 1] (both colour spaces).
    """
    if colour_space == "lab":
        lab = cv2.cvtColor(rgb, cv2.COLOR_RGB2Lab)
        return lab * np.float32(0.01)
    return rgb @ _OPPONENT.T


class ColourSpectralResidual(SaliencyModel):
    """Hou & Zhang's spectral residual on luminance, red-green and blue-yellow, combined.

    The luminance channel is the grey image :class:`SpectralResidual` uses, so on a grey image the
    two models give the same map. A channel whose value range at the working size, smoothed as the
    map is, is below ``min_range`` counts in proportion to its range (spectral residual is blind to scale: it
    would stretch a grey scene's colour noise into full-scale peaks).

    Parameters:
        width_px, mean_filter_px, blur_sigma_px, blur_border, interpolation: as
            :class:`SpectralResidual` (the paper's and the authors' code's values).
        colour_space: one of :data:`COLOUR_SPACES`.
        combine: one of :data:`COMBINATIONS` (``max``: the choice measured in ``docs/saliency.md``).
        channel_weights: weights of (luminance, red-green, blue-yellow).
        min_range: value range below which a channel is damped (0.1: Itti-Koch's
            ``min_contrast``, a tenth of a channel's full scale).
        map_width_px: output width.
    """

    name = "colourSpectralResidual"

    def __init__(
        self,
        *,
        width_px: int = 64,
        mean_filter_px: int = 3,
        blur_sigma_px: float = 2.5,
        blur_border: str = "zero",
        interpolation: str = "area",
        colour_space: str = "opponent",
        combine: str = "max",
        channel_weights: Tuple[float, float, float] = (1.0, 1.0, 1.0),
        min_range: float = 0.1,
        map_width_px: int = DEFAULT_MAP_WIDTH_PX,
    ) -> None:
        super().__init__(map_width_px=map_width_px)
        # The shared settings are checked (and kept) by a grey model, which also serves grey input.
        self._grey = SpectralResidual(width_px=width_px, mean_filter_px=mean_filter_px, blur_sigma_px=blur_sigma_px,
                                      blur_border=blur_border, interpolation=interpolation, map_width_px=map_width_px)
        if colour_space not in COLOUR_SPACES:
            raise ValueError(f"`colour_space` must be one of {list(COLOUR_SPACES)}; got {colour_space!r}")
        if combine not in COMBINATIONS:
            raise ValueError(f"`combine` must be one of {list(COMBINATIONS)}; got {combine!r}")
        weights = tuple(check_non_negative(w, name="channel_weights") for w in channel_weights)
        if len(weights) != 3 or sum(weights) <= 0.0:
            raise ValueError(f"`channel_weights` must be three numbers >= 0, not all 0; got {channel_weights!r}")
        self.colour_space, self.combine = colour_space, combine
        self.channel_weights = np.array(weights, np.float32)
        self.min_range = check_non_negative(min_range, name="min_range")

    def _saliency(self, image: np.ndarray, *, stamp_s: Optional[float], head_moving: bool) -> np.ndarray:
        if image.ndim == 2 or image.shape[2] == 1:
            return self._grey._saliency(image, stamp_s=stamp_s, head_moving=head_moving)
        g = self._grey
        h, w = image.shape[:2]
        work_h = max(8, int(round(h * g.width_px / float(w))))
        # The grey model's resize of the camera image (shared with it and the motion channel in a frame).
        small = to_float(resize(image, (g.width_px, work_h), _INTERPOLATIONS[g.interpolation]))
        channels = opponent_channels(small, self.colour_space)
        # Each channel's contrast at the map's own scale (blurred as the map is): sensor noise,
        # whose range grows with the pixel count, is not taken for colour.
        smooth = cv2.GaussianBlur(channels, (0, 0), g.blur_sigma_px, borderType=cv2.BORDER_REPLICATE).reshape(-1, 3)
        ranges = smooth.max(axis=0) - smooth.min(axis=0)
        gains = self.channel_weights * np.minimum(1.0, ranges / max(self.min_range, 1e-6))
        gains[ranges < 1.0 / 1024.0] = 0.0  # a flat channel has no saliency (as the grey model)
        if not gains.any():
            return np.zeros((work_h, g.width_px), np.float32)
        maps = spectral_residual(channels, mean_filter_px=g.mean_filter_px, blur_sigma_px=g.blur_sigma_px,
                                 blur_border=g.blur_border)
        return self._combine(maps, gains)

    def _combine(self, maps: np.ndarray, gains: np.ndarray) -> np.ndarray:
        """One map from the (h, w, 3) channel maps, each scaled to its peak and weighted by its gain."""
        parts = []
        for c in range(3):
            if gains[c] <= 0.0:
                continue
            m = maps[:, :, c]
            if self.combine == "itti":
                m = normalise_n(m)
            else:
                peak = float(m.max())
                m = m * np.float32(1.0 / peak) if peak > 0.0 else m
            parts.append(m * np.float32(gains[c]))
        stack = np.stack(parts, axis=0)
        return stack.max(axis=0) if self.combine == "max" else stack.sum(axis=0)
