"""Seeking mode keys: the search pattern, confirmation and timeout.

The engagement radius (how near a person with mutual gaze must be) is the social group's
``engagementRadius``, shared with social and scanning; seeking defines no key of its own for it.
``docs/seeking.md`` explains the schedule these keys shape.
"""

from __future__ import annotations

from typing import Tuple

from .spec import KeySpec, number, number_list, whole_number


KEYS: Tuple[KeySpec, ...] = (
    KeySpec("seekYawAngles", None, number_list(-119.5, 119.5, unit="degrees"), "-40 0 40 0",
            "one or more numbers in [-119.5, 119.5] degrees",
            "head yaws visited in order in each sweep, relative to the base, positive to the left"),
    KeySpec("seekPitch", None, number(-35.0, 13.5, unit="degrees"), "-11.46", "[-35, 13.5] degrees",
            "HeadPitch held during the search, positive down (Pepper's joint convention): -11.46 is the home "
            "pose, slightly up for a standing adult's face"),
    KeySpec("seekFixation", None, number(0.1, 10.0, unit="s"), "1.0", "[0.1, 10] s",
            "how long the gaze rests on each yaw of the sweep (counted from when the gaze arrives)"),
    KeySpec("seekRotation", None, number(-180.0, 180.0, unit="degrees"), "90", "[-180, 180] degrees",
            "base turn after each sweep, positive counter-clockwise (left)"),
    KeySpec("seekRotations", None, whole_number(0, 12), "4", "[0, 12]",
            "number of base turns; the last one brings the robot back to its starting heading "
            "(90 x 4 covers the circle)"),
    KeySpec("seekConfirmation", None, number(0.0, 5.0, unit="s"), "0.3", "[0, 5] s",
            "how long one face must keep mutual gaze within engagementRadius before seeking reports success"),
    KeySpec("seekTimeout", None, number(0.0, 600.0, unit="s"), "0", "0 (none) or (0, 600] s",
            "overall time limit of a search; when it passes seeking reports failure (0: the schedule alone decides)"),
)
