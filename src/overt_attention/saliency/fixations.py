"""Scoring saliency models against recorded human eye fixations (the OSIE data layout).

The data folder holds ``stimuli/<name>.jpg`` and ``fixations.json``:
``{"<name>.jpg": [{"fix_x": [...], "fix_y": [...], "fix_duration_ms": [...]}, ...], ...}`` with
1-based pixel coordinates (x to the right, y down), one entry per observer. Used by
``tools/score_saliency.py`` and by the tests; nothing here is on the robot's path.
"""

from __future__ import annotations

import json
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Dict, List, Optional, Sequence, Tuple, Union

import cv2
import numpy as np

from . import metrics
from ._base import SaliencyModel, resize_map

DENSITY_SIGMA_PX = 24.0
"""Ground-truth blur: one degree of visual angle in the OSIE viewing geometry (about 24 px)."""

METRIC_NAMES = ("auc_judd", "sauc", "nss", "cc", "sim", "kl")
"""Metrics reported per model, in table order."""


@dataclass(frozen=True)
class FixationImage:
    """One photograph and every observer's fixations on it, as 0-based (row, col) pixel indices."""

    name: str
    path: Path
    rows: np.ndarray
    cols: np.ndarray


def load_fixation_dataset(data_dir: Union[str, Path]) -> List[FixationImage]:
    """Read ``fixations.json`` and locate the photographs; sorted by image name.

    Raises:
        FileNotFoundError: naming the missing file.
    """
    root = Path(data_dir)
    fix_file = root / "fixations.json"
    if not fix_file.is_file():
        raise FileNotFoundError(f"`data_dir` must hold fixations.json and stimuli/; no {fix_file}")
    with open(fix_file, encoding="utf-8") as f:
        raw = json.load(f)
    out = []
    for name in sorted(raw):
        path = root / "stimuli" / name
        if not path.is_file():
            raise FileNotFoundError(f"fixations.json names {name!r} but {path} does not exist")
        xs = np.concatenate([np.asarray(s["fix_x"], float) for s in raw[name]] or [np.zeros(0)])
        ys = np.concatenate([np.asarray(s["fix_y"], float) for s in raw[name]] or [np.zeros(0)])
        rows = np.round(ys - 1.0).astype(np.intp)  # 1-based (x, y) to 0-based (row, col)
        cols = np.round(xs - 1.0).astype(np.intp)
        out.append(FixationImage(name=name, path=path, rows=rows, cols=cols))
    return out


def read_rgb(path: Path) -> np.ndarray:
    """Load a photograph as an (H, W, 3) uint8 RGB array."""
    bgr = cv2.imread(str(path), cv2.IMREAD_COLOR)
    if bgr is None:
        raise FileNotFoundError(f"cannot read image {path}")
    return cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB)


def _inside(rows: np.ndarray, cols: np.ndarray, shape: Tuple[int, int]) -> Tuple[np.ndarray, np.ndarray]:
    keep = (rows >= 0) & (cols >= 0) & (rows < shape[0]) & (cols < shape[1])
    return rows[keep], cols[keep]


def score_map(
    saliency: np.ndarray,
    item: FixationImage,
    *,
    other_rows: np.ndarray,
    other_cols: np.ndarray,
    density: Optional[np.ndarray] = None,
) -> Dict[str, float]:
    """All metrics of one map (already at the photograph's resolution) against one image's fixations."""
    shape = saliency.shape
    rows, cols = _inside(item.rows, item.cols, shape)
    orow, ocol = _inside(other_rows, other_cols, shape)
    if density is None:
        density = metrics.fixation_density(shape, rows, cols, sigma_px=DENSITY_SIGMA_PX)
    return {
        "auc_judd": metrics.auc_judd(saliency, rows, cols),
        "sauc": metrics.shuffled_auc(saliency, rows, cols, orow, ocol),
        "nss": metrics.nss(saliency, rows, cols),
        "cc": metrics.cc(saliency, density),
        "sim": metrics.sim(saliency, density),
        "kl": metrics.kl_divergence(saliency, density),
    }


MapFunction = Callable[[np.ndarray], np.ndarray]


def score_models(
    models: Dict[str, Union[SaliencyModel, MapFunction]],
    dataset: Sequence[FixationImage],
    *,
    negatives_from: Optional[Sequence[FixationImage]] = None,
    progress: Optional[Callable[[int, int], None]] = None,
) -> Dict[str, Dict[str, float]]:
    """Mean of every metric per model over ``dataset``, plus ``time_ms`` (median compute time per image).

    Args:
        models: name -> a :class:`SaliencyModel`, or a function image -> map (e.g. the centre bias).
        dataset: the images to score.
        negatives_from: images whose fixations serve as sAUC negatives (each image's own fixations
            are excluded); default ``dataset``.
        progress: called with (done, total) after each image.

    Returns:
        name -> {metric: mean value, "time_ms": median milliseconds, "n_images": count}.
    """
    pool = list(negatives_from) if negatives_from is not None else list(dataset)
    all_rows = np.concatenate([p.rows for p in pool])
    all_cols = np.concatenate([p.cols for p in pool])
    owner = np.concatenate([np.full(p.rows.size, i) for i, p in enumerate(pool)])
    index = {p.name: i for i, p in enumerate(pool)}
    sums: Dict[str, Dict[str, List[float]]] = {m: {k: [] for k in METRIC_NAMES + ("time_ms",)} for m in models}
    for n, item in enumerate(dataset):
        image = read_rgb(item.path)
        shape = image.shape[:2]
        others = owner != index.get(item.name, -1)
        rows, cols = _inside(item.rows, item.cols, shape)
        density = metrics.fixation_density(shape, rows, cols, sigma_px=DENSITY_SIGMA_PX)
        for name, model in models.items():
            start = time.perf_counter()
            if isinstance(model, SaliencyModel):
                raw = model.compute(image)
            else:
                raw = np.asarray(model(image), np.float32)
            elapsed_ms = (time.perf_counter() - start) * 1e3
            full = resize_map(raw.astype(np.float32), shape)
            scores = score_map(
                full, item, other_rows=all_rows[others], other_cols=all_cols[others], density=density
            )
            for k, v in scores.items():
                sums[name][k].append(v)
            sums[name]["time_ms"].append(elapsed_ms)
        if progress is not None:
            progress(n + 1, len(dataset))
    out: Dict[str, Dict[str, float]] = {}
    for name, per in sums.items():
        out[name] = {k: float(np.mean(v)) for k, v in per.items() if k != "time_ms"}
        out[name]["time_ms"] = float(np.median(per["time_ms"]))
        out[name]["n_images"] = float(len(dataset))
    return out


def centre_bias_model(*, sigma_fraction: float = 0.25) -> MapFunction:
    """The centre-bias baseline as a map function: a Gaussian at the centre, blind to the content."""

    def _centre(image: np.ndarray) -> np.ndarray:
        return metrics.centre_bias(image.shape[:2], sigma_fraction=sigma_fraction)

    return _centre
