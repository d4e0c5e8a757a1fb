#!/usr/bin/env python3
"""Learn the AIM saliency model's basis offline and store it small (data/aim_basis.npz).

Bruce & Tsotsos learn an ICA basis from natural-image patches. The photographs here are the colour
photographs that ship inside scikit-image (``skimage.data``), never the fixation benchmark's images,
so scores on the benchmark stay honest. Steps: resize each photograph to the model's working width,
draw random p x p RGB patches, remove each patch's mean colour per channel (AIM's histograms ignore
offsets; this spends the components on structure), PCA keeping 95 % of the variance (SMILER's
``jade950`` recipe), then symmetric FastICA (log-cosh contrast) on the whitened data. Deterministic
for a given ``--seed``.

    python tools/learn_aim_basis.py --out data/aim_basis.npz
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

PHOTOGRAPHS = ("astronaut", "chelsea", "coffee", "rocket", "stereo_motorcycle")
"""Natural colour photographs shipped in scikit-image's package folder (no download)."""


def _patches(rng: np.random.Generator, *, patch_px: int, width_px: int, per_image: int) -> np.ndarray:
    import skimage.data
    from skimage.transform import resize

    images = []
    for name in PHOTOGRAPHS:
        loaded = getattr(skimage.data, name)()
        images.extend(loaded[:2] if isinstance(loaded, tuple) else [loaded])  # stereo: left, right
    out = []
    for img in images:
        h = int(round(img.shape[0] * width_px / img.shape[1]))
        small = resize(img, (h, width_px, 3), anti_aliasing=True).astype(np.float32)  # in [0, 1]
        rows = rng.integers(0, h - patch_px + 1, per_image)
        cols = rng.integers(0, width_px - patch_px + 1, per_image)
        for r, c in zip(rows, cols):
            out.append(small[r : r + patch_px, c : c + patch_px, :])
    x = np.stack(out).astype(np.float64)  # (N, p, p, 3)
    x -= x.mean(axis=(1, 2), keepdims=True)
    return x.reshape(len(x), -1)


def _fast_ica(z: np.ndarray, rng: np.random.Generator, *, iterations: int) -> np.ndarray:
    """Symmetric FastICA (Hyvarinen 1999) with g = tanh on whitened data z (N, K); returns W (K, K)."""
    k = z.shape[1]
    w, _ = np.linalg.qr(rng.normal(size=(k, k)))
    for _ in range(iterations):
        wx = z @ w.T
        g = np.tanh(wx)
        g_prime = 1.0 - g * g
        w_new = (g.T @ z) / len(z) - g_prime.mean(axis=0)[:, None] * w
        u, _, vt = np.linalg.svd(w_new)
        w_new = u @ vt  # symmetric decorrelation
        converged = np.max(np.abs(np.abs(np.sum(w_new * w, axis=1)) - 1.0)) < 1e-6
        w = w_new
        if converged:
            break
    return w


def learn_basis(
    *, patch_px: int, width_px: int, variance_kept: float, per_image: int, iterations: int, seed: int
) -> np.ndarray:
    """Filters of shape (K, p, p, 3): rows of W_ica @ whitening, applied to raw RGB patches."""
    rng = np.random.default_rng(seed)
    x = _patches(rng, patch_px=patch_px, width_px=width_px, per_image=per_image)
    x -= x.mean(axis=0)
    cov = x.T @ x / len(x)
    evals, evecs = np.linalg.eigh(cov)
    order = np.argsort(evals)[::-1]
    evals, evecs = evals[order], evecs[:, order]
    k = int(np.searchsorted(np.cumsum(evals) / evals.sum(), variance_kept) + 1)
    whiten = (evecs[:, :k] / np.sqrt(evals[:k])).T  # (K, P)
    w_ica = _fast_ica(x @ whiten.T, rng, iterations=iterations)
    filters = w_ica @ whiten
    return filters.reshape(k, patch_px, patch_px, 3).astype(np.float32)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path(__file__).resolve().parent.parent / "data" / "aim_basis.npz")
    parser.add_argument("--patch-px", type=int, default=7, help="patch side in working pixels")
    parser.add_argument("--width-px", type=int, default=128, help="working width of the model")
    parser.add_argument("--variance", type=float, default=0.95, help="PCA variance kept")
    parser.add_argument("--per-image", type=int, default=8000, help="patches drawn per photograph")
    parser.add_argument("--iterations", type=int, default=400, help="FastICA iterations at most")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    filters = learn_basis(
        patch_px=args.patch_px,
        width_px=args.width_px,
        variance_kept=args.variance,
        per_image=args.per_image,
        iterations=args.iterations,
        seed=args.seed,
    )
    args.out.parent.mkdir(parents=True, exist_ok=True)
    np.savez_compressed(
        args.out,
        filters=filters,
        patch_px=np.int32(args.patch_px),
        width_px=np.int32(args.width_px),
        variance_kept=np.float32(args.variance),
        photographs=np.array(PHOTOGRAPHS),
    )
    print(f"{filters.shape[0]} components of {args.patch_px}x{args.patch_px}x3 -> {args.out} "
          f"({args.out.stat().st_size} bytes)")


if __name__ == "__main__":
    main()
