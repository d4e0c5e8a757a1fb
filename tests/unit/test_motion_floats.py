"""The motion layer's float paths give its array paths' values.

A base turn's heading at one time: the gaze plan asks the heading of a single time on every tick
(the float path), sampling a goal asks it of many (the array path); both must be the same profile
(numpy's powers may differ from Python's in the last bit). The duration search's peak speed: the
same value exactly.
"""

from __future__ import annotations

import numpy as np
import pytest

from overt_attention.motion.base_turn import BaseTurnPlan


@pytest.mark.parametrize("profile", ["trapezoid", "smooth"])
def test_the_heading_of_one_time_equals_the_arrays_value(profile):
    rng = np.random.default_rng(7)
    compared = 0
    for _ in range(200):
        turn = BaseTurnPlan(float(rng.uniform(-5, 5)), float(rng.uniform(-3.5, 3.5)) * float(rng.random() > 0.05),
                            float(rng.uniform(0.2, 1.5)), float(rng.uniform(0.3, 3.0)), profile)
        times = np.concatenate([turn.start_s + rng.uniform(-0.5, turn.duration_s + 0.5, 20),
                                [turn.start_s, turn.start_s + turn._ramp_s, turn.end_s,
                                 turn.start_s + turn._ramp_s + turn._cruise_s]])
        arrays = turn.heading_at(times)
        for k, t_s in enumerate(times):
            one = turn.heading_at(float(t_s))
            assert all(isinstance(x, float) for x in one)
            assert one == pytest.approx(tuple(float(a[k]) for a in arrays), rel=1e-12, abs=1e-12), (turn, t_s)
            compared += 1
    assert compared == 200 * 24


def test_the_duration_searchs_float_peak_equals_the_array_peak():
    """The duration search's per-joint peak speed in floats is the array functions' value exactly."""
    from overt_attention.motion.trajectory import peak_abs_velocity, peak_speed_to_rest, quintic_coefficients

    rng = np.random.default_rng(11)
    cases = [tuple(rng.uniform(-2, 2, 4)) + (float(rng.uniform(0.05, 3.0)),) for _ in range(3000)]
    cases += [(0.1, 0.0, 0.0, 0.1, 0.4), (0.0, 0.0, 0.0, 0.3, 0.4)]  # no motion; from rest
    cases += [(0.0, 2.0 * h, 0.0, h, 1.0) for h in (0.2, -0.5)]  # 6h - 3vs = 0: the quintic term vanishes
    for p0, v0, a0, p1, duration_s in cases:
        arrays = float(peak_abs_velocity(quintic_coefficients(p0, v0, a0, p1, 0.0, 0.0, duration_s), duration_s)[0])
        assert peak_speed_to_rest(p0, v0, a0, p1, duration_s) == arrays, (p0, v0, a0, p1, duration_s)
