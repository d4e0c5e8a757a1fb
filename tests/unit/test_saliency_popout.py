"""Synthetic pop-out: the first winner (map maximum) lands on the singleton."""

from __future__ import annotations

import functools

import numpy as np
import pytest

from overt_attention.saliency import make_saliency_model
from overt_attention.saliency.popout import POPOUT_KINDS, make_popout_trial, singleton_found

N_TRIALS = 40


@functools.lru_cache(maxsize=None)
def _hit_rate(model_name: str, kind: str, seed: int) -> float:
    rng = np.random.default_rng(seed)
    model = make_saliency_model(model_name)
    hits = [singleton_found(model.compute(t.image), t) for t in (make_popout_trial(kind, rng) for _ in range(N_TRIALS))]
    return float(np.mean(hits))


@pytest.mark.parametrize("kind", ["luminance", "size", "orientation"])
def test_spectral_residual_finds_singletons(kind):
    assert _hit_rate("spectralResidual", kind, seed=100) >= 0.95


@pytest.mark.parametrize("kind", ["luminance", "orientation"])
def test_itti_koch_finds_singletons(kind):
    assert _hit_rate("ittiKoch", kind, seed=200) >= 0.95


def test_itti_koch_finds_isoluminant_colour_singletons():
    assert _hit_rate("ittiKoch", "colour", seed=300) >= 0.90


def test_itti_koch_finds_size_singletons():
    assert _hit_rate("ittiKoch", "size", seed=400) >= 0.95


@pytest.mark.parametrize("seed", [1, 2, 3, 4])
def test_itti_koch_size_singletons_hold_on_other_displays(seed):
    # Not one lucky seed: 160 further displays, each set of 40 at >= 95 %.
    assert _hit_rate("ittiKoch", "size", seed=seed) >= 0.95


def test_grey_model_cannot_see_isoluminant_colour():
    # The colour displays really are isoluminant: spectral residual (grey only) is near chance.
    assert _hit_rate("spectralResidual", "colour", seed=300) <= 0.25


def test_trials_are_reproducible_and_varied():
    a = make_popout_trial("orientation", np.random.default_rng(5))
    b = make_popout_trial("orientation", np.random.default_rng(5))
    c = make_popout_trial("orientation", np.random.default_rng(6))
    np.testing.assert_array_equal(a.image, b.image)
    assert not np.array_equal(a.image, c.image)
    assert a.distractors_rc.shape == (19, 2)


def test_unknown_kind_is_rejected():
    with pytest.raises(ValueError, match="unknown pop-out `kind` 'shape'; expected one of: " + ", ".join(POPOUT_KINDS)):
        make_popout_trial("shape", np.random.default_rng(0))


def test_winner_must_be_on_the_singleton():
    trial = make_popout_trial("luminance", np.random.default_rng(1))
    on_target = np.zeros((48, 64), np.float32)
    r, c = trial.target_rc
    on_target[int(r / 5), int(c / 5)] = 1.0
    assert singleton_found(on_target, trial)
    on_distractor = np.zeros((48, 64), np.float32)
    r, c = trial.distractors_rc[0]
    on_distractor[int(r / 5), int(c / 5)] = 1.0
    assert not singleton_found(on_distractor, trial)
