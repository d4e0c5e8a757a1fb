"""AIM: attention based on information maximisation (Bruce & Tsotsos, NIPS 2005 / JoV 2009)."""

from __future__ import annotations

from pathlib import Path
from typing import Optional, Union

import cv2
import numpy as np

from ._base import (
    DEFAULT_MAP_WIDTH_PX,
    SaliencyModel,
    check_non_negative,
    check_positive_int,
    resize_to_width,
    to_float,
)
from ._data import data_path

AIM_BASIS_FILE = "aim_basis.npz"
"""File name of the learned basis in the data folder (made by ``tools/learn_aim_basis.py``)."""


def load_aim_basis(path: Union[str, Path, None] = None) -> dict:
    """Load and check an AIM basis file.

    The file holds ``filters`` (K, p, p, 3) float32 (ICA filters applied to RGB patches in [0, 1]),
    ``patch_px`` and ``width_px`` (the working width the basis was learned at).

    Args:
        path: the ``.npz`` file; None takes ``aim_basis.npz`` from the data folder.

    Raises:
        FileNotFoundError: if the file is missing (says how to make it).
        ValueError: if the arrays are malformed.
    """
    file = Path(path) if path is not None else data_path(AIM_BASIS_FILE)
    if not file.is_file():
        raise FileNotFoundError(
            f"AIM basis {file} not found; run `python tools/learn_aim_basis.py --out {file}` or pass "
            "`basis_path`"
        )
    with np.load(file) as z:
        basis = {k: z[k] for k in z.files}
    filters = basis.get("filters")
    if filters is None or filters.ndim != 4 or filters.shape[3] != 3 or filters.shape[1] != filters.shape[2]:
        raise ValueError(
            f"`filters` in {file} must have shape (K, p, p, 3); got {None if filters is None else filters.shape}"
        )
    basis["filters"] = filters.astype(np.float32)
    basis["patch_px"] = int(basis.get("patch_px", filters.shape[1]))
    basis["width_px"] = int(basis.get("width_px", 128))
    return basis


def self_information(coefficients: np.ndarray, *, n_bins: int) -> np.ndarray:
    """-sum_k log p_k(a_k): each coefficient's density is its histogram over the whole image.

    Args:
        coefficients: ndarray of shape (K, h, w), float32.
        n_bins: histogram bins per coefficient.

    Returns:
        ndarray of shape (h, w), float32, in nats (independent coefficients, as in AIM).
    """
    k, h, w = coefficients.shape
    flat = coefficients.reshape(k, -1)
    lo = flat.min(axis=1, keepdims=True)
    span = flat.max(axis=1, keepdims=True) - lo
    span[span <= 0] = 1.0
    idx = np.minimum(((flat - lo) * ((n_bins - 1e-3) / span)).astype(np.intp), n_bins - 1)
    idx += (np.arange(k) * n_bins)[:, None]
    counts = np.bincount(idx.ravel(), minlength=k * n_bins).astype(np.float32)
    neg_log_p = -np.log(counts / flat.shape[1] + 1e-12)
    return neg_log_p[idx].sum(axis=0).reshape(h, w).astype(np.float32)


class Aim(SaliencyModel):
    """Bruce & Tsotsos' AIM: a location is salient when its local features are improbable in this image.

    Each RGB patch is projected onto a basis of independent components learned offline from
    natural photographs (``tools/learn_aim_basis.py``: PCA keeping 95 % of the variance, then
    FastICA, on patches of the photographs that ship with scikit-image). Each coefficient's density
    is estimated by a histogram over the whole image; saliency is the summed self-information
    -log p, smoothed by a Gaussian of about one degree of visual angle.

    Parameters:
        basis_path: the basis file; None for ``data/aim_basis.npz`` (see :func:`_data_path`).
        width_px: working width; None uses the width the basis was learned at, so the patches
            cover the same fraction of the image as in training.
        n_bins: histogram bins per coefficient (SMILER uses 1000 for far more patches; a few
            samples per bin are needed, so fewer here).
        blur_sigma_fraction: final Gaussian sigma as a fraction of the image width (about 1 degree).
        map_width_px: output width (see the package docstring).
    """

    name = "aim"

    def __init__(
        self,
        *,
        basis_path: Union[str, Path, None] = None,
        width_px: Optional[int] = None,
        n_bins: int = 64,
        blur_sigma_fraction: float = 0.03,
        map_width_px: int = DEFAULT_MAP_WIDTH_PX,
    ) -> None:
        super().__init__(map_width_px=map_width_px)
        basis = load_aim_basis(basis_path)
        self._filters = basis["filters"]
        self.patch_px = basis["patch_px"]
        self.width_px = check_positive_int(
            basis["width_px"] if width_px is None else width_px, name="width_px", minimum=2 * self.patch_px
        )
        self.n_bins = check_positive_int(n_bins, name="n_bins", minimum=2)
        self.blur_sigma_fraction = check_non_negative(blur_sigma_fraction, name="blur_sigma_fraction")

    @property
    def n_components(self) -> int:
        """Number of basis functions K."""
        return int(self._filters.shape[0])

    def coefficients(self, image: np.ndarray) -> np.ndarray:
        """Basis coefficients of the patch around every pixel: ndarray (K, h, w) at the working width."""
        img = to_float(resize_to_width(image, self.width_px))
        if img.ndim == 2:
            img = np.repeat(img[:, :, None], 3, axis=2)
        channels = [np.ascontiguousarray(img[:, :, c]) for c in range(3)]
        out = np.empty((self.n_components,) + img.shape[:2], np.float32)
        for k in range(self.n_components):
            acc = cv2.filter2D(channels[0], -1, self._filters[k, :, :, 0], borderType=cv2.BORDER_REFLECT_101)
            for c in (1, 2):
                acc += cv2.filter2D(channels[c], -1, self._filters[k, :, :, c], borderType=cv2.BORDER_REFLECT_101)
            out[k] = acc
        return out

    def _saliency(self, image: np.ndarray, *, stamp_s: Optional[float], head_moving: bool) -> np.ndarray:
        info = self_information(self.coefficients(image), n_bins=self.n_bins)
        sigma = self.blur_sigma_fraction * info.shape[1]
        if sigma > 0:
            k = 2 * int(np.ceil(3.0 * sigma)) + 1
            info = cv2.GaussianBlur(info, (k, k), sigma, borderType=cv2.BORDER_REPLICATE)
        return info
