"""Minimum-jerk quintics: planned from any (position, velocity, acceleration) state, sampled by time.

A new target in the middle of a movement continues without a jump in commanded velocity or
acceleration (C²). Joint arrays are ``[pitch, yaw]``; radians and seconds.
"""

from __future__ import annotations

import math
from typing import List, Optional, Sequence, Tuple, Union

import numpy as np

#: Index of each joint in the ``[pitch, yaw]`` arrays of this package.
PITCH = 0
YAW = 1

#: Peak speed of a rest-to-rest minimum-jerk move, in units of amplitude / duration.
MIN_JERK_PEAK_SPEED_FACTOR = 1.875

ArrayLike = Union[float, Sequence[float], np.ndarray]


def quintic_coefficients(
    p0: ArrayLike, v0: ArrayLike, a0: ArrayLike, p1: ArrayLike, v1: ArrayLike, a1: ArrayLike, duration_s: float
) -> np.ndarray:
    """Coefficients of the quintic joining state (p0, v0, a0) to (p1, v1, a1) in ``duration_s``.

    Returned in *normalised* time τ = t / duration_s (better conditioned than powers of t):
    ``q(τ) = Σ c[k] τ^k``, an ndarray of shape (6, n) for n joints (n = 1 for scalars). With
    v1 = a1 = 0 and v0 = a0 = 0 this is the minimum-jerk profile 10τ³ − 15τ⁴ + 6τ⁵. The states may
    also be arrays of shape (m, n) with ``duration_s`` of shape (m, 1): m segments at once, each
    with its own duration (shape (6, m, n)).
    """
    if not np.all(np.asarray(duration_s) > 0.0):
        raise ValueError(f"`duration_s` must be > 0; got {duration_s!r}")
    p0, v0, a0, p1, v1, a1 = (np.atleast_1d(np.asarray(x, dtype=float)) for x in (p0, v0, a0, p1, v1, a1))
    h = p1 - p0
    vs, ve = v0 * duration_s, v1 * duration_s
    as_, ae = a0 * duration_s**2, a1 * duration_s**2
    return np.stack(
        [
            p0,
            vs,
            0.5 * as_,
            10.0 * h - 6.0 * vs - 4.0 * ve - 1.5 * as_ + 0.5 * ae,
            -15.0 * h + 8.0 * vs + 7.0 * ve + 1.5 * as_ - ae,
            6.0 * h - 3.0 * vs - 3.0 * ve - 0.5 * as_ + 0.5 * ae,
        ]
    )


def evaluate_quintic(coefficients: np.ndarray, duration_s: float, tau: np.ndarray) -> Tuple[np.ndarray, ...]:
    """(q, qd, qdd) of normalised quintic ``coefficients`` (6, n) at normalised times ``tau`` (m,).

    Each result has shape (m, n); derivatives are with respect to real time (rad/s, rad/s²).
    """
    c = coefficients
    tau = np.asarray(tau, dtype=float)[:, None]
    q = c[0] + tau * (c[1] + tau * (c[2] + tau * (c[3] + tau * (c[4] + tau * c[5]))))
    dq = c[1] + tau * (2 * c[2] + tau * (3 * c[3] + tau * (4 * c[4] + tau * 5 * c[5])))
    ddq = 2 * c[2] + tau * (6 * c[3] + tau * (12 * c[4] + tau * 20 * c[5]))
    return q, dq / duration_s, ddq / duration_s**2


def _cubic_roots_in_unit(a: float, b: float, c: float, d: float) -> List[float]:
    """Real roots in [0, 1] of a·τ³ + b·τ² + c·τ + d with a != 0, in closed form (Cardano / Viète).

    Two joints per shift and one root finding per candidate duration: plain floats cost a few
    microseconds where a numpy eigenvalue solve costs tens. Each root is polished by one Newton
    step; a root slightly off moves the velocity extremum only to second order.
    """
    b, c, d = b / a, c / a, d / a
    shift = b / 3.0
    p = c - b * shift
    q = 2.0 * shift**3 - shift * c + d
    disc = (q / 2.0) ** 2 + (p / 3.0) ** 3
    if disc > 0.0:
        root = math.sqrt(disc)
        roots = [math.copysign(abs(-q / 2.0 + root) ** (1.0 / 3.0), -q / 2.0 + root)
                 + math.copysign(abs(-q / 2.0 - root) ** (1.0 / 3.0), -q / 2.0 - root) - shift]
    else:
        r = math.sqrt(max(-p / 3.0, 0.0))
        if r == 0.0:
            roots = [-shift]
        else:
            angle = math.acos(max(-1.0, min(1.0, -q / (2.0 * r**3))))
            roots = [2.0 * r * math.cos((angle - 2.0 * math.pi * k) / 3.0) - shift for k in range(3)]
    polished = []
    for x in roots:
        slope = (3.0 * x + 2.0 * b) * x + c
        if slope != 0.0:
            x -= (((x + b) * x + c) * x + d) / slope
        if 0.0 <= x <= 1.0:
            polished.append(x)
    return polished


def peak_abs_velocity(coefficients: np.ndarray, duration_s: float) -> np.ndarray:
    """Exact max |q'(t)| over the segment, per joint: velocity extrema sit at the ends or where q'' = 0."""
    columns = np.asarray(coefficients, dtype=float).T.tolist()
    peaks = np.zeros(len(columns))
    for j, (_, c1, c2, c3, c4, c5) in enumerate(columns):
        # q''(τ) = 2c2 + 6c3 τ + 12c4 τ² + 20c5 τ³
        if c5 != 0.0:
            candidates = [0.0, 1.0] + _cubic_roots_in_unit(20.0 * c5, 12.0 * c4, 6.0 * c3, 2.0 * c2)
        else:
            poly = np.trim_zeros(np.array([12.0 * c4, 6.0 * c3, 2.0 * c2]), "f")
            roots = np.roots(poly) if poly.size > 1 else np.zeros(0)
            candidates = [0.0, 1.0] + [float(r.real) for r in roots if abs(r.imag) < 1e-9 and 0.0 <= r.real <= 1.0]
        peaks[j] = max(abs(c1 + t * (2 * c2 + t * (3 * c3 + t * (4 * c4 + t * 5 * c5)))) for t in candidates) / duration_s
    return peaks


def peak_speed_to_rest(p0: float, v0: float, a0: float, p1: float, duration_s: float) -> float:
    """:func:`peak_abs_velocity` of one joint's quintic from (p0, v0, a0) to p1 at rest, in floats.

    The duration search asks this for each candidate duration; built from the same expressions as
    :func:`quintic_coefficients` and :func:`peak_abs_velocity`, without a numpy array per call.
    """
    h, vs, as_ = p1 - p0, v0 * duration_s, a0 * duration_s**2
    c1, c2 = vs, 0.5 * as_
    c3 = 10.0 * h - 6.0 * vs - 1.5 * as_
    c4 = -15.0 * h + 8.0 * vs + 1.5 * as_
    c5 = 6.0 * h - 3.0 * vs - 0.5 * as_
    if c5 != 0.0:
        candidates = [0.0, 1.0] + _cubic_roots_in_unit(20.0 * c5, 12.0 * c4, 6.0 * c3, 2.0 * c2)
    else:
        return float(peak_abs_velocity(np.array([[p0], [c1], [c2], [c3], [c4], [c5]]), duration_s)[0])
    return max(abs(c1 + t * (2 * c2 + t * (3 * c3 + t * (4 * c4 + t * 5 * c5)))) for t in candidates) / duration_s


class MinJerkTrajectory:
    """A quintic per joint from an arbitrary (pos, vel, acc) state to rest at a goal.

    Plan once, sample by time (ruckig's ``at_time``): ``plan`` solves the boundary conditions,
    ``at(t)`` gives (q, qd, qdd) for a scalar or an array of times. Because the start may carry
    velocity and acceleration, a trajectory re-planned from the state of the previous one at the
    retarget instant joins it without a jump in velocity or acceleration.

    Times given to :meth:`at` are on the same clock as ``start_s`` (0 by default, so ``at(t)`` is
    then time since the start); they are clamped to [start_s, end_s]: before the start the start
    state is returned, after the end the goal at rest.
    """

    #: One quintic from ``start_s`` to ``end_s`` (what :func:`~.duration.sample_head_trajectory` asks).
    one_quintic = True

    def __init__(self, coefficients: np.ndarray, duration_s: float, *, start_s: float = 0.0, scalar: bool = False):
        self._c = np.asarray(coefficients, dtype=float)
        self.duration_s = float(duration_s)
        self.start_s = float(start_s)
        self._scalar = scalar
        self._columns: Optional[List[List[float]]] = None  # the coefficients per joint as floats, on first use

    @classmethod
    def plan(
        cls,
        start_pos: ArrayLike,
        start_vel: ArrayLike,
        start_acc: ArrayLike,
        goal_pos: ArrayLike,
        duration_s: float,
        *,
        start_s: float = 0.0,
    ) -> "MinJerkTrajectory":
        """Solve the quintic from (start_pos, start_vel, start_acc) to rest at ``goal_pos``.

        Args:
            start_pos, start_vel, start_acc: start state per joint (rad, rad/s, rad/s²), scalars
                or arrays of equal shape (n,).
            goal_pos: goal per joint (rad); velocity and acceleration there are zero.
            duration_s: duration of the move, > 0.
            start_s: clock time at which the move starts.
        """
        values = [np.asarray(x, dtype=float) for x in (start_pos, start_vel, start_acc, goal_pos)]
        if not all(np.all(np.isfinite(v)) for v in values):
            raise ValueError(f"start and goal must be finite; got {[v.tolist() for v in values]}")
        if not (math.isfinite(duration_s) and duration_s > 0.0):
            raise ValueError(f"`duration_s` must be a finite number > 0; got {duration_s!r}")
        scalar = all(v.ndim == 0 for v in values)
        shapes = {np.atleast_1d(v).shape for v in values}
        if len(shapes) != 1 or len(next(iter(shapes))) != 1:
            raise ValueError(f"start and goal must be scalars or arrays of one shape (n,); got shapes {sorted(shapes)}")
        zeros = np.zeros_like(np.atleast_1d(values[3]))
        coefficients = quintic_coefficients(values[0], values[1], values[2], values[3], zeros, zeros, duration_s)
        return cls(coefficients, duration_s, start_s=start_s, scalar=scalar)

    @property
    def end_s(self) -> float:
        return self.start_s + self.duration_s

    @property
    def goal(self):
        """Goal position per joint (ndarray (n,), or a float for a scalar plan)."""
        goal = self._c.sum(axis=0)
        return float(goal[0]) if self._scalar else goal

    def at(self, t_s: ArrayLike):
        """(q, qd, qdd) at time(s) ``t_s``: shape (n,) for a scalar time, (m, n) for m times.

        A trajectory planned from scalars drops the joint axis (a float, or shape (m,)).
        """
        t = np.asarray(t_s, dtype=float)
        tau = np.clip((np.atleast_1d(t) - self.start_s) / self.duration_s, 0.0, 1.0)
        q, qd, qdd = evaluate_quintic(self._c, self.duration_s, tau)
        if self._scalar:
            q, qd, qdd = q[:, 0], qd[:, 0], qdd[:, 0]
        if t.ndim == 0:
            q, qd, qdd = q[0], qd[0], qdd[0]
            if self._scalar:
                return float(q), float(qd), float(qdd)
        return q, qd, qdd

    def state_floats(self, t_s: float) -> Tuple[Tuple[float, ...], Tuple[float, ...], Tuple[float, ...]]:
        """(q, qd, qdd) per joint at one time, as tuples of floats: :meth:`at`'s values without arrays.

        The planner asks for the head's state once per request; for two joints plain floats are
        several times cheaper than numpy's small-array calls.
        """
        if self._columns is None:
            self._columns = self._c.T.tolist()
        tau = min(max((float(t_s) - self.start_s) / self.duration_s, 0.0), 1.0)
        T = self.duration_s
        q, qd, qdd = [], [], []
        for c0, c1, c2, c3, c4, c5 in self._columns:
            q.append(c0 + tau * (c1 + tau * (c2 + tau * (c3 + tau * (c4 + tau * c5)))))
            qd.append((c1 + tau * (2 * c2 + tau * (3 * c3 + tau * (4 * c4 + tau * 5 * c5)))) / T)
            qdd.append((2 * c2 + tau * (6 * c3 + tau * (12 * c4 + tau * 20 * c5))) / T**2)
        return tuple(q), tuple(qd), tuple(qdd)

    def peak_speed(self):
        """Exact peak |velocity| per joint over the move (rad/s)."""
        peaks = peak_abs_velocity(self._c, self.duration_s)
        return float(peaks[0]) if self._scalar else peaks
