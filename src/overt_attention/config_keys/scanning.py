"""Scanning mode keys: saliency model, habituation, inhibition of return, dwell, range.

The scanning mode reads them with ``config.value(key)``; :class:`~overt_attention.memory.MemoryConfig`
and :class:`~overt_attention.modes.scanning.ScanConfig` turn them into frozen, typed settings.
``docs/saliency.md`` explains the design behind each. The engagement radius of a visitor found
is the shared ``engagementRadius`` (social group).
"""

from __future__ import annotations

import math
from typing import Tuple

from .spec import KeySpec, choice, number, ordered_range, whole_number

#: Saliency models the key accepts (``onnx`` needs a model file and is used from code only).
SCAN_SALIENCY_MODELS = ("spectralResidual", "colourSpectralResidual", "fineGrained", "ittiKoch", "aim")

#: The original node's scan range (``MIN/MAX_HEAD_YAW_SCANNING`` ±0.58353 rad,
#: ``MIN/MAX_HEAD_PITCH_SCANNING`` −0.3…0 rad), in degrees, rounded so the range never grows.
ORIGINAL_SCAN_YAW_DEG = math.floor(math.degrees(0.58353) * 1e4) / 1e4
ORIGINAL_SCAN_PITCH_DEG = -math.floor(math.degrees(0.3) * 1e4) / 1e4


KEYS: Tuple[KeySpec, ...] = (
    KeySpec("saliencyModel", None, choice(SCAN_SALIENCY_MODELS), "colourSpectralResidual", ", ".join(SCAN_SALIENCY_MODELS),
            "bottom-up saliency model of scanning mode (spectralResidual: Hou & Zhang 2007; fineGrained: the original's)"),
    KeySpec("motionSaliencyWeight", None, number(0.0, 10.0), "1", "[0, 10]",
            "weight w of the motion channel: map = (static + w * motion) / (1 + w); 0 turns it off; silent while the camera moves"),
    KeySpec("faceSaliencyBoost", None, number(0.0, 10.0), "1", "[0, 10]",
            "added to the saliency over the box of every face of the current frame (maps are in [0, 1], so 1 makes people win)"),
    KeySpec("habituationRate", None, number(0.0, 10.0), "0.1", "[0, 10]",
            "salience the current focus loses per frame while it habituates"),
    KeySpec("habituationFrames", None, whole_number(1, 100000), "50", "[1, 100000] frames",
            "frames a focus habituates before inhibition of return blocks it"),
    KeySpec("iorFrames", None, whole_number(0, 100000), "50", "[0, 100000] frames",
            "frames inhibition of return blocks a former focus (salience 0) after habituation"),
    KeySpec("habituationTime", None, number(0.0, 600.0, unit="s"), "2", "0 or (0, 600] s",
            "habituation period in seconds instead of habituationFrames (the fall over it stays "
            "habituationRate * habituationFrames); 0: count frames"),
    KeySpec("iorTime", None, number(0.0, 600.0, unit="s"), "12", "0 or (0, 600] s",
            "inhibition-of-return period in seconds instead of iorFrames (long enough for one pass over "
            "eight objects); 0: count frames"),
    KeySpec("attentionPatchRadius", None, number(0.5, 45.0, unit="degrees"), "2", "[0.5, 45] degrees",
            "smallest angular radius of the place a focus habituates and inhibits (the attended object's "
            "region when larger), in world-fixed directions"),
    KeySpec("scanDwell", None, number(0.0, 30.0, unit="s"), "0.8", "[0, 30] s",
            "minimum time between two gaze shifts; no shift while the head still moves"),
    KeySpec("scanFaceWait", None, number(0.0, 2.0, unit="s"), "0.25", "[0, 2] s",
            "when a shift is due, wait up to this long for the face detector's message about the latest image"),
    KeySpec("scanYawRange", None, ordered_range(-119.5, 119.5, "degrees"),
            f"{-ORIGINAL_SCAN_YAW_DEG:.4f} {ORIGINAL_SCAN_YAW_DEG:.4f}", "min max, within [-119.5, 119.5] degrees",
            "head yaw range scanning stays in (positive left; the original's +-0.58353 rad)"),
    KeySpec("scanPitchRange", None, ordered_range(-40.5, 25.5, "degrees"), f"{ORIGINAL_SCAN_PITCH_DEG:.4f} 0",
            "min max, within [-40.5, 25.5] degrees",
            "head pitch range scanning stays in (positive down; the original's -0.3..0 rad)"),
)
