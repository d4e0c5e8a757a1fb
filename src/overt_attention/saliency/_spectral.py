"""Spectral residual saliency (Hou & Zhang, CVPR 2007), as published."""

from __future__ import annotations

from typing import Optional

import cv2
import numpy as np

from ._base import DEFAULT_MAP_WIDTH_PX, SaliencyModel, check_non_negative, check_positive_int, resize, to_grey

_LOG_FLOOR = 1e-9
"""Added to the amplitude before the log so a zero frequency component does not give -inf."""

_FLAT_RANGE = 1.0 / 1024.0
"""Grey range (0..1 scale) below which an image counts as flat, i.e. has no saliency."""

OPENCV_COMPATIBLE = {
    "working_height_px": 64,
    "interpolation": "linear",
    "blur_border": "reflect",
    "square_before_blur": False,
    "blur_sigma_px": 8.0,
    "blur_ksize_px": 5,
}
"""Settings that reproduce OpenCV's ``StaticSaliencySpectralResidual`` step by step (linear resize to
64 x 64, 3 x 3 mean, 5 x 5 Gaussian of sigma 8 on the magnitude with a reflected border, then the
square); use ``SpectralResidual(**OPENCV_COMPATIBLE)``. The defaults stay with the paper and the
authors' code instead: they alias less and score better on real fixations (docs/saliency.md)."""

_BORDERS = {"zero": cv2.BORDER_CONSTANT, "replicate": cv2.BORDER_REPLICATE, "reflect": cv2.BORDER_REFLECT_101}
_INTERPOLATIONS = {"area": cv2.INTER_AREA, "linear": cv2.INTER_LINEAR}


def spectral_residual(
    grey: np.ndarray,
    *,
    mean_filter_px: int = 3,
    blur_sigma_px: float = 2.5,
    blur_ksize_px: int = 0,
    square_before_blur: bool = True,
    blur_border: str = "zero",
) -> np.ndarray:
    """Spectral residual of an already down-sampled grey image (or of each channel of a stack).

    S = g * |F^-1[exp(R + i P)]|^2 with R = log|F[I]| - h_n * log|F[I]| (paper, eq. 5-6).

    Args:
        grey: ndarray of shape (h, w), float32, or (h, w, c) for c channels at once (one FFT
            size, each channel transformed on its own); not modified.
        mean_filter_px: side n of the n x n mean filter h_n on the log amplitude (paper: 3).
        blur_sigma_px: sigma of the final Gaussian g, in working pixels (authors' code: 2.5).
        blur_ksize_px: Gaussian kernel side; 0 derives it from sigma (2 * ceil(2 sigma) + 1).
        square_before_blur: True follows the paper (square, then smooth); False follows
            OpenCV's ``StaticSaliencySpectralResidual`` (smooth the magnitude, then square).
        blur_border: border of the final Gaussian: ``"zero"`` (the authors' code: MATLAB's
            ``imfilter`` pads with zeros, which also damps the FFT's wrap-around artefacts at the
            image edges), ``"replicate"`` or ``"reflect"`` (OpenCV's default).

    Returns:
        ndarray of the input's shape, float32, non-negative, not normalised.
    """
    spectrum = np.fft.fft2(grey, axes=(0, 1))
    amplitude = np.abs(spectrum)
    log_amplitude = np.log(amplitude + _LOG_FLOOR).astype(np.float32)
    # Replicated border as in the authors' code (imfilter(..., 'replicate')).
    local_mean = cv2.blur(log_amplitude, (mean_filter_px, mean_filter_px), borderType=cv2.BORDER_REPLICATE)
    residual = log_amplitude - local_mean
    # exp(R + iP) = exp(R) * F / |F|: keeps the phase without computing an angle.
    scaled = spectrum * (np.exp(residual) / (amplitude + _LOG_FLOOR))
    magnitude = np.abs(np.fft.ifft2(scaled, axes=(0, 1))).astype(np.float32)
    ksize = blur_ksize_px if blur_ksize_px > 0 else 2 * int(np.ceil(2.0 * blur_sigma_px)) + 1
    border = _BORDERS[blur_border]
    if square_before_blur:
        out = magnitude * magnitude
        if blur_sigma_px > 0:
            out = cv2.GaussianBlur(out, (ksize, ksize), blur_sigma_px, borderType=border)
    else:
        if blur_sigma_px > 0:
            magnitude = cv2.GaussianBlur(magnitude, (ksize, ksize), blur_sigma_px, borderType=border)
        out = magnitude * magnitude
    return out


class SpectralResidual(SaliencyModel):
    """Hou & Zhang's spectral residual: what is left of the log spectrum after removing its smooth trend.

    Fast (one 64-px FFT pair), and strong on pop-out, which is what a scanning robot needs. Grey
    only: isoluminant colour is invisible to it (``colourSpectralResidual``, the scanning default, and
    ``ittiKoch`` see it).

    Parameters (published values as defaults):
        width_px: working width the grey image is resized to (paper: 64 px), aspect kept.
        working_height_px: force a working height (None keeps the aspect; 64 reproduces OpenCV's
            64 x 64 square resize).
        mean_filter_px: n of the n x n mean filter on the log amplitude (paper: 3).
        blur_sigma_px: Gaussian smoothing of the squared map in working pixels (authors' code: 2.5,
            about 4 % of the width; OpenCV uses 8 on a 5 x 5 kernel, i.e. nearly a box).
        blur_ksize_px: kernel side, 0 for 2 * ceil(2 sigma) + 1.
        square_before_blur: paper order (True) or OpenCV order (False).
        blur_border: ``"zero"`` (authors' code), ``"replicate"`` or ``"reflect"`` (OpenCV).
        interpolation: down-sampling filter, ``"area"`` (anti-aliased, like MATLAB's ``imresize``)
            or ``"linear"`` (OpenCV's choice: samples every k-th pixel, so fine texture aliases).
        map_width_px: output width (see the package docstring).

    ``SpectralResidual(**OPENCV_COMPATIBLE)`` follows OpenCV's implementation instead.
    """

    name = "spectralResidual"

    def __init__(
        self,
        *,
        width_px: int = 64,
        working_height_px: Optional[int] = None,
        mean_filter_px: int = 3,
        blur_sigma_px: float = 2.5,
        blur_ksize_px: int = 0,
        square_before_blur: bool = True,
        blur_border: str = "zero",
        interpolation: str = "area",
        map_width_px: int = DEFAULT_MAP_WIDTH_PX,
    ) -> None:
        super().__init__(map_width_px=map_width_px)
        self.width_px = check_positive_int(width_px, name="width_px", minimum=8)
        self.working_height_px = (
            None if working_height_px is None
            else check_positive_int(working_height_px, name="working_height_px", minimum=8)
        )
        self.mean_filter_px = check_positive_int(mean_filter_px, name="mean_filter_px")
        if self.mean_filter_px % 2 == 0:
            raise ValueError(f"`mean_filter_px` must be odd (a centred n x n filter); got {mean_filter_px}")
        self.blur_sigma_px = check_non_negative(blur_sigma_px, name="blur_sigma_px")
        self.blur_ksize_px = check_positive_int(blur_ksize_px, name="blur_ksize_px", minimum=0)
        if self.blur_ksize_px and self.blur_ksize_px % 2 == 0:
            raise ValueError(f"`blur_ksize_px` must be odd or 0; got {blur_ksize_px}")
        self.square_before_blur = bool(square_before_blur)
        if blur_border not in _BORDERS:
            raise ValueError(f"`blur_border` must be one of {sorted(_BORDERS)}; got {blur_border!r}")
        self.blur_border = blur_border
        if interpolation not in _INTERPOLATIONS:
            raise ValueError(f"`interpolation` must be one of {sorted(_INTERPOLATIONS)}; got {interpolation!r}")
        self.interpolation = interpolation

    def _saliency(self, image: np.ndarray, *, stamp_s: Optional[float], head_moving: bool) -> np.ndarray:
        h, w = image.shape[:2]
        work_h = self.working_height_px or max(8, int(round(h * self.width_px / float(w))))
        # Shrink first (area averaging, anti-aliased), then convert: cheaper than converting 640 x 480.
        small = resize(image, (self.width_px, work_h), _INTERPOLATIONS[self.interpolation])
        grey = to_grey(small)
        if float(grey.max() - grey.min()) < _FLAT_RANGE:
            return np.zeros(grey.shape, np.float32)  # no structure: the residual would be border noise
        return spectral_residual(
            grey,
            mean_filter_px=self.mean_filter_px,
            blur_sigma_px=self.blur_sigma_px,
            blur_ksize_px=self.blur_ksize_px,
            square_before_blur=self.square_before_blur,
            blur_border=self.blur_border,
        )
