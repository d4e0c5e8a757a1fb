"""Social mode keys: faces and voices, strategies, engagement, gaze aversion.

``engagementRadius`` is shared: the seeking and scanning modes read it too (a person counts as a
visitor within it). ``soundAngleSign`` is read by the ROS shell, where the wire's degrees become
the core's radians. ``docs/social.md`` explains the design behind each key.
"""

from __future__ import annotations

from typing import Tuple

from .spec import KeySpec, boolean, number, ordered_range, whole_number


def sign(value: str) -> float:
    """+1 or -1 (as a float, the factor the conversion multiplies by)."""
    if value.strip() not in ("1", "+1", "-1"):
        raise ValueError(f"'{value}' is not one of: -1, 1")
    return -1.0 if value.strip() == "-1" else 1.0


KEYS: Tuple[KeySpec, ...] = (
    KeySpec("engagementRadius", None, number(0.0, 10.0, low_open=True, unit="m"), "2", "(0, 10] m",
            "a person with mutual gaze this close is an engaged visitor: social reports 2 (seeking and scanning use it too)"),
    KeySpec("soundAngleSign", None, sign, "-1", "-1, 1",
            "sign of /soundDetection/direction: -1 means a positive value is to the robot's right (the sound node's "
            "GCC-PHAT convention), 1 to its left"),
    KeySpec("perceptMaxAge", None, number(0.05, 10.0, unit="s"), "0.5", "[0.05, 10] s",
            "face and sound messages older than this (by their time stamp) are ignored"),
    KeySpec("neutralPoseTimeout", None, number(0.0, 600.0, unit="s"), "5", "[0, 600] s",
            "with neither faces nor voices for this long the head returns to the neutral pose; 0 never"),
    KeySpec("habituationDecisions", None, whole_number(0, 20), "3", "[0, 20]",
            "saliency strategy: how many recent decisions habituate their winner; 0 switches habituation off"),
    KeySpec("habituationFactor", None, number(0.0, 1.0), "0.7", "[0, 1]",
            "saliency strategy: a winner of k of the recent decisions has its salience multiplied by this to the power k"),
    KeySpec("voiceFaceTolerance", None, number(0.0, 45.0, unit="degrees"), "8", "[0, 45] degrees",
            "half-width of the voice's band on the saliency map: a face this close to the voice direction is the speaker"),
    KeySpec("minFixationTime", None, number(0.0, 30.0, unit="s"), "1.5", "[0, 30] s",
            "an engaged person is followed at least this long before another face may win"),
    KeySpec("lostTargetTimeout", None, number(0.0, 30.0, unit="s"), "1.5", "[0, 30] s",
            "an engaged person who disappears is held (the head waits where they were) this long"),
    KeySpec("randomVoicePeriod", None, whole_number(0, 1000), "20", "[0, 1000]",
            "random strategy: every this-many-th decision looks at the voice when one is heard; 0 never"),
    KeySpec("voiceBackSearch", None, boolean, "false", "true, false",
            "a voice that persists (more than one burst) with no face found where it seemed to come from is "
            "looked for behind too, at gaze speed (two microphones cannot tell front from back)"),
    KeySpec("comfortPitchRange", None, ordered_range(-40.0, 40.0, "degrees"), "-30 20", "'lower upper' in [-40, 40] degrees",
            "head pitch range social mode uses (positive down), inside the head's envelope"),
    KeySpec("gazeAversion", None, boolean, "false", "true, false",
            "after gazeAversionAfter of continuous mutual gaze look briefly away, then back (a cultural choice)"),
    KeySpec("gazeAversionAfter", None, number(0.5, 60.0, unit="s"), "4", "[0.5, 60] s",
            "continuous mutual gaze before an aversion"),
    KeySpec("gazeAversionDuration", None, number(0.1, 5.0, unit="s"), "0.8", "[0.1, 5] s",
            "how long the head looks away"),
    KeySpec("gazeAversionAngle", None, number(3.0, 30.0, unit="degrees"), "8", "[3, 30] degrees",
            "how far the head looks away (sideways and slightly down)"),
)
