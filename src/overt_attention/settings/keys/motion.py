"""Motion keys: gaze-shift timing, dead zone, speed cap, realignment (issue: human-like gaze motion).

Each key lands in one field of :class:`MotionConfig`, the motion layer's settings; the realignment
threshold and the base interface are listed with the core keys in the file (``realignmentThreshold``,
``baseInterface``) but are defined here and land here too. ``docs/motion.md`` explains the design
behind each.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Tuple

from .spec import KeySpec, KeyWord, boolean, choice, number, typed_settings, whole_number

#: The base interfaces: ``moveto`` sends one displacement (ALMotion.moveTo), ``velocity`` streams
#: angular velocities and then a stop (``/cmd_vel``).
class BaseInterface(KeyWord):
    """How the Wheels topic is driven (``baseInterface``)."""

    MOVETO = "moveto"
    VELOCITY = "velocity"


BASE_INTERFACES = tuple(interface.value for interface in BaseInterface)

#: Velocity profiles of a base turn: ``trapezoid`` (constant acceleration ramps, what the robot's
#: own ``moveTo`` and the base plant do) and ``smooth`` (minimum-jerk velocity ramps: the
#: acceleration is continuous and peaks at MaxAccTheta, so the head's counter-rotation is C² too;
#: ramps are 1.875 times longer).
class BaseProfile(KeyWord):
    """The speed profile of a streamed base turn (``baseVelocityProfile``)."""

    SMOOTH = "smooth"
    TRAPEZOID = "trapezoid"


BASE_PROFILES = tuple(profile.value for profile in BaseProfile)

#: Listed among the core keys in the file (the original node's key); lands in :class:`MotionConfig`.
REALIGNMENT_THRESHOLD_KEY = KeySpec(
    "realignmentThreshold", "realignment_threshold_deg", number(0.0, 119.5, low_open=True, unit="degrees"),
    "50", "(0, 119.5] degrees", "head yaw beyond which the base turns so the head comes back to centre")
#: Listed among the core keys in the file; lands in :class:`MotionConfig` (the shells read it there).
BASE_INTERFACE_KEY = KeySpec(
    "baseInterface", "base_interface", choice(BASE_INTERFACES), "moveto", ", ".join(BASE_INTERFACES),
    "how the Wheels topic is driven: relative displacements (naoqi cmd_moveto) or velocities (cmd_vel)",
    to_core=BaseInterface)

KEYS: Tuple[KeySpec, ...] = (
    KeySpec("gazeBaseDuration", "base_duration_s", number(0.05, 5.0, unit="s"), "0.35", "[0.05, 5] s",
            "duration of a vanishingly small gaze shift; a shift lasts this plus gazeDurationPerDegree per degree"),
    KeySpec("gazeDurationPerDegree", "duration_per_deg_s", number(0.0, 0.1, unit="s"), "0.005", "[0, 0.1] s",
            "extra duration per degree of the larger joint change (0.005: 10 deg in 0.40 s, 40 deg in 0.55 s)"),
    KeySpec("gazePeakSpeedFraction", "speed_fraction", number(0.0, 1.0, low_open=True), "0.5", "(0, 1]",
            "peak head joint speed as a fraction of the joint limits; long shifts are slowed to respect it"),
    KeySpec("gazeTrajectoryRate", "sample_rate_hz", number(20.0, 1000.0, unit="Hz"), "50", "[20, 1000] Hz",
            "points per second of the planned head trajectories (each with velocity and acceleration); "
            "a ROS goal leaves out those its quintic interpolation reproduces"),
    KeySpec("gazeDeadZone", "dead_zone_deg", number(0.0, 20.0, unit="degrees"), "2", "[0, 20] degrees",
            "a target closer than this to where the head is already going sends nothing (location mode uses 0.25)"),
    KeySpec("oscillationWindow", "oscillation_window_s", number(0.0, 60.0, low_open=True, unit="s"), "2", "(0, 60] s",
            "window in which reversals of the requested direction are counted, per joint"),
    KeySpec("oscillationMaxReversals", "oscillation_max_reversals", whole_number(0, 100), "2", "[0, 100]",
            "reversals allowed in the window before each further reversal's step is shortened"),
    KeySpec("oscillationStepGain", "oscillation_step_gain", number(0.0, 1.0), "0.5", "[0, 1]",
            "factor shortening each step beyond the allowed reversals (0.5, 0.25, ...); 0 holds at once"),
    KeySpec("oscillationMinStep", "oscillation_min_step_deg", number(0.0, 90.0, unit="degrees"), "5", "[0, 90] degrees",
            "only gaze steps at least this large count for the oscillation guard (smaller ones are tracking jitter)"),
    KeySpec("realignmentEnabled", "realignment_enabled", boolean, "true", "true, false",
            "allow base turns when the target yaw is beyond realignmentThreshold or behind the robot"),
    KeySpec("realignmentCooldown", "realignment_cooldown_s", number(0.0, 600.0, unit="s"), "3", "[0, 600] s",
            "minimum time from the end of one base turn to the start of the next"),
    KeySpec("baseVelocityFraction", "base_vel_fraction", number(0.0, 1.0, low_open=True), "1", "(0, 1]",
            "fraction of the base's MaxVelTheta (1.0 rad/s) a realignment turn uses"),
    KeySpec("baseAccelerationFraction", "base_acc_fraction", number(0.0, 1.0, low_open=True), "1", "(0, 1]",
            "fraction of the base's MaxAccTheta (0.75 rad/s2) a realignment turn uses"),
    KeySpec("baseVelocityProfile", "base_velocity_profile", choice(BASE_PROFILES), "smooth", ", ".join(BASE_PROFILES),
            "speed profile streamed when baseInterface is velocity: smooth (continuous acceleration) or trapezoid",
            to_core=BaseProfile),
    KeySpec("gazeResyncTolerance", "resync_tolerance_deg", number(0.0, 90.0, unit="degrees"), "3", "[0, 90] degrees",
            "when a finished move's goal and the measured head differ by more than this, plan from the measurement"),
)


@dataclass(frozen=True)
@typed_settings(KEYS + (REALIGNMENT_THRESHOLD_KEY, BASE_INTERFACE_KEY))
class MotionConfig:
    """Every constant of the motion layer, with why: the motion keys' values, typed once at load.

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


    base_duration_s: float
    duration_per_deg_s: float
    speed_fraction: float
    sample_rate_hz: float
    dead_zone_deg: float
    oscillation_window_s: float
    oscillation_max_reversals: int
    oscillation_step_gain: float
    oscillation_min_step_deg: float
    realignment_enabled: bool
    realignment_threshold_deg: float
    realignment_cooldown_s: float
    base_vel_fraction: float
    base_acc_fraction: float
    base_interface: BaseInterface
    base_velocity_profile: BaseProfile
    resync_tolerance_deg: float
    base_command_lookahead_s: float = 0.1
    """Not a key: one control tick (``1 / controlRate``), set at load."""

    @property
    def dead_zone_rad(self) -> float:
        return math.radians(self.dead_zone_deg)

    @property
    def realignment_threshold_rad(self) -> float:
        return math.radians(self.realignment_threshold_deg)
