"""The motion layer's settings: one frozen record, checked once, built from the loaded configuration."""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, replace
from typing import Dict, Optional

from ..config_keys import ALL_KEYS
from ..config_keys.motion import MOTION_FIELDS

#: The base interfaces: ``moveto`` sends one displacement (ALMotion.moveTo), ``velocity`` streams
#: angular velocities and then a stop (``/cmd_vel``). Same names as the ``baseInterface`` key.
BASE_INTERFACES = ("moveto", "velocity")

#: Velocity profiles of a base turn: ``trapezoid`` (constant acceleration ramps, what the robot's
#: own ``moveTo`` and the base plant do) and ``smooth`` (minimum-jerk velocity ramps: the
#: acceleration is continuous and peaks at MaxAccTheta, so the head's counter-rotation is C² too;
#: ramps are 1.875 times longer).
BASE_PROFILES = ("trapezoid", "smooth")


def _key_defaults() -> Dict[str, object]:
    """Each field's default is its key's default, parsed: the key table is the one definition."""
    specs = {spec.key: spec for spec in ALL_KEYS}
    return {field: specs[key].parse(specs[key].default) for key, field in MOTION_FIELDS.items()}


_DEFAULTS = _key_defaults()


@dataclass(frozen=True)
class MotionConfig:
    """Every constant of the motion layer, with why; the defaults are the keys' (``config_keys``).

    Attributes:
        base_duration_s: duration of a vanishing shift (amplitude law T = base + per_deg · Δ°);
            0.35 s is the anchors' proposal M2, between iCub's eyes (0.25 s) and neck (0.75 s).
        duration_per_deg_s: extra duration per degree of the larger joint change (5 ms/°: 10° →
            0.40 s, 40° → 0.55 s, 90° → 0.80 s).
        speed_fraction: peak joint speed as a fraction of the URDF limits (0.5 → 210 °/s yaw).
        sample_rate_hz: points per second of produced trajectories (≥ 20 so a 10–15 Hz bridge
            never sees steps; 50 Hz is ALMotion's own cycle).
        dead_zone_deg: a goal closer than this (largest joint difference) to where the head is
            already going sends nothing (iKinGazeCtrl's neck activation angle is 2.5°).
        oscillation_window_s: window in which direction reversals are counted (anchors M6: 2 s).
        oscillation_max_reversals: reversals per joint allowed in the window before damping.
        oscillation_step_gain: each reversal beyond the allowance shortens the step toward the
            new goal by this factor (0.5 → half, a quarter, ...); once the shortened step falls
            inside the dead zone the head holds. The guard is per joint and counts the direction
            of every request outside the dead zone, held ones included, so a target that keeps
            oscillating keeps the head still until the reversals age out of the window.
        oscillation_min_step_deg: only steps at least this large count as a direction; smaller
            retargets are tracking a person (a detector's jitter of a degree or two), not
            switching between targets, and must not make the guard damp the next real shift.
        realignment_enabled: allow base turns at all (location or scanning may want head only).
        realignment_threshold_deg: a goal yaw beyond this (relative to the base) turns the base
            (the design's ``realignmentThreshold``, 50° by default).
        realignment_cooldown_s: minimum time from the end of one base turn to the start of the
            next, so the base does not twitch (anchors F3: ≥ 3 s).
        base_vel_fraction, base_acc_fraction: fraction of MaxVelTheta / MaxAccTheta a turn uses.
        base_interface: ``moveto`` (one displacement) or ``velocity`` (a stream, then a stop).
            ``moveto`` by default, the real robot's ``naoqi_dcm_driver`` interface.
        base_velocity_profile: the profile streamed on the ``velocity`` interface: ``smooth``
            (acceleration continuous, so the head's counter-rotation is C² as well) or
            ``trapezoid``. A ``moveto`` turn is always modelled as the robot's trapezoid, so the
            head's acceleration then steps by up to MaxAccTheta at the four corners of the turn.
        base_command_lookahead_s: a velocity command asks for the planned speed this far ahead:
            the base ramps toward it during the next command period, so it should equal that
            period (0.1 s at a 10 Hz tick) for the heading to follow the plan without lag.
        resync_tolerance_deg: when the planned move has ended and the measured head differs from
            its goal by more than this, the next move starts from the measurement.
    """

    base_duration_s: float = float(_DEFAULTS["base_duration_s"])
    duration_per_deg_s: float = float(_DEFAULTS["duration_per_deg_s"])
    speed_fraction: float = float(_DEFAULTS["speed_fraction"])
    sample_rate_hz: float = float(_DEFAULTS["sample_rate_hz"])
    dead_zone_deg: float = float(_DEFAULTS["dead_zone_deg"])
    oscillation_window_s: float = float(_DEFAULTS["oscillation_window_s"])
    oscillation_max_reversals: int = int(_DEFAULTS["oscillation_max_reversals"])
    oscillation_step_gain: float = float(_DEFAULTS["oscillation_step_gain"])
    oscillation_min_step_deg: float = float(_DEFAULTS["oscillation_min_step_deg"])
    realignment_enabled: bool = bool(_DEFAULTS["realignment_enabled"])
    realignment_threshold_deg: float = float(_DEFAULTS["realignment_threshold_deg"])
    realignment_cooldown_s: float = float(_DEFAULTS["realignment_cooldown_s"])
    base_vel_fraction: float = float(_DEFAULTS["base_vel_fraction"])
    base_acc_fraction: float = float(_DEFAULTS["base_acc_fraction"])
    base_interface: str = str(_DEFAULTS["base_interface"])
    base_velocity_profile: str = str(_DEFAULTS["base_velocity_profile"])
    base_command_lookahead_s: float = 0.1
    resync_tolerance_deg: float = float(_DEFAULTS["resync_tolerance_deg"])

    def __post_init__(self) -> None:
        problems = []

        def check(name: str, low: float, high: float, *, low_open: bool = False, high_open: bool = False) -> None:
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
                problems.append(f"`{name}` must be a finite number; got {value!r}")
                return
            ok_low = value > low if low_open else value >= low
            ok_high = value < high if high_open else value <= high
            if not (ok_low and ok_high):
                problems.append(
                    f"`{name}` must be in {'(' if low_open else '['}{low:g}, {high:g}{')' if high_open else ']'}; got {value!r}"
                )

        check("base_duration_s", 0.0, 5.0, low_open=True)
        check("duration_per_deg_s", 0.0, 0.1)
        check("speed_fraction", 0.0, 1.0, low_open=True)
        check("sample_rate_hz", 20.0, 1000.0)
        check("dead_zone_deg", 0.0, 20.0)
        check("oscillation_window_s", 0.0, 60.0, low_open=True)
        if isinstance(self.oscillation_max_reversals, bool) or not isinstance(self.oscillation_max_reversals, int) \
                or not 0 <= self.oscillation_max_reversals <= 100:
            problems.append(f"`oscillation_max_reversals` must be an integer in [0, 100]; got {self.oscillation_max_reversals!r}")
        check("oscillation_step_gain", 0.0, 1.0)
        check("oscillation_min_step_deg", 0.0, 90.0)
        if not isinstance(self.realignment_enabled, bool):
            problems.append(f"`realignment_enabled` must be True or False; got {self.realignment_enabled!r}")
        check("realignment_threshold_deg", 0.0, 180.0, low_open=True)
        check("realignment_cooldown_s", 0.0, 600.0)
        check("base_vel_fraction", 0.0, 1.0, low_open=True)
        check("base_acc_fraction", 0.0, 1.0, low_open=True)
        if self.base_interface not in BASE_INTERFACES:
            problems.append(f"`base_interface` must be one of {', '.join(BASE_INTERFACES)}; got {self.base_interface!r}")
        if self.base_velocity_profile not in BASE_PROFILES:
            problems.append(f"`base_velocity_profile` must be one of {', '.join(BASE_PROFILES)}; got {self.base_velocity_profile!r}")
        check("base_command_lookahead_s", 0.0, 1.0)
        check("resync_tolerance_deg", 0.0, 90.0)
        if problems:
            raise ValueError("invalid MotionConfig: " + "; ".join(problems))

    @property
    def dead_zone_rad(self) -> float:
        return math.radians(self.dead_zone_deg)

    @property
    def realignment_threshold_rad(self) -> float:
        return math.radians(self.realignment_threshold_deg)


def motion_config_from(config, *, command_period_s: Optional[float] = None) -> MotionConfig:
    """The :class:`MotionConfig` of a loaded configuration (motion keys, ``realignmentThreshold``, ``baseInterface``).

    ``command_period_s`` (default: one control tick, ``1 / controlRate``) is how far ahead a
    velocity command asks for the planned rate.
    """
    values = {fieldname: config.value(key) for key, fieldname in MOTION_FIELDS.items()}
    values["oscillation_max_reversals"] = int(values["oscillation_max_reversals"])
    period = 1.0 / float(config.control_rate_hz) if command_period_s is None else float(command_period_s)
    return MotionConfig(base_command_lookahead_s=period, **values)


@functools.lru_cache(maxsize=16)
def request_variant(config: MotionConfig, duration_s: Optional[float], dead_zone_deg: Optional[float]) -> MotionConfig:
    """``config`` with one request's own duration and dead zone (checked by the caller).

    A mode asks with the same few values again and again (social's 1 deg dead zone on every
    face): each variant is built once.
    """
    if duration_s is not None:
        config = replace(config, base_duration_s=float(duration_s), duration_per_deg_s=0.0)
    if dead_zone_deg is not None:
        config = replace(config, dead_zone_deg=float(dead_zone_deg))
    return config
