"""What social mode knows about the people around it, as plain records.

A :class:`Candidate` is a face of the latest fresh message as a gaze target, a :class:`Voice` a
sound direction as a gaze yaw, the :class:`Target` whom the head attends and since when, a
:class:`Win` one past decision's winner (for habituation); :class:`PeopleMemory` remembers the
people seen recently, so that a voice from outside the view can be matched to one of them.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass
from typing import AbstractSet, Dict, Optional, Tuple

from ..perception.geometry import wrap_angle_rad
from ..types import HeadPose

#: How long a face seen is remembered, so a voice outside the view can be matched to that person.
PERSON_MEMORY_S = 10.0
#: Most people remembered at once (the oldest forgotten first): memory stays bounded however many pass.
PERSON_MEMORY_MAX = 64


class TargetKind(str, enum.Enum):
    """What the head attends (the value is the name used in logs and tests)."""

    FACE = "face"
    """A person's face, followed by label, else by the nearest angle."""
    VOICE = "voice"
    """A voice direction (no face there yet)."""


class Hypothesis(str, enum.Enum):
    """Which of the two directions a voice may come from is being looked at."""

    FRONT = "front"
    """The direction as heard."""
    BACK = "back"
    """Its mirror behind (the same interaural delay)."""


@dataclass(frozen=True)
class Candidate:
    """A face of the latest fresh message, converted to a gaze target (relative to the base now)."""

    label: str
    pose: HeadPose
    depth_m: float
    depth_estimated: bool
    mutual_gaze: bool
    x_px: float
    y_px: float
    width_px: float
    height_px: float
    distance_m: float = math.inf
    """Straight-line distance from the camera (the engagement radius applies to it)."""


@dataclass(frozen=True)
class Voice:
    """A voice direction as a gaze yaw relative to the base now; ``azimuth_rad`` as heard."""

    stamp_s: float
    yaw_rad: float
    azimuth_rad: float


@dataclass
class Target:
    """Whom or where the head attends, and since when."""

    kind: TargetKind
    label: str
    pose: HeadPose
    since_s: float
    last_seen_s: float
    heading_rad: Optional[float] = None
    """Base heading when ``pose`` was computed (to re-express it after the base turned)."""
    depth_m: float = math.inf
    distance_m: float = math.inf
    mutual_gaze: bool = False
    last_mutual_s: Optional[float] = None
    """When the person last had mutual gaze (the status holds through a flicker of the detector)."""
    seen_fresh: bool = True
    searching: bool = False
    """A voice attended because no face was in view (case 3): a face found ends it at once."""
    hypothesis: Hypothesis = Hypothesis.FRONT
    """Where a voice seemed to come from: a two-microphone pair cannot tell front from back."""
    back_yaw_rad: Optional[float] = None
    world_yaw_rad: Optional[float] = None
    world_stamp_s: Optional[float] = None
    yaw_rate_rad_s: float = 0.0

    def saw(self, face: Candidate, now_s: float) -> None:
        """The person seen again now, as ``face`` of the view: their depth, distance and mutual gaze."""
        self.depth_m = face.depth_m
        self.distance_m = face.distance_m
        self.mutual_gaze = face.mutual_gaze
        if face.mutual_gaze:
            self.last_mutual_s = now_s
        self.last_seen_s = now_s
        self.seen_fresh = True


@dataclass(frozen=True)
class Win:
    """One past decision's winner, for habituation."""

    label: str
    yaw_rad: float
    voice: bool


def mirror_yaw(voice: Voice) -> float:
    """The same interaural delay from behind: azimuth a is also heard for pi - a (sign kept)."""
    back = math.copysign(math.pi, voice.azimuth_rad or 1.0) - voice.azimuth_rad
    return wrap_angle_rad(voice.yaw_rad - voice.azimuth_rad + back)


def describe(candidate: Candidate) -> str:
    """A candidate in a decision's reason: its yaw, depth (and whence) and mutual gaze."""
    depth = f"depth {candidate.depth_m:.2f} m{' (from box size)' if candidate.depth_estimated else ''}"
    gaze = ", mutual gaze" if candidate.mutual_gaze else ""
    return f"yaw {math.degrees(candidate.pose.yaw_rad):.1f} deg, {depth}{gaze}"


class PeopleMemory:
    """The labelled faces seen in the last :data:`PERSON_MEMORY_S`, in order of sighting, at most
    :data:`PERSON_MEMORY_MAX`: each with its pose (relative to the base) and the base heading then."""

    def __init__(self) -> None:
        self._seen: Dict[str, Tuple[HeadPose, float, float]] = {}  # label -> (pose, heading, seen_s)

    def clear(self) -> None:
        self._seen.clear()

    def saw(self, label: str, pose: HeadPose, heading_rad: float, now_s: float) -> None:
        self._seen.pop(label, None)  # re-inserted last: the dict stays in order of sighting
        self._seen[label] = (pose, heading_rad, now_s)

    def forget(self, now_s: float) -> None:
        """Drop people not seen for ``PERSON_MEMORY_S`` and the oldest beyond ``PERSON_MEMORY_MAX``."""
        stale = [label for label, (_, _, seen_s) in self._seen.items()
                 if now_s - seen_s > PERSON_MEMORY_S or seen_s > now_s]
        for label in stale:
            del self._seen[label]
        while len(self._seen) > PERSON_MEMORY_MAX:
            del self._seen[next(iter(self._seen))]

    def speaker_toward(self, voice: Voice, in_view: AbstractSet[str], heading_rad: float, band_rad: float,
                       now_s: float) -> Optional[Tuple[str, HeadPose, float]]:
        """A person seen recently (not in view now) within ``band_rad`` of a voice: label, pose now, age."""
        best = None
        for label, (pose, seen_heading, seen_s) in self._seen.items():
            if label in in_view or now_s - seen_s > PERSON_MEMORY_S:
                continue
            yaw_now = wrap_angle_rad(pose.yaw_rad + seen_heading - heading_rad)
            miss = abs(wrap_angle_rad(yaw_now - voice.yaw_rad))
            if miss <= band_rad and (best is None or miss < best[2]):
                best = (label, HeadPose(pose.pitch_rad, yaw_now), miss, now_s - seen_s)
        return None if best is None else (best[0], best[1], best[3])
