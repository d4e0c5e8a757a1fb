"""Seeking mode keys: the search pattern, confirmation and timeout.

The engagement radius (how near a person with mutual gaze must be) is the social group's
``engagementRadius``, shared with social and scanning (``config.social.engagement_radius_m``);
seeking defines no key of its own for it. The values land in :class:`SeekingSettings`.
``docs/seeking.md`` explains the schedule these keys shape.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional, Tuple

from .spec import KeySpec, number, number_list, radians, radians_each, typed_settings, whole_number, zero_is_none


KEYS: Tuple[KeySpec, ...] = (
    KeySpec("seekYawAngles", "yaws_rad", number_list(-119.5, 119.5, unit="degrees"), "-40 0 40 0",
            "one or more numbers in [-119.5, 119.5] degrees",
            "head yaws visited in order in each sweep, relative to the base, positive to the left",
            to_core=radians_each),
    KeySpec("seekPitch", "pitch_rad", number(-35.0, 13.5, unit="degrees"), "-11.46", "[-35, 13.5] degrees",
            "HeadPitch held during the search, positive down (Pepper's joint convention): -11.46 is the home "
            "pose, slightly up for a standing adult's face",
            to_core=radians),
    KeySpec("seekFixation", "fixation_s", number(0.1, 10.0, unit="s"), "1.0", "[0.1, 10] s",
            "how long the gaze rests on each yaw of the sweep (counted from when the gaze arrives)"),
    KeySpec("seekRotation", "rotation_rad", number(-180.0, 180.0, unit="degrees"), "90", "[-180, 180] degrees",
            "base turn after each sweep, positive counter-clockwise (left)",
            to_core=radians),
    KeySpec("seekRotations", "rotations", whole_number(0, 12), "4", "[0, 12]",
            "number of base turns; the last one brings the robot back to its starting heading "
            "(90 x 4 covers the circle)"),
    KeySpec("seekConfirmation", "confirmation_s", number(0.0, 5.0, unit="s"), "0.3", "[0, 5] s",
            "how long one face must keep mutual gaze within engagementRadius before seeking reports success"),
    KeySpec("seekTimeout", "timeout_s", number(0.0, 600.0, unit="s"), "0", "0 (none) or (0, 600] s",
            "overall time limit of a search; when it passes seeking reports failure (0: the schedule alone decides)",
            to_core=zero_is_none),
)


@dataclass(frozen=True)
@typed_settings(KEYS)
class SeekingSettings:
    """The seeking keys, typed once at load (radians, seconds); ``timeout_s`` None: no limit."""

    yaws_rad: Tuple[float, ...]
    pitch_rad: float
    fixation_s: float
    rotation_rad: float
    rotations: int
    confirmation_s: float
    timeout_s: Optional[float]
