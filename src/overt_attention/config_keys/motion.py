"""Motion keys: gaze-shift timing, dead zone, speed cap, realignment (issue: human-like gaze motion).

Each key maps to one field of :class:`~overt_attention.motion.MotionConfig` (``MOTION_FIELDS``);
the realignment threshold and the base interface are core keys (``realignmentThreshold``,
``baseInterface``) and are mapped there too. ``docs/motion.md`` explains the design behind each.
"""

from __future__ import annotations

from typing import Dict, Tuple

from .spec import KeySpec, boolean, choice, number, whole_number


KEYS: Tuple[KeySpec, ...] = (
    KeySpec("gazeBaseDuration", None, number(0.05, 5.0, unit="s"), "0.35", "[0.05, 5] s",
            "duration of a vanishingly small gaze shift; a shift lasts this plus gazeDurationPerDegree per degree"),
    KeySpec("gazeDurationPerDegree", None, number(0.0, 0.1, unit="s"), "0.005", "[0, 0.1] s",
            "extra duration per degree of the larger joint change (0.005: 10 deg in 0.40 s, 40 deg in 0.55 s)"),
    KeySpec("gazePeakSpeedFraction", None, number(0.0, 1.0, low_open=True), "0.5", "(0, 1]",
            "peak head joint speed as a fraction of the joint limits; long shifts are slowed to respect it"),
    KeySpec("gazeTrajectoryRate", None, number(20.0, 1000.0, unit="Hz"), "50", "[20, 1000] Hz",
            "points per second of the head trajectories sent (each with velocity and acceleration)"),
    KeySpec("gazeDeadZone", None, number(0.0, 20.0, unit="degrees"), "2", "[0, 20] degrees",
            "a target closer than this to where the head is already going sends nothing (location mode uses 0.25)"),
    KeySpec("oscillationWindow", None, number(0.0, 60.0, low_open=True, unit="s"), "2", "(0, 60] s",
            "window in which reversals of the requested direction are counted, per joint"),
    KeySpec("oscillationMaxReversals", None, whole_number(0, 100), "2", "[0, 100]",
            "reversals allowed in the window before each further reversal's step is shortened"),
    KeySpec("oscillationStepGain", None, number(0.0, 1.0), "0.5", "[0, 1]",
            "factor shortening each step beyond the allowed reversals (0.5, 0.25, ...); 0 holds at once"),
    KeySpec("oscillationMinStep", None, number(0.0, 90.0, unit="degrees"), "5", "[0, 90] degrees",
            "only gaze steps at least this large count for the oscillation guard (smaller ones are tracking jitter)"),
    KeySpec("realignmentEnabled", None, boolean, "true", "true, false",
            "allow base turns when the target yaw is beyond realignmentThreshold or behind the robot"),
    KeySpec("realignmentCooldown", None, number(0.0, 600.0, unit="s"), "3", "[0, 600] s",
            "minimum time from the end of one base turn to the start of the next"),
    KeySpec("baseVelocityFraction", None, number(0.0, 1.0, low_open=True), "1", "(0, 1]",
            "fraction of the base's MaxVelTheta (1.0 rad/s) a realignment turn uses"),
    KeySpec("baseAccelerationFraction", None, number(0.0, 1.0, low_open=True), "1", "(0, 1]",
            "fraction of the base's MaxAccTheta (0.75 rad/s2) a realignment turn uses"),
    KeySpec("baseVelocityProfile", None, choice(("smooth", "trapezoid")), "smooth", "smooth, trapezoid",
            "speed profile streamed when baseInterface is velocity: smooth (continuous acceleration) or trapezoid"),
    KeySpec("gazeResyncTolerance", None, number(0.0, 90.0, unit="degrees"), "3", "[0, 90] degrees",
            "when a finished move's goal and the measured head differ by more than this, plan from the measurement"),
)

#: Key name -> :class:`~overt_attention.motion.MotionConfig` field.
MOTION_FIELDS: Dict[str, str] = {
    "gazeBaseDuration": "base_duration_s",
    "gazeDurationPerDegree": "duration_per_deg_s",
    "gazePeakSpeedFraction": "speed_fraction",
    "gazeTrajectoryRate": "sample_rate_hz",
    "gazeDeadZone": "dead_zone_deg",
    "oscillationWindow": "oscillation_window_s",
    "oscillationMaxReversals": "oscillation_max_reversals",
    "oscillationStepGain": "oscillation_step_gain",
    "oscillationMinStep": "oscillation_min_step_deg",
    "realignmentEnabled": "realignment_enabled",
    "realignmentCooldown": "realignment_cooldown_s",
    "baseVelocityFraction": "base_vel_fraction",
    "baseAccelerationFraction": "base_acc_fraction",
    "baseVelocityProfile": "base_velocity_profile",
    "gazeResyncTolerance": "resync_tolerance_deg",
    "realignmentThreshold": "realignment_threshold_deg",
    "baseInterface": "base_interface",
}
