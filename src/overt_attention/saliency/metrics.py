"""Fixation-prediction metrics in numpy (MIT/Tuebingen benchmark; Bylinskii et al., TPAMI 2019).

Conventions: ``saliency`` is a float map of shape (H, W) at the *image's* resolution; fixations are
integer pixel indices ``rows``, ``cols`` (0-based, already inside the image). Every fixation counts
once, duplicates included (the Tuebingen convention; the old MIT code merged duplicates into a
binary map). ``density`` is a fixation-density map of shape (H, W) (fixations blurred by a Gaussian of
about one degree of visual angle, :func:`fixation_density`). Inputs are never modified.
"""

from __future__ import annotations

from typing import Tuple

import cv2
import numpy as np

KL_EPSILON = 2.2204e-16
"""Regulariser of the KL divergence, as in pysaliency's ``MIT_KLDiv`` (MATLAB's ``eps``)."""


def _check_map(saliency: np.ndarray, name: str = "saliency") -> np.ndarray:
    s = np.asarray(saliency, dtype=np.float64)
    if s.ndim != 2 or s.size == 0:
        raise ValueError(f"`{name}` must be a non-empty 2-D map of shape (H, W); got shape {s.shape}")
    if not np.all(np.isfinite(s)):
        raise ValueError(f"`{name}` contains NaN or infinite values")
    return s


def _check_fixations(
    rows: np.ndarray, cols: np.ndarray, shape: Tuple[int, int]
) -> Tuple[np.ndarray, np.ndarray]:
    r = np.asarray(rows)
    c = np.asarray(cols)
    if r.shape != c.shape or r.ndim != 1:
        raise ValueError(f"`rows` and `cols` must be 1-D of equal length; got shapes {r.shape}, {c.shape}")
    if r.size == 0:
        raise ValueError("at least one fixation is needed; got 0")
    if r.dtype.kind not in "iu" or c.dtype.kind not in "iu":
        raise ValueError(f"`rows` and `cols` must be integer pixel indices; got dtypes {r.dtype}, {c.dtype}")
    if r.min() < 0 or c.min() < 0 or r.max() >= shape[0] or c.max() >= shape[1]:
        raise ValueError(
            f"fixations must lie inside the map of shape {shape}; got rows in [{r.min()}, {r.max()}], "
            f"cols in [{c.min()}, {c.max()}]"
        )
    return r.astype(np.intp), c.astype(np.intp)


def roc_auc(positives: np.ndarray, negatives: np.ndarray) -> float:
    """Area under the ROC curve of scores ``positives`` vs ``negatives`` over all thresholds.

    Equals P(pos > neg) + P(pos == neg) / 2 (Mann-Whitney), computed from ranks in O(n log n).
    """
    pos = np.asarray(positives, dtype=np.float64).ravel()
    neg = np.asarray(negatives, dtype=np.float64).ravel()
    if pos.size == 0 or neg.size == 0:
        raise ValueError(f"need positives and negatives; got {pos.size} and {neg.size}")
    neg_sorted = np.sort(neg)
    below = np.searchsorted(neg_sorted, pos, side="left")
    not_above = np.searchsorted(neg_sorted, pos, side="right")
    return float(np.mean(below + 0.5 * (not_above - below)) / neg.size)


def auc_judd(saliency: np.ndarray, rows: np.ndarray, cols: np.ndarray) -> float:
    """AUC-Judd: thresholds at the saliency of each fixation; TPR over fixations, FPR over the other pixels.

    As in the MIT benchmark code, the curve has one point per fixation (sorted by saliency, descending)
    plus (0, 0) and (1, 1), integrated with the trapezoid rule; the negatives are the pixels that hold
    no fixation.
    """
    s = _check_map(saliency)
    r, c = _check_fixations(rows, cols, s.shape)
    fix = np.sort(s[r, c])[::-1]
    fixated = np.zeros(s.shape, bool)
    fixated[r, c] = True
    negatives = np.sort(s[~fixated])
    if negatives.size == 0:
        raise ValueError("every pixel holds a fixation: no negatives for AUC-Judd")
    above = negatives.size - np.searchsorted(negatives, fix, side="left")  # non-fixated with s >= thr
    tp = np.concatenate(([0.0], np.arange(1, fix.size + 1) / fix.size, [1.0]))
    fp = np.concatenate(([0.0], above / negatives.size, [1.0]))
    return float(np.sum(np.diff(fp) * (tp[1:] + tp[:-1]) * 0.5))


def shuffled_auc(
    saliency: np.ndarray,
    rows: np.ndarray,
    cols: np.ndarray,
    other_rows: np.ndarray,
    other_cols: np.ndarray,
) -> float:
    """Shuffled AUC: negatives are the saliency at *other images'* fixation locations.

    Because photographs put their content near the centre, the negatives carry the same centre bias as
    the positives, so a pure centre prior scores 0.5. Exact ROC area (:func:`roc_auc`).
    """
    s = _check_map(saliency)
    r, c = _check_fixations(rows, cols, s.shape)
    orow, ocol = _check_fixations(other_rows, other_cols, s.shape)
    return roc_auc(s[r, c], s[orow, ocol])


def nss(saliency: np.ndarray, rows: np.ndarray, cols: np.ndarray) -> float:
    """Normalised scanpath saliency: mean of the z-scored map at the fixations (0 = chance)."""
    s = _check_map(saliency)
    r, c = _check_fixations(rows, cols, s.shape)
    std = s.std()
    if std <= 0.0:
        return 0.0
    return float(np.mean((s[r, c] - s.mean()) / std))


def cc(saliency: np.ndarray, density: np.ndarray) -> float:
    """Pearson correlation between the map and the fixation density (0 when either is flat)."""
    s = _check_map(saliency)
    d = _check_map(density, "density")
    if s.shape != d.shape:
        raise ValueError(f"`saliency` {s.shape} and `density` {d.shape} must have the same shape")
    s = s - s.mean()
    d = d - d.mean()
    denom = np.sqrt(np.sum(s * s) * np.sum(d * d))
    return float(np.sum(s * d) / denom) if denom > 0 else 0.0


def _as_distribution(m: np.ndarray) -> np.ndarray:
    m = m - min(0.0, float(m.min()))
    total = m.sum()
    return m / total if total > 0 else np.full(m.shape, 1.0 / m.size)


def sim(saliency: np.ndarray, density: np.ndarray) -> float:
    """Similarity (histogram intersection) of the two maps, each scaled to sum 1; 1 = identical."""
    s = _check_map(saliency)
    d = _check_map(density, "density")
    if s.shape != d.shape:
        raise ValueError(f"`saliency` {s.shape} and `density` {d.shape} must have the same shape")
    return float(np.sum(np.minimum(_as_distribution(s), _as_distribution(d))))


def kl_divergence(saliency: np.ndarray, density: np.ndarray) -> float:
    """KL divergence of the map P from the ground truth Q: sum Q log(eps + Q / (P + eps)); 0 = identical."""
    s = _check_map(saliency)
    d = _check_map(density, "density")
    if s.shape != d.shape:
        raise ValueError(f"`saliency` {s.shape} and `density` {d.shape} must have the same shape")
    p = _as_distribution(s)
    q = _as_distribution(d)
    return float(np.sum(q * np.log(KL_EPSILON + q / (p + KL_EPSILON))))


def fixation_density(
    shape: Tuple[int, int], rows: np.ndarray, cols: np.ndarray, *, sigma_px: float
) -> np.ndarray:
    """Ground-truth density: one unit per fixation (duplicates add), blurred by a Gaussian of ``sigma_px``.

    Returns:
        ndarray of shape ``shape``, float64, summing to 1.
    """
    if not (sigma_px > 0):
        raise ValueError(f"`sigma_px` must be > 0; got {sigma_px!r}")
    r, c = _check_fixations(rows, cols, tuple(shape))
    counts = np.zeros(shape, np.float64)
    np.add.at(counts, (r, c), 1.0)
    ksize = 2 * int(np.ceil(3.0 * sigma_px)) + 1
    dens = cv2.GaussianBlur(counts, (ksize, ksize), sigma_px, borderType=cv2.BORDER_CONSTANT)
    return dens / dens.sum()


def centre_bias(shape: Tuple[int, int], *, sigma_fraction: float = 0.25) -> np.ndarray:
    """Centre-bias baseline: an anisotropic Gaussian at the image centre, sigma = fraction of each side.

    Returns:
        ndarray of shape ``shape``, float32, in [0, 1].
    """
    if not (sigma_fraction > 0):
        raise ValueError(f"`sigma_fraction` must be > 0; got {sigma_fraction!r}")
    h, w = int(shape[0]), int(shape[1])
    y = (np.arange(h) - (h - 1) / 2.0) / (sigma_fraction * h)
    x = (np.arange(w) - (w - 1) / 2.0) / (sigma_fraction * w)
    return np.exp(-0.5 * (y[:, None] ** 2 + x[None, :] ** 2)).astype(np.float32)
