"""Itti, Koch & Niebur (1998) saliency: feature pyramids, centre-surround, normalisation N(.)."""

from __future__ import annotations

from typing import Dict, List, Optional, Sequence, Tuple

import cv2
import numpy as np

from ._base import (
    DEFAULT_MAP_WIDTH_PX,
    SaliencyModel,
    check_non_negative,
    check_positive_int,
    resize_to_width,
    to_float,
    working_shape,
)


_COLOUR_FULL_SCALE = 3.0
"""Range of an opponent signal on intensity-normalised hue (pure red: R = 3, G = 0)."""

_ORIENTATION_FULL_SCALE = 0.5
"""Largest Gabor energy for a unit step edge with the kernels of :func:`_gabor_pair` (sum |even| = 1)."""

_GABOR_BORDER = cv2.BORDER_REPLICATE
"""Border of the Gabor filters: replicating the edge pixels adds no structure to a plain
background, whereas reflecting mirrors an item near the edge into a phantom pair."""


def normalise_n(
    feature: np.ndarray, *, local_max_threshold: float = 0.1, min_range: float = 0.0
) -> np.ndarray:
    """Itti's map normalisation N(.): promote maps with one strong peak, suppress maps with many.

    Scales the map to [0, M] with M = 1, takes the mean m of its local maxima other than the
    global one, and multiplies the map by (M - m)^2 (paper, section 2.2). Local maxima are 3 x 3
    maxima above ``local_max_threshold`` * M, so flat noise floors do not count as peaks.

    Args:
        feature: ndarray of shape (h, w), float32; not modified.
        local_max_threshold: fraction of M below which a local maximum is ignored.
        min_range: smallest value range (in the feature's own units) stretched to [0, M]; a map
            whose range is smaller is scaled as if its range were ``min_range``, so sensor noise
            (a grey image's colour maps, a flat wall) is not amplified into full-scale peaks.

    Returns:
        ndarray of shape (h, w), float32, in [0, 1]; all zeros for a flat map.
    """
    lo = float(feature.min())
    span = float(feature.max()) - lo
    if span <= 1e-12:
        return np.zeros(feature.shape, np.float32)
    m = (feature - lo) * np.float32(1.0 / max(span, min_range))
    top = float(m.max())
    peaks = m[(m >= cv2.dilate(m, np.ones((3, 3), np.uint8))) & (m > local_max_threshold * top)]
    if peaks.size > 1:
        # Every peak except one copy of the global maximum.
        mean_others = (float(peaks.sum()) - top) / (peaks.size - 1)
    else:
        mean_others = 0.0
    # (M - m)^2 on the map's own scale, so a map kept small by `min_range` stays small.
    return m * np.float32((1.0 - mean_others / top) ** 2)


def _pyramid(image: np.ndarray, levels: int) -> List[np.ndarray]:
    """Dyadic Gaussian pyramid (5 x 5 binomial filter, as in Burt & Adelson), levels 0..levels."""
    out = [image]
    for _ in range(levels):
        prev = out[-1]
        if min(prev.shape[:2]) < 2:
            out.append(prev)  # too small to halve: repeat, so deep surrounds stay defined
        else:
            out.append(cv2.pyrDown(prev))
    return out


def _gabor_pair(theta_rad: float, wavelength_px: float) -> Tuple[np.ndarray, np.ndarray]:
    """Even and odd Gabor kernels, one octave bandwidth (sigma = 0.56 wavelength), zero-mean."""
    sigma = 0.56 * wavelength_px
    half = int(np.ceil(2.0 * sigma))
    size = (2 * half + 1, 2 * half + 1)
    even = cv2.getGaborKernel(size, sigma, theta_rad, wavelength_px, 1.0, 0.0, ktype=cv2.CV_32F)
    odd = cv2.getGaborKernel(size, sigma, theta_rad, wavelength_px, 1.0, np.pi / 2, ktype=cv2.CV_32F)
    even -= even.mean()
    odd -= odd.mean()
    scale = 1.0 / np.abs(even).sum()
    return even * scale, odd * scale


def _rescale(feature: np.ndarray, from_level: int, to_level: int, shapes: Sequence[Tuple[int, int]]) -> np.ndarray:
    """A map moved from one pyramid level to another with the pyramid's own geometry.

    ``cv2.pyrDown`` puts pixel i of level l + 1 on pixel 2i of level l, whereas ``cv2.resize``
    assumes pixel centres at (i + 0.5) * 2 - 0.5; resizing a level-7 map up to level 3 that way
    shifts it by 60 px of a 320-px image towards the bottom right. Expanding (``pyrUp``) and
    reducing (``pyrDown``) one level at a time keeps every level registered with the image.

    Args:
        feature: ndarray of shape ``shapes[from_level]``, float32; not modified.
        from_level: the level ``feature`` is at.
        to_level: the level wanted.
        shapes: (rows, cols) of every pyramid level, level 0 first.

    Returns:
        ndarray of shape ``shapes[to_level]``, float32.
    """
    out = feature
    for lv in range(from_level, to_level):
        out = out if shapes[lv + 1] == shapes[lv] else cv2.pyrDown(out, dstsize=(shapes[lv + 1][1], shapes[lv + 1][0]))
    for lv in range(from_level, to_level, -1):
        out = out if shapes[lv - 1] == shapes[lv] else cv2.pyrUp(out, dstsize=(shapes[lv - 1][1], shapes[lv - 1][0]))
    return out


def _across_scale_sum(
    maps: Sequence[Tuple[int, np.ndarray]], shapes: Sequence[Tuple[int, int]], level: int
) -> np.ndarray:
    """Itti's across-scale addition: bring every (level, map) to ``level`` (the output scale) and add."""
    total = np.zeros(shapes[level], np.float32)
    for lv, m in maps:
        total += _rescale(m, lv, level, shapes)
    return total


class IttiKoch(SaliencyModel):
    """Itti, Koch & Niebur 1998: intensity, colour-opponent and orientation conspicuity, combined.

    The image is resized to ``width_px`` and decomposed into Gaussian pyramids of intensity
    I = (r + g + b) / 3, broadly tuned colours R, G, B, Y (on hue normalised by intensity where I
    exceeds a tenth of its maximum) and Gabor orientation energy at 4 angles. Centre-surround
    differences between a centre level c and a surround level c + delta give the feature maps (6
    intensity, 12 colour double-opponent RG and BY, 24 orientation), each normalised by N(.),
    summed across scales into three conspicuity maps, normalised again and averaged.

    Levels are counted from the ``width_px`` image. The paper's c in {2, 3, 4}, delta in {3, 4} and
    summation at level 4 are for a 640-px-wide image; the defaults here keep the same sizes relative
    to the image at 320 px (c in {1, 2, 3}, summation at level 3, i.e. a 40 x 30 map), which holds
    the camera rate.

    Parameters:
        width_px: width the image is resized to first (aspect kept).
        centre_levels: centre scales c.
        surround_deltas: surround offsets delta (s = c + delta).
        output_level: level at which maps are summed (the conspicuity-map resolution).
        n_orientations: Gabor angles, evenly spaced over 180 degrees (paper: 4).
        gabor_wavelength_px: Gabor wavelength at every level, in that level's pixels.
        channel_weights: weights of the intensity, colour and orientation conspicuity maps
            (paper: equal).
        local_max_threshold: see :func:`normalise_n` (fraction of the map's maximum); 0.1, the
            value of the authors' SaliencyToolbox (``maxNormalizeLocalMax``: local maxima above a
            tenth of the range).
        min_contrast: ``min_range`` of N(.) for feature maps as a fraction of each feature's full
            scale (intensity 1, colour opponency 3, Gabor energy 0.5): contrasts below 10 % of full
            scale are not stretched to full-scale peaks, so camera noise stays quiet.
        conspicuity_min_range: the same floor for the conspicuity maps (sums of N-maps).
        blur_sigma_px: Gaussian smoothing of the final map, in output-map pixels (0: none); 2 px of
            a 64-px map is about one degree of visual angle on a 56-degree camera.
        map_width_px: output width (see the package docstring).
    """

    name = "ittiKoch"

    def __init__(
        self,
        *,
        width_px: int = 320,
        centre_levels: Sequence[int] = (1, 2, 3),
        surround_deltas: Sequence[int] = (3, 4),
        output_level: int = 3,
        n_orientations: int = 4,
        gabor_wavelength_px: float = 4.0,
        channel_weights: Sequence[float] = (1.0, 1.0, 1.0),
        local_max_threshold: float = 0.1,
        min_contrast: float = 0.1,
        conspicuity_min_range: float = 0.3,
        blur_sigma_px: float = 2.0,
        normalise_at_output_level: bool = True,
        map_width_px: int = DEFAULT_MAP_WIDTH_PX,
    ) -> None:
        super().__init__(map_width_px=map_width_px)
        self.width_px = check_positive_int(width_px, name="width_px", minimum=16)
        self.centre_levels = tuple(check_positive_int(c, name="centre_levels", minimum=0) for c in centre_levels)
        self.surround_deltas = tuple(check_positive_int(d, name="surround_deltas") for d in surround_deltas)
        if not self.centre_levels or not self.surround_deltas:
            raise ValueError(
                f"`centre_levels` and `surround_deltas` must be non-empty; got {centre_levels!r}, {surround_deltas!r}"
            )
        self.output_level = check_positive_int(output_level, name="output_level", minimum=0)
        self.n_orientations = check_positive_int(n_orientations, name="n_orientations")
        self.gabor_wavelength_px = check_non_negative(gabor_wavelength_px, name="gabor_wavelength_px")
        if self.gabor_wavelength_px < 2.0:
            raise ValueError(f"`gabor_wavelength_px` must be >= 2 (Nyquist); got {gabor_wavelength_px!r}")
        weights = tuple(check_non_negative(w, name="channel_weights") for w in channel_weights)
        if len(weights) != 3 or sum(weights) <= 0:
            raise ValueError(
                f"`channel_weights` must be 3 non-negative numbers (intensity, colour, orientation), "
                f"not all zero; got {channel_weights!r}"
            )
        self.channel_weights = weights
        self.local_max_threshold = check_non_negative(local_max_threshold, name="local_max_threshold")
        self.min_contrast = check_non_negative(min_contrast, name="min_contrast")
        self.conspicuity_min_range = check_non_negative(conspicuity_min_range, name="conspicuity_min_range")
        self.blur_sigma_px = check_non_negative(blur_sigma_px, name="blur_sigma_px")
        if not isinstance(normalise_at_output_level, bool):
            raise ValueError(f"`normalise_at_output_level` must be True or False; got {normalise_at_output_level!r}")
        self.normalise_at_output_level = normalise_at_output_level
        self._n_levels = max(self.centre_levels) + max(self.surround_deltas)
        self._gabors = [
            _gabor_pair(np.pi * k / self.n_orientations, self.gabor_wavelength_px)
            for k in range(self.n_orientations)
        ]

    def conspicuity_maps(self, image: np.ndarray) -> Dict[str, np.ndarray]:
        """The normalised conspicuity maps ``intensity``, ``colour``, ``orientation`` at the output level.

        Args:
            image: a validated (H, W, 3) RGB or (H, W) grey image; not modified.

        Returns:
            name -> ndarray of shape (h_out, w_out), float32, in [0, 1]; grey input gives a zero
            colour map.
        """
        img = to_float(resize_to_width(image, self.width_px))
        if img.ndim == 2:
            img = np.repeat(img[:, :, None], 3, axis=2)
        r, g, b = img[:, :, 0], img[:, :, 1], img[:, :, 2]
        intensity = (r + g + b) * np.float32(1.0 / 3.0)
        i_pyr = _pyramid(intensity, self._n_levels)
        shapes = [p.shape[:2] for p in i_pyr]
        out_level = min(self.output_level, self._n_levels)
        out_shape = shapes[out_level]

        def n_maps(pyr: Sequence[Optional[np.ndarray]], min_range: float) -> List[Tuple[int, np.ndarray]]:
            return [(lv, self._n(m, min_range)) for lv, m in self._centre_surround(pyr, shapes, out_level)]

        consp = {"intensity": _across_scale_sum(n_maps(i_pyr, self.min_contrast), shapes, out_level)}

        # Hue decoupled from intensity, only where there is enough light to have a hue (paper, 2.1).
        lit = intensity > 0.1 * float(intensity.max())
        inv = np.where(lit, 1.0 / np.maximum(intensity, 1e-6), 0.0).astype(np.float32)
        rn, gn, bn = r * inv, g * inv, b * inv
        red = rn - (gn + bn) * 0.5
        green = gn - (rn + bn) * 0.5
        blue = bn - (rn + gn) * 0.5
        yellow = (rn + gn) * 0.5 - np.abs(rn - gn) * 0.5 - bn
        # Negative values are set to zero (paper); each opponent pair is then differenced per level.
        rg_pyr = [R - G for R, G in zip(_pyramid(np.maximum(red, 0), self._n_levels), _pyramid(np.maximum(green, 0), self._n_levels))]
        by_pyr = [B - Y for B, Y in zip(_pyramid(np.maximum(blue, 0), self._n_levels), _pyramid(np.maximum(yellow, 0), self._n_levels))]
        colour_range = self.min_contrast * _COLOUR_FULL_SCALE
        feats_c = n_maps(rg_pyr, colour_range) + n_maps(by_pyr, colour_range)
        consp["colour"] = _across_scale_sum(feats_c, shapes, out_level)

        orient = np.zeros(out_shape, np.float32)
        levels = sorted({lv for c in self.centre_levels for lv in [c] + [c + d for d in self.surround_deltas]})
        for even, odd in self._gabors:
            o_pyr: List[Optional[np.ndarray]] = [None] * (self._n_levels + 1)
            for lv in levels:
                src = i_pyr[lv]
                e = cv2.filter2D(src, -1, even, borderType=_GABOR_BORDER)
                o = cv2.filter2D(src, -1, odd, borderType=_GABOR_BORDER)
                o_pyr[lv] = cv2.magnitude(e, o)  # phase-invariant orientation energy
            feats_o = n_maps(o_pyr, self.min_contrast * _ORIENTATION_FULL_SCALE)
            orient += self._n(_across_scale_sum(feats_o, shapes, out_level), self.conspicuity_min_range)
        consp["orientation"] = orient
        # A conspicuity map is a sum of N-maps; one full-scale feature map (range 1) is the floor.
        return {k: self._n(v, self.conspicuity_min_range) for k, v in consp.items()}

    def _n(self, feature: np.ndarray, min_range: float) -> np.ndarray:
        return normalise_n(feature, local_max_threshold=self.local_max_threshold, min_range=min_range)

    def _centre_surround(
        self, pyr: Sequence[Optional[np.ndarray]], shapes: Sequence[Tuple[int, int]], out_level: int
    ) -> List[Tuple[int, np.ndarray]]:
        """(level, |centre - surround|) for every (c, s); the surround is expanded to the centre's level.

        With ``normalise_at_output_level`` each difference is then reduced to ``out_level``, so N(.)
        sees it at the scale where the maps are summed (about one local maximum per object).
        """
        maps = []
        for c in self.centre_levels:
            for d in self.surround_deltas:
                diff = np.abs(pyr[c] - _rescale(pyr[c + d], c + d, c, shapes))
                if self.normalise_at_output_level:
                    maps.append((out_level, _rescale(diff, c, out_level, shapes)))
                else:
                    maps.append((c, diff))
        return maps

    def _saliency(self, image: np.ndarray, *, stamp_s: Optional[float], head_moving: bool) -> np.ndarray:
        consp = self.conspicuity_maps(image)
        w_i, w_c, w_o = self.channel_weights
        total = (w_i * consp["intensity"] + w_c * consp["colour"] + w_o * consp["orientation"]) / (w_i + w_c + w_o)
        return self._to_map(total, image.shape[:2])

    def _to_map(self, level_map: np.ndarray, image_shape: Tuple[int, int]) -> np.ndarray:
        """The output-level map resampled onto the map grid with the pyramid's geometry.

        Pixel x of level L lies on pixel 2^L x of the working image; map pixel j covers working
        pixels around (j + 0.5) * width_px / map_w - 0.5 (``cv2.resize``'s convention).
        """
        rows, cols = self.map_shape(image_shape)
        work_rows, work_cols = working_shape(image_shape[0], image_shape[1], width_px=self.width_px)
        step = float(2 ** min(self.output_level, self._n_levels))
        sx, sy = work_cols / float(cols), work_rows / float(rows)
        inverse = np.array([[sx / step, 0.0, (0.5 * sx - 0.5) / step], [0.0, sy / step, (0.5 * sy - 0.5) / step]])
        if sx > step:  # the map is coarser than the level: average first, so nothing aliases
            level_map = cv2.GaussianBlur(level_map, (0, 0), 0.5 * sx / step)
        return cv2.warpAffine(level_map, inverse, (cols, rows), flags=cv2.INTER_LINEAR | cv2.WARP_INVERSE_MAP,
                              borderMode=cv2.BORDER_REPLICATE)

    def _finish(self, saliency: np.ndarray) -> np.ndarray:
        if self.blur_sigma_px > 0:
            k = 2 * int(np.ceil(3.0 * self.blur_sigma_px)) + 1
            saliency = cv2.GaussianBlur(saliency, (k, k), self.blur_sigma_px, borderType=cv2.BORDER_CONSTANT)
        return super()._finish(saliency)
