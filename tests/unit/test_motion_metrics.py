"""Motion metrics on synthetic recordings with known answers."""

import math

import numpy as np
import pytest

from overt_attention.evaluation.motion_metrics import (
    count_reversals,
    format_shift_summary,
    shift_metrics,
    shift_metrics_from_samples,
)
from overt_attention.types import JointStateSample

DEG = math.pi / 180.0


def _min_jerk(amplitude, duration, rate_hz=1000.0, tail_s=0.5):
    t = np.arange(0.0, duration + tail_s, 1.0 / rate_hz)
    tau = np.clip(t / duration, 0.0, 1.0)
    return t, amplitude * (10 * tau**3 - 15 * tau**4 + 6 * tau**5)


def test_min_jerk_metrics_match_the_closed_form():
    amplitude, duration = 30 * DEG, 0.5
    t, q = _min_jerk(amplitude, duration)
    m = shift_metrics(t, q, target_rad=amplitude)
    assert m.peak_vel_rad_s == pytest.approx(1.875 * amplitude / duration, rel=1e-3)
    assert m.peak_acc_rad_s2 == pytest.approx(5.7735 * amplitude / duration**2, rel=1e-2)
    # ∫ jerk² dt of the min-jerk profile = 720 Δ² / T⁵
    assert m.jerk_integral_rad2_s5 == pytest.approx(720 * amplitude**2 / duration**5, rel=0.02)
    assert m.overshoot_rad == pytest.approx(0.0, abs=1e-12)
    assert m.reversals == 0
    assert m.settling_time_s == pytest.approx(m.time_to_band_s)
    assert 0.3 < m.time_to_band_s < duration


def test_overshoot_settling_and_reversals_of_a_damped_oscillation():
    t = np.arange(0.0, 5.0, 0.001)
    target = 10 * DEG
    q = target * (1 - np.exp(-2.0 * t) * np.cos(6.0 * t))  # underdamped step
    m = shift_metrics(t, q, target_rad=target, band_rad=0.1 * DEG)
    expected_overshoot = float(np.max(q) - target)
    assert m.overshoot_rad == pytest.approx(expected_overshoot, rel=1e-9)
    assert m.overshoot_rad > 1 * DEG
    inside = np.abs(q - target) <= 0.1 * DEG
    last_out = np.nonzero(~inside)[0][-1]
    assert m.settling_time_s == pytest.approx(t[last_out + 1])
    assert m.settling_time_s > m.time_to_band_s
    assert m.reversals >= 2


def test_never_settling_is_infinite():
    t = np.linspace(0.0, 1.0, 101)
    m = shift_metrics(t, 0.5 * t, target_rad=1.0)
    assert math.isinf(m.settling_time_s) and math.isinf(m.time_to_band_s)


def test_reversals_ignore_noise_below_the_threshold():
    rng = np.random.default_rng(3)
    flat = 0.01 * DEG * rng.standard_normal(500)
    assert count_reversals(flat, threshold_rad=0.2 * DEG) == 0
    zigzag = np.array([0.0, 1.0, 0.0, 1.0, 0.0]) * DEG
    assert count_reversals(zigzag, threshold_rad=0.2 * DEG) == 3


def test_start_time_shifts_the_reported_times():
    t, q = _min_jerk(10 * DEG, 0.4)
    late = shift_metrics(t + 2.0, q, target_rad=10 * DEG, start_s=1.8)
    early = shift_metrics(t, q, target_rad=10 * DEG)
    assert late.time_to_band_s == pytest.approx(early.time_to_band_s + 0.2)


def test_from_joint_state_samples_and_summary_line():
    t, q = _min_jerk(-20 * DEG, 0.45, rate_hz=100.0)
    samples = [JointStateSample(float(a), -0.2, float(b)) for a, b in zip(t, q)]
    m = shift_metrics_from_samples(samples, target_rad=-20 * DEG)
    assert m.amplitude_rad == pytest.approx(-20 * DEG)
    line = format_shift_summary(m, label="shift 3")
    assert line.startswith("shift 3: -20.0 deg, peak 83 deg/s")
    pitch = shift_metrics_from_samples(samples, target_rad=-0.2, joint="pitch")
    assert pitch.peak_vel_rad_s == pytest.approx(0.0)


def test_input_validation():
    with pytest.raises(ValueError, match="same|one length"):
        shift_metrics(np.arange(5.0), np.arange(4.0), target_rad=1.0)
    with pytest.raises(ValueError, match="increase"):
        shift_metrics(np.array([0.0, 1.0, 1.0, 2.0]), np.zeros(4), target_rad=1.0)
    with pytest.raises(ValueError, match="joint"):
        shift_metrics_from_samples([], target_rad=0.0, joint="roll")
