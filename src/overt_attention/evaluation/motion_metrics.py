"""Motion-quality metrics of one gaze shift, from a recorded joint trajectory.

Why: "smooth, quick, bounded" has to be measured, on the commanded trajectory and on what the
joints really did (``/joint_states``), the same way in the tests, the benchmark and the verbose
log. Derivatives come from finite differences of the recorded positions (``np.gradient``, which
handles uneven stamps), so jerk figures depend on the sampling rate: compare recordings taken at
the same rate (the benchmark uses 100 Hz). A position ramp (the original's linear goal) has
velocity steps, so its acceleration and jerk grow without bound as the rate rises.

Definitions (one joint, shift from the first sample toward ``target_rad``):

* peak velocity / acceleration: max |q'|, max |q''|;
* integrated squared jerk: ∫ q'''² dt (trapezoidal), rad²/s⁵;
* overshoot: how far the joint went past the target in the direction of the shift (≥ 0);
* time to band: first time the joint is within ``band_rad`` of the target;
* settling time: the time after which it stays within ``band_rad`` (``inf`` if it never does);
* reversals: direction changes of more than ``reversal_threshold_rad`` (hysteresis, so sensor
  noise does not count).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional, Sequence

import numpy as np

from ..types import JointStateSample

#: Default band for settling and "time to target" (1°).
DEFAULT_BAND_RAD = math.radians(1.0)
#: Default hysteresis for counting a reversal (0.2°).
DEFAULT_REVERSAL_THRESHOLD_RAD = math.radians(0.2)


@dataclass(frozen=True)
class ShiftMetrics:
    """Metrics of one shift of one joint (radians, seconds); times are from the first sample."""

    amplitude_rad: float
    peak_vel_rad_s: float
    peak_acc_rad_s2: float
    jerk_integral_rad2_s5: float
    overshoot_rad: float
    time_to_band_s: float
    settling_time_s: float
    reversals: int
    final_error_rad: float


def shift_metrics(
    t_s: np.ndarray,
    position_rad: np.ndarray,
    *,
    target_rad: float,
    start_s: Optional[float] = None,
    band_rad: float = DEFAULT_BAND_RAD,
    reversal_threshold_rad: float = DEFAULT_REVERSAL_THRESHOLD_RAD,
) -> ShiftMetrics:
    """Metrics of the shift recorded as ``position_rad`` (n,) at times ``t_s`` (n,), toward ``target_rad``.

    ``start_s`` is when the shift was asked for (the first sample by default); times are measured
    from it. Inputs are not modified.
    """
    t = np.asarray(t_s, dtype=float)
    q = np.asarray(position_rad, dtype=float)
    if t.ndim != 1 or q.shape != t.shape:
        raise ValueError(f"`t_s` and `position_rad` must be 1-D of one length; got shapes {t.shape} and {q.shape}")
    if t.size < 4:
        raise ValueError(f"need at least 4 samples to differentiate three times; got {t.size}")
    if np.any(np.diff(t) <= 0.0):
        raise ValueError("`t_s` must increase strictly")
    if not band_rad > 0.0:
        raise ValueError(f"`band_rad` must be > 0; got {band_rad!r}")
    t0 = float(t[0]) if start_s is None else float(start_s)
    vel = np.gradient(q, t)
    acc = np.gradient(vel, t)
    jerk = np.gradient(acc, t)
    jerk_integral = float(np.sum(0.5 * (jerk[1:] ** 2 + jerk[:-1] ** 2) * np.diff(t)))
    direction = math.copysign(1.0, target_rad - q[0]) if target_rad != q[0] else 0.0
    overshoot = max(0.0, float(np.max((q - target_rad) * direction))) if direction else float(np.max(np.abs(q - target_rad)))
    inside = np.abs(q - target_rad) <= band_rad
    time_to_band = float(t[np.argmax(inside)] - t0) if inside.any() else math.inf
    if inside[-1]:
        outside = np.nonzero(~inside)[0]
        settling = float(t[outside[-1] + 1] - t0) if outside.size else float(t[0] - t0)
    else:
        settling = math.inf
    return ShiftMetrics(
        amplitude_rad=float(target_rad - q[0]),
        peak_vel_rad_s=float(np.max(np.abs(vel))),
        peak_acc_rad_s2=float(np.max(np.abs(acc))),
        jerk_integral_rad2_s5=jerk_integral,
        overshoot_rad=overshoot,
        time_to_band_s=time_to_band,
        settling_time_s=settling,
        reversals=count_reversals(q, threshold_rad=reversal_threshold_rad),
        final_error_rad=float(q[-1] - target_rad),
    )


def count_reversals(position_rad: np.ndarray, *, threshold_rad: float = DEFAULT_REVERSAL_THRESHOLD_RAD) -> int:
    """Direction changes of a joint, each counted once it has moved back by more than ``threshold_rad``."""
    q = np.asarray(position_rad, dtype=float)
    if q.size == 0:
        return 0
    direction = 0
    extreme = float(q[0])
    reversals = 0
    for value in q[1:]:
        value = float(value)
        if direction == 0:
            if abs(value - extreme) > threshold_rad:
                direction = 1 if value > extreme else -1
                extreme = value
            continue
        if (value - extreme) * direction > 0.0:
            extreme = value
        elif abs(value - extreme) > threshold_rad:
            reversals += 1
            direction = -direction
            extreme = value
    return reversals


def samples_to_arrays(samples: Sequence[JointStateSample], *, joint: str = "yaw"):
    """(t_s, position_rad) arrays of one joint (``yaw`` or ``pitch``) from joint-state samples."""
    if joint not in ("yaw", "pitch"):
        raise ValueError(f"`joint` must be 'yaw' or 'pitch'; got {joint!r}")
    t = np.array([s.stamp_s for s in samples], dtype=float)
    q = np.array([s.yaw_rad if joint == "yaw" else s.pitch_rad for s in samples], dtype=float)
    return t, q


def shift_metrics_from_samples(
    samples: Sequence[JointStateSample], *, target_rad: float, joint: str = "yaw", **kwargs
) -> ShiftMetrics:
    """:func:`shift_metrics` of one joint of a sequence of :class:`JointStateSample`."""
    t, q = samples_to_arrays(samples, joint=joint)
    return shift_metrics(t, q, target_rad=target_rad, **kwargs)


def format_shift_summary(metrics: ShiftMetrics, *, label: str = "shift") -> str:
    """One line per shift, in degrees, for the verbose log and the benchmark."""
    deg = math.degrees
    return (
        f"{label}: {deg(metrics.amplitude_rad):+.1f} deg, peak {deg(metrics.peak_vel_rad_s):.0f} deg/s, "
        f"acc {deg(metrics.peak_acc_rad_s2):.0f} deg/s2, jerk^2 {metrics.jerk_integral_rad2_s5:.3g} rad2/s5, "
        f"overshoot {deg(metrics.overshoot_rad):.2f} deg, in band {metrics.time_to_band_s:.2f} s, "
        f"settled {metrics.settling_time_s:.2f} s, reversals {metrics.reversals}"
    )


class ShiftRecorder:
    """Collects the measured joint states of one gaze shift and summarises it when it is over.

    Why: the verbose log reports, per gaze shift, what the joints really did, with the same
    metrics as the tests and the benchmark. :meth:`start` opens a shift (and closes the previous
    one, which was then interrupted); :meth:`add` records a joint state and closes the shift
    ``settle_s`` after its planned end. Both return the summary line of a shift they closed, or
    ``None``. The joint that moves more is reported. Samples are bounded by ``max_samples``.
    """

    def __init__(self, *, settle_s: float = 0.3, max_samples: int = 2000) -> None:
        if not (math.isfinite(settle_s) and settle_s >= 0.0):
            raise ValueError(f"`settle_s` must be a finite number >= 0; got {settle_s!r}")
        if not (isinstance(max_samples, int) and max_samples >= 4):
            raise ValueError(f"`max_samples` must be an integer >= 4; got {max_samples!r}")
        self.settle_s = float(settle_s)
        self.max_samples = max_samples
        self._samples: list = []
        self._target: Optional[tuple] = None
        self._start_s = 0.0
        self._end_s = 0.0
        self._label = "shift"

    @property
    def recording(self) -> bool:
        return self._target is not None

    def start(self, now_s: float, target_pitch_rad: float, target_yaw_rad: float, end_s: float,
              *, label: str = "gaze shift") -> Optional[str]:
        """Open a shift toward (pitch, yaw) planned to end at ``end_s``; returns the previous one's line."""
        line = self.finish(interrupted=True)
        self._target = (float(target_pitch_rad), float(target_yaw_rad))
        self._start_s, self._end_s, self._label = float(now_s), float(end_s), label
        self._samples = []
        return line

    def add(self, sample: JointStateSample) -> Optional[str]:
        """Record one measured joint state; returns the summary line when the shift is over."""
        if self._target is None or sample.stamp_s < self._start_s:
            return None
        if self._samples and sample.stamp_s <= self._samples[-1].stamp_s:
            return None  # the same measurement again (the loop ticks faster than the joints)
        if len(self._samples) < self.max_samples:
            self._samples.append(sample)
        if sample.stamp_s >= self._end_s + self.settle_s:
            return self.finish()
        return None

    def finish(self, *, interrupted: bool = False) -> Optional[str]:
        """Close the shift now; its summary line, or None when too few samples were recorded."""
        target, samples = self._target, self._samples
        self._target, self._samples = None, []
        if target is None or len(samples) < 4:
            return None
        pitch = shift_metrics_from_samples(samples, target_rad=target[0], joint="pitch", start_s=self._start_s)
        yaw = shift_metrics_from_samples(samples, target_rad=target[1], joint="yaw", start_s=self._start_s)
        joint, metrics = ("yaw", yaw) if abs(yaw.amplitude_rad) >= abs(pitch.amplitude_rad) else ("pitch", pitch)
        suffix = " (interrupted by the next shift)" if interrupted else ""
        return format_shift_summary(metrics, label=f"{self._label} ({joint})") + suffix
