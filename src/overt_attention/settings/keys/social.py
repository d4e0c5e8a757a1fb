"""Social mode keys: faces and voices, strategies, engagement, gaze aversion.

Their values land in :class:`SocialSettings` (``config.social``). ``engagementRadius`` and
``perceptMaxAge`` are shared: the seeking and scanning modes read them there too (a person counts as
a visitor within the radius). ``soundAngleSign`` is read by the shells, where the wire's degrees
become the core's radians. ``docs/social.md`` explains the design behind each key.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass
from typing import Tuple

from .spec import KeySpec, boolean, choice, number, ordered_range, radians, radians_each, typed_settings, whole_number


class SocialStrategy(str, enum.Enum):
    """How social mode picks a face (``socialAttentionMode``; the value is the key's word)."""

    SALIENCY = "saliency"
    """The most salient stimulus of the social saliency map wins (a voice in view first)."""
    RANDOM = "random"
    """A random face; every ``randomVoicePeriod``-th decision the voice."""


#: Listed among the core keys in the file (the original node's key); lands in :class:`SocialSettings`.
STRATEGY_KEY = KeySpec(
    "socialAttentionMode", "strategy", choice(tuple(s.value for s in SocialStrategy)), "saliency",
    ", ".join(s.value for s in SocialStrategy), "how social mode picks a face", to_core=SocialStrategy)


def sign(value: str) -> float:
    """+1 or -1 (as a float, the factor the conversion multiplies by)."""
    if value.strip() not in ("1", "+1", "-1"):
        raise ValueError(f"'{value}' is not one of: -1, 1")
    return -1.0 if value.strip() == "-1" else 1.0


KEYS: Tuple[KeySpec, ...] = (
    KeySpec("engagementRadius", "engagement_radius_m", number(0.0, 10.0, low_open=True, unit="m"), "2", "(0, 10] m",
            "a person with mutual gaze this close is an engaged visitor: social reports 2 (seeking and scanning use it too)"),
    KeySpec("soundAngleSign", "sound_angle_sign", sign, "-1", "-1, 1",
            "sign of /soundDetection/direction: -1 means a positive value is to the robot's right (the sound node's "
            "GCC-PHAT convention), 1 to its left"),
    KeySpec("perceptMaxAge", "percept_max_age_s", number(0.05, 10.0, unit="s"), "0.5", "[0.05, 10] s",
            "face and sound messages older than this (by their time stamp) are ignored"),
    KeySpec("neutralPoseTimeout", "neutral_pose_timeout_s", number(0.0, 600.0, unit="s"), "5", "[0, 600] s",
            "with neither faces nor voices for this long the head returns to the neutral pose; 0 never"),
    KeySpec("habituationDecisions", "habituation_decisions", whole_number(0, 20), "3", "[0, 20]",
            "saliency strategy: how many recent decisions habituate their winner; 0 switches habituation off"),
    KeySpec("habituationFactor", "habituation_factor", number(0.0, 1.0), "0.7", "[0, 1]",
            "saliency strategy: a winner of k of the recent decisions has its salience multiplied by this to the power k"),
    KeySpec("voiceFaceTolerance", "voice_face_tolerance_rad", number(0.0, 45.0, unit="degrees"), "8", "[0, 45] degrees",
            "half-width of the voice's band on the saliency map: a face this close to the voice direction is the speaker",
            to_core=radians),
    KeySpec("minFixationTime", "min_fixation_s", number(0.0, 30.0, unit="s"), "1.5", "[0, 30] s",
            "an engaged person is followed at least this long before another face may win"),
    KeySpec("lostTargetTimeout", "lost_target_timeout_s", number(0.0, 30.0, unit="s"), "1.5", "[0, 30] s",
            "an engaged person who disappears is held (the head waits where they were) this long"),
    KeySpec("randomVoicePeriod", "random_voice_period", whole_number(0, 1000), "20", "[0, 1000]",
            "random strategy: every this-many-th decision looks at the voice when one is heard; 0 never"),
    KeySpec("voiceBackSearch", "voice_back_search", boolean, "false", "true, false",
            "a voice that persists (more than one burst) with no face found where it seemed to come from is "
            "looked for behind too, at gaze speed (two microphones cannot tell front from back)"),
    KeySpec("comfortPitchRange", "comfort_pitch_range_rad", ordered_range(-40.0, 40.0, "degrees"), "-30 20", "'lower upper' in [-40, 40] degrees",
            "head pitch range social mode uses (positive down), inside the head's envelope",
            to_core=radians_each),
    KeySpec("gazeAversion", "gaze_aversion", boolean, "false", "true, false",
            "after gazeAversionAfter of continuous mutual gaze look briefly away, then back (a cultural choice)"),
    KeySpec("gazeAversionAfter", "gaze_aversion_after_s", number(0.5, 60.0, unit="s"), "4", "[0.5, 60] s",
            "continuous mutual gaze before an aversion"),
    KeySpec("gazeAversionDuration", "gaze_aversion_duration_s", number(0.1, 5.0, unit="s"), "0.8", "[0.1, 5] s",
            "how long the head looks away"),
    KeySpec("gazeAversionAngle", "gaze_aversion_angle_rad", number(3.0, 30.0, unit="degrees"), "8", "[3, 30] degrees",
            "how far the head looks away (sideways and slightly down)",
            to_core=radians),
)


@dataclass(frozen=True)
@typed_settings(KEYS + (STRATEGY_KEY,))
class SocialSettings:
    """The social keys, typed once at load (radians, seconds, metres)."""

    strategy: SocialStrategy
    engagement_radius_m: float
    sound_angle_sign: float
    percept_max_age_s: float
    neutral_pose_timeout_s: float
    habituation_decisions: int
    habituation_factor: float
    voice_face_tolerance_rad: float
    min_fixation_s: float
    lost_target_timeout_s: float
    random_voice_period: int
    voice_back_search: bool
    comfort_pitch_range_rad: Tuple[float, float]
    gaze_aversion: bool
    gaze_aversion_after_s: float
    gaze_aversion_duration_s: float
    gaze_aversion_angle_rad: float
