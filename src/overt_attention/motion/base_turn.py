"""A base turn: a trapezoidal or smooth velocity profile, sent as one displacement or as a velocity stream."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import List, Optional, Tuple

import numpy as np

from ..control.safety import PEPPER_BASE_LIMITS, BaseLimits
from ..types import BaseRotation
from .settings import BASE_PROFILES, MotionConfig
from .trajectory import MIN_JERK_PEAK_SPEED_FACTOR, ArrayLike


@dataclass(frozen=True)
class BaseTurnPlan:
    """A base rotation by ``angle_rad`` starting at ``start_s``, within a speed and acceleration bound.

    One plan, two interfaces: :meth:`displacement_command` is the single ``moveto`` displacement
    (the robot runs its own trapezoidal profile within the same MaxVelTheta/MaxAccTheta), and
    :meth:`velocity_command` is the ``cmd_vel`` stream, sampled each tick, ending with a stop.
    :meth:`heading_at` is the heading profile the head counter-rotation is computed from.

    The profile ramps the speed up over ``ramp_s``, cruises, and ramps down symmetrically; a short
    turn never reaches ``max_vel_rad_s`` (triangular profile).
    """

    start_s: float
    angle_rad: float
    max_vel_rad_s: float = PEPPER_BASE_LIMITS.max_vel_rad_s
    max_acc_rad_s2: float = PEPPER_BASE_LIMITS.max_acc_rad_s2
    profile: str = "trapezoid"
    _ramp_s: float = field(init=False, repr=False)
    _cruise_s: float = field(init=False, repr=False)
    _peak_vel_rad_s: float = field(init=False, repr=False)

    def __post_init__(self) -> None:
        for name in ("start_s", "angle_rad"):
            if not math.isfinite(getattr(self, name)):
                raise ValueError(f"`{name}` must be finite; got {getattr(self, name)!r}")
        for name in ("max_vel_rad_s", "max_acc_rad_s2"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise ValueError(f"`{name}` must be a finite number > 0; got {value!r}")
        if self.profile not in BASE_PROFILES:
            raise ValueError(f"`profile` must be one of {', '.join(BASE_PROFILES)}; got {self.profile!r}")
        k = 1.0 if self.profile == "trapezoid" else MIN_JERK_PEAK_SPEED_FACTOR  # ramp time = k·v/a
        distance = abs(self.angle_rad)
        peak = self.max_vel_rad_s
        if distance < k * peak**2 / self.max_acc_rad_s2:  # the two ramps alone would overshoot
            peak = math.sqrt(distance * self.max_acc_rad_s2 / k)
        ramp = k * peak / self.max_acc_rad_s2
        cruise = (distance - peak * ramp) / peak if peak > 0.0 else 0.0
        object.__setattr__(self, "_ramp_s", ramp)
        object.__setattr__(self, "_cruise_s", max(cruise, 0.0))
        object.__setattr__(self, "_peak_vel_rad_s", peak)

    @classmethod
    def within(cls, start_s: float, angle_rad: float, limits: BaseLimits, config: MotionConfig) -> "BaseTurnPlan":
        """A turn inside ``limits`` scaled by the config's base fractions, with the interface's profile."""
        profile = "trapezoid" if config.base_interface == "moveto" else config.base_velocity_profile
        return cls(start_s, angle_rad, limits.max_vel_rad_s * config.base_vel_fraction,
                   limits.max_acc_rad_s2 * config.base_acc_fraction, profile)

    @property
    def duration_s(self) -> float:
        return 2.0 * self._ramp_s + self._cruise_s

    @property
    def end_s(self) -> float:
        return self.start_s + self.duration_s

    @property
    def peak_vel_rad_s(self) -> float:
        return self._peak_vel_rad_s

    def _shape(self, tau: np.ndarray) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Ramp shape: (distance / (v·ramp), speed / v, acceleration / (v / ramp)) at ramp fraction τ."""
        if self.profile == "trapezoid":
            return 0.5 * tau**2, tau, np.ones_like(tau)
        return (2.5 * tau**4 - 3.0 * tau**5 + tau**6, 10.0 * tau**3 - 15.0 * tau**4 + 6.0 * tau**5,
                30.0 * tau**2 - 60.0 * tau**3 + 30.0 * tau**4)

    def heading_at(self, t_s: ArrayLike):
        """(heading, rate, acceleration) relative to the heading at ``start_s``, for scalar or array t.

        Before the start the turn has not begun (0, 0, 0); after the end it rests at ``angle_rad``.
        """
        if isinstance(t_s, (float, int)):
            return self._heading_floats(float(t_s))
        t = np.asarray(t_s, dtype=float)
        raw = np.atleast_1d(t) - self.start_s
        tt = np.clip(raw, 0.0, self.duration_s)
        sign = 1.0 if self.angle_rad >= 0.0 else -1.0
        ramp, cruise, peak = self._ramp_s, self._cruise_s, self._peak_vel_rad_s
        if ramp <= 0.0:  # a zero turn
            zeros = np.zeros_like(tt)
            result = (zeros, zeros, zeros)
        else:
            up = np.clip(tt / ramp, 0.0, 1.0)
            down = np.clip((self.duration_s - tt) / ramp, 0.0, 1.0)
            s_up, v_up, a_up = self._shape(up)
            s_dn, v_dn, a_dn = self._shape(down)
            in_up = tt <= ramp
            in_down = tt >= ramp + cruise
            pos = np.where(in_up, peak * ramp * s_up,
                           np.where(in_down, abs(self.angle_rad) - peak * ramp * s_dn, peak * ramp * 0.5 + peak * (tt - ramp)))
            vel = np.where(in_up, peak * v_up, np.where(in_down, peak * v_dn, peak))
            acc = np.where(in_up, peak / ramp * a_up, np.where(in_down, -peak / ramp * a_dn, 0.0))
            acc = np.where((raw < 0.0) | (raw >= self.duration_s), 0.0, acc)
            result = (sign * pos, sign * vel, sign * acc)
        if t.ndim == 0:
            return tuple(float(x[0]) for x in result)
        return result

    def _heading_floats(self, t_s: float) -> Tuple[float, float, float]:
        """:meth:`heading_at` of one time in plain floats (the same operations): a gaze state is
        asked for a single time on every tick, where numpy's overhead on one element is most of it."""
        raw = t_s - self.start_s
        tt = min(max(raw, 0.0), self.duration_s)
        ramp, cruise, peak = self._ramp_s, self._cruise_s, self._peak_vel_rad_s
        if ramp <= 0.0:
            return 0.0, 0.0, 0.0
        sign = 1.0 if self.angle_rad >= 0.0 else -1.0
        if tt <= ramp:
            s_up, v_up, a_up = self._shape_floats(min(max(tt / ramp, 0.0), 1.0))
            pos, vel, acc = peak * ramp * s_up, peak * v_up, peak / ramp * a_up
        elif tt >= ramp + cruise:
            s_dn, v_dn, a_dn = self._shape_floats(min(max((self.duration_s - tt) / ramp, 0.0), 1.0))
            pos, vel, acc = abs(self.angle_rad) - peak * ramp * s_dn, peak * v_dn, -peak / ramp * a_dn
        else:
            pos, vel, acc = peak * ramp * 0.5 + peak * (tt - ramp), peak, 0.0
        if raw < 0.0 or raw >= self.duration_s:
            acc = 0.0
        return sign * pos, sign * vel, sign * acc

    def _shape_floats(self, tau: float) -> Tuple[float, float, float]:
        if self.profile == "trapezoid":
            return 0.5 * tau**2, tau, 1.0
        return (2.5 * tau**4 - 3.0 * tau**5 + tau**6, 10.0 * tau**3 - 15.0 * tau**4 + 6.0 * tau**5,
                30.0 * tau**2 - 60.0 * tau**3 + 30.0 * tau**4)

    def displacement_command(self) -> BaseRotation:
        """The whole turn as one ``moveto`` displacement."""
        return BaseRotation(angle_rad=self.angle_rad)

    def velocity_command(self, now_s: float, *, lookahead_s: float = 0.0) -> BaseRotation:
        """The ``cmd_vel`` command for this tick: the planned rate ``lookahead_s`` ahead, a stop at the end."""
        if now_s >= self.end_s:
            return BaseRotation(stop=True)
        _, rate, _ = self.heading_at(min(now_s + lookahead_s, self.end_s))
        return BaseRotation(angular_vel_rad_s=float(rate))

    def velocity_stream(self, rate_hz: float, *, lookahead_s: Optional[float] = None) -> List[Tuple[float, BaseRotation]]:
        """The whole ``cmd_vel`` stream at ``rate_hz``: (time, command) pairs, the last one a stop."""
        if not rate_hz > 0.0:
            raise ValueError(f"`rate_hz` must be > 0; got {rate_hz!r}")
        period = 1.0 / rate_hz
        ahead = period if lookahead_s is None else lookahead_s
        count = int(math.ceil(self.duration_s * rate_hz - 1e-9))
        stream = [(self.start_s + k * period, self.velocity_command(self.start_s + k * period, lookahead_s=ahead))
                  for k in range(count)]
        stream.append((self.end_s, BaseRotation(stop=True)))
        return stream
