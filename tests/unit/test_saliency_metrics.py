"""Fixation metrics against small hand-computed cases."""

from __future__ import annotations

import numpy as np
import pytest

from overt_attention.saliency import metrics


def _idx(*pairs):
    rows = np.array([p[0] for p in pairs], np.intp)
    cols = np.array([p[1] for p in pairs], np.intp)
    return rows, cols


def test_roc_auc_counts_ties_as_half():
    assert metrics.roc_auc([3.0], [1.0, 2.0]) == 1.0
    assert metrics.roc_auc([1.0], [2.0, 3.0]) == 0.0
    assert metrics.roc_auc([2.0], [1.0, 2.0, 3.0]) == pytest.approx(0.5)  # 1 below, 1 tie, 1 above
    assert metrics.roc_auc([1.0, 3.0], [2.0]) == pytest.approx(0.5)


def test_auc_judd_hand_case():
    # 2 x 2 map, fixation on the 0.9 pixel; negatives 0.1, 0.5, 0.7 all below: perfect.
    s = np.array([[0.1, 0.9], [0.5, 0.7]])
    assert metrics.auc_judd(s, *_idx((0, 1))) == pytest.approx(1.0)
    # Fixation on 0.5: threshold 0.5 -> TPR 1, FPR 2/3 (0.7 and 0.9 of the negatives 0.1, 0.7, 0.9).
    # Curve (0,0) -> (2/3, 1) -> (1, 1): area = 0.5 * 2/3 * 1 + 1/3 = 2/3.
    assert metrics.auc_judd(s, *_idx((1, 0))) == pytest.approx(2.0 / 3.0)


def test_shuffled_auc_hand_case_and_centre_prior_at_chance():
    s = np.array([[0.0, 1.0, 0.0], [0.0, 0.5, 0.0]])
    pos = _idx((0, 1))
    neg = _idx((1, 1), (0, 0))
    assert metrics.shuffled_auc(s, *pos, *neg) == pytest.approx(1.0)
    # Same locations for positives and negatives: any map scores exactly 0.5.
    centre = metrics.centre_bias((30, 40))
    rng = np.random.default_rng(0)
    r = rng.integers(5, 25, 50)
    c = rng.integers(5, 35, 50)
    assert metrics.shuffled_auc(centre, r, c, r, c) == pytest.approx(0.5)


def test_nss_hand_case():
    s = np.array([[0.0, 0.0], [0.0, 4.0]])  # mean 1, std sqrt(3)
    assert metrics.nss(s, *_idx((1, 1))) == pytest.approx(3.0 / np.sqrt(3.0))
    assert metrics.nss(s, *_idx((0, 0), (1, 1))) == pytest.approx((-1 + 3) / 2 / np.sqrt(3.0))
    assert metrics.nss(np.ones((3, 3)), *_idx((1, 1))) == 0.0


def test_cc_sim_kl_hand_cases():
    d = np.array([[0.0, 1.0], [1.0, 2.0]])
    assert metrics.cc(d, d) == pytest.approx(1.0)
    assert metrics.cc(-d, d) == pytest.approx(-1.0)
    assert metrics.sim(d, d) == pytest.approx(1.0)
    assert metrics.kl_divergence(d, d) == pytest.approx(0.0, abs=1e-12)
    p = np.array([[1.0, 1.0], [1.0, 1.0]])  # uniform 1/4
    q = np.array([[0.0, 0.0], [0.0, 1.0]])  # all mass on one pixel
    assert metrics.sim(p, q) == pytest.approx(0.25)
    assert metrics.kl_divergence(p, q) == pytest.approx(np.log(4.0), rel=1e-9)


def test_fixation_density_sums_to_one_and_peaks_at_fixations():
    dens = metrics.fixation_density((50, 60), *_idx((10, 10), (10, 10), (40, 50)), sigma_px=3.0)
    assert dens.sum() == pytest.approx(1.0)
    assert dens[10, 10] == pytest.approx(2 * dens[40, 50], rel=1e-6)  # duplicates add


def test_centre_bias_peaks_at_centre():
    cb = metrics.centre_bias((31, 41))
    assert np.unravel_index(np.argmax(cb), cb.shape) == (15, 20)
    assert cb.max() == pytest.approx(1.0)


def test_fixations_outside_the_map_are_rejected():
    with pytest.raises(ValueError, match="fixations must lie inside the map of shape"):
        metrics.nss(np.zeros((4, 4)), *_idx((4, 0)))
    with pytest.raises(ValueError, match="at least one fixation"):
        metrics.nss(np.zeros((4, 4)), np.zeros(0, np.intp), np.zeros(0, np.intp))
