"""Real eye fixations: spectral residual beats the centre-bias baseline on a few OSIE photographs."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from overt_attention.saliency import make_saliency_model
from overt_attention.saliency.fixations import centre_bias_model, load_fixation_dataset, read_rgb, score_map, score_models

#: The 24-photograph OSIE sample shipped in the repository (see its README for which images).
OSIE_DIR = Path(__file__).resolve().parents[2] / "data" / "osie-sample"


@pytest.fixture(scope="module")
def dataset():
    assert (OSIE_DIR / "fixations.json").is_file(), f"OSIE data expected at {OSIE_DIR}"
    return load_fixation_dataset(OSIE_DIR)


@pytest.fixture(scope="module")
def scores(dataset):
    models = {"centre": centre_bias_model(), "sr": make_saliency_model("spectralResidual"), "default": make_saliency_model()}
    return score_models(models, dataset[:15], negatives_from=dataset)


def test_dataset_layout(dataset):
    assert len(dataset) == 24
    item = dataset[0]
    assert item.rows.size > 50 and item.rows.min() >= 0 and item.cols.max() < 800


def test_spectral_residual_beats_centre_bias_on_sauc_and_nss(scores):
    assert scores["sr"]["n_images"] == 15
    assert scores["sr"]["sauc"] > scores["centre"]["sauc"] + 0.1
    assert scores["sr"]["nss"] > scores["centre"]["nss"]


def test_the_default_colour_model_scores_at_least_as_the_grey_one(scores):
    # The default (colourSpectralResidual) replaced spectral residual for scanning; on these 15
    # photographs it must not lose sAUC or NSS (the 350-image split: docs/saliency.md).
    print({k: (round(v["sauc"], 3), round(v["nss"], 3)) for k, v in scores.items()})
    assert scores["default"]["sauc"] >= scores["sr"]["sauc"]
    assert scores["default"]["nss"] >= scores["sr"]["nss"]
    assert scores["default"]["sauc"] > scores["centre"]["sauc"] + 0.1
    assert scores["default"]["nss"] > scores["centre"]["nss"]


def test_centre_bias_is_at_chance_on_shuffled_auc(scores):
    assert abs(scores["centre"]["sauc"] - 0.5) < 0.05


def test_human_fixation_map_scores_far_above_models(dataset):
    # Sanity of the scoring path: the fixations' own density map is near the ceiling.
    from overt_attention.saliency import metrics

    item = dataset[0]
    image = read_rgb(item.path)
    dens = metrics.fixation_density(image.shape[:2], item.rows, item.cols, sigma_px=24.0).astype(np.float32)
    others = dataset[1]
    s = score_map(dens, item, other_rows=others.rows, other_cols=others.cols)
    assert s["auc_judd"] > 0.9 and s["nss"] > 2.5 and s["cc"] == pytest.approx(1.0)
