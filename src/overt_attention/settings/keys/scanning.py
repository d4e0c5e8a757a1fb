"""Scanning mode keys: saliency model, habituation, inhibition of return, dwell, range.

Their values land in :class:`ScanningSettings` (``config.scanning``), typed once at load; the
attention memory's part of them becomes a :class:`~overt_attention.attention.memory.MemoryConfig`.
``docs/saliency.md`` explains the design behind each. The engagement radius of a visitor found
is the shared ``engagementRadius`` (social group, ``config.social``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional, Tuple

from ...types import HeadPose
from .spec import KeySpec, choice, number, ordered_range, radians_each, typed_settings, whole_number, zero_is_none

#: Saliency models the key accepts (``onnx`` needs a model file and is used from code only).
SCAN_SALIENCY_MODELS = ("spectralResidual", "colourSpectralResidual", "fineGrained", "ittiKoch", "aim")

#: The original node's scan range (``MIN/MAX_HEAD_YAW_SCANNING`` ±0.58353 rad,
#: ``MIN/MAX_HEAD_PITCH_SCANNING`` −0.3…0 rad), in degrees, rounded so the range never grows.
ORIGINAL_SCAN_YAW_DEG = math.floor(math.degrees(0.58353) * 1e4) / 1e4
ORIGINAL_SCAN_PITCH_DEG = -math.floor(math.degrees(0.3) * 1e4) / 1e4


KEYS: Tuple[KeySpec, ...] = (
    KeySpec("saliencyModel", "saliency_model", choice(SCAN_SALIENCY_MODELS), "colourSpectralResidual", ", ".join(SCAN_SALIENCY_MODELS),
            "bottom-up saliency model of scanning mode (spectralResidual: Hou & Zhang 2007; fineGrained: the original's)"),
    KeySpec("motionSaliencyWeight", "motion_weight", number(0.0, 10.0), "1", "[0, 10]",
            "weight w of the motion channel: map = (static + w * motion) / (1 + w); 0 turns it off; silent while the camera moves"),
    KeySpec("faceSaliencyBoost", "face_boost", number(0.0, 10.0), "1", "[0, 10]",
            "added to the saliency over the box of every face of the current frame (maps are in [0, 1], so 1 makes people win)"),
    KeySpec("habituationRate", "habituation_rate", number(0.0, 10.0), "0.1", "[0, 10]",
            "salience the current focus loses per frame while it habituates"),
    KeySpec("habituationFrames", "habituation_frames", whole_number(1, 100000), "50", "[1, 100000] frames",
            "frames a focus habituates before inhibition of return blocks it"),
    KeySpec("iorFrames", "ior_frames", whole_number(0, 100000), "50", "[0, 100000] frames",
            "frames inhibition of return blocks a former focus (salience 0) after habituation"),
    KeySpec("habituationTime", "habituation_time_s", number(0.0, 600.0, unit="s"), "2", "0 or (0, 600] s",
            "habituation period in seconds instead of habituationFrames (the fall over it stays "
            "habituationRate * habituationFrames); 0: count frames",
            to_core=zero_is_none),
    KeySpec("iorTime", "ior_time_s", number(0.0, 600.0, unit="s"), "12", "0 or (0, 600] s",
            "inhibition-of-return period in seconds instead of iorFrames (long enough for one pass over "
            "eight objects); 0: count frames",
            to_core=zero_is_none),
    KeySpec("attentionPatchRadius", "patch_radius_deg", number(0.5, 45.0, unit="degrees"), "2", "[0.5, 45] degrees",
            "smallest angular radius of the place a focus habituates and inhibits (the attended object's "
            "region when larger), in world-fixed directions"),
    KeySpec("scanDwell", "dwell_s", number(0.0, 30.0, unit="s"), "0.8", "[0, 30] s",
            "minimum time between two gaze shifts; no shift while the head still moves"),
    KeySpec("scanFaceWait", "face_wait_s", number(0.0, 2.0, unit="s"), "0.25", "[0, 2] s",
            "when a shift is due, wait up to this long for the face detector's message about the latest image"),
    KeySpec("scanYawRange", "yaw_range_rad", ordered_range(-119.5, 119.5, "degrees"),
            f"{-ORIGINAL_SCAN_YAW_DEG:.4f} {ORIGINAL_SCAN_YAW_DEG:.4f}", "min max, within [-119.5, 119.5] degrees",
            "head yaw range scanning stays in (positive left; the original's +-0.58353 rad)",
            to_core=radians_each),
    KeySpec("scanPitchRange", "pitch_range_rad", ordered_range(-40.5, 25.5, "degrees"), f"{ORIGINAL_SCAN_PITCH_DEG:.4f} 0",
            "min max, within [-40.5, 25.5] degrees",
            "head pitch range scanning stays in (positive down; the original's -0.3..0 rad)",
            to_core=radians_each),
)


@dataclass(frozen=True)
@typed_settings(KEYS)
class ScanningSettings:
    """The scanning keys, typed once at load; angles in radians (the patch radius in degrees, as the
    memory takes it), ``habituation_time_s`` / ``ior_time_s`` None: count frames."""

    saliency_model: str
    motion_weight: float
    face_boost: float
    habituation_rate: float
    habituation_frames: int
    ior_frames: int
    habituation_time_s: Optional[float]
    ior_time_s: Optional[float]
    patch_radius_deg: float
    dwell_s: float
    face_wait_s: float
    yaw_range_rad: Tuple[float, float]
    pitch_range_rad: Tuple[float, float]

    def clamp(self, pose: HeadPose) -> HeadPose:
        """The pose brought into the scan range."""
        return HeadPose(
            pitch_rad=min(max(pose.pitch_rad, self.pitch_range_rad[0]), self.pitch_range_rad[1]),
            yaw_rad=min(max(pose.yaw_rad, self.yaw_range_rad[0]), self.yaw_range_rad[1]),
        )

    def contains(self, pose: HeadPose, tolerance_rad: float = 1e-9) -> bool:
        return (self.yaw_range_rad[0] - tolerance_rad <= pose.yaw_rad <= self.yaw_range_rad[1] + tolerance_rad
                and self.pitch_range_rad[0] - tolerance_rad <= pose.pitch_rad <= self.pitch_range_rad[1] + tolerance_rad)
