"""The scenario's records: frozen dataclasses and the names a file may use (see :mod:`.scenario`)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Dict, Optional, Sequence, Tuple, Union

SCENARIO_DIR = Path(__file__).resolve().parent / "scenarios"

WALL_NAMES = ("front", "back", "left", "right")
#: Procedural or packaged textures a wall or the floor may use (see ``render.py``).
SURFACE_TEXTURES = ("plain", "plaster", "brick", "stripes", "tiles", "wood", "grass", "gravel")
#: Pictures a poster may show: sample images that ship with scikit-image, or procedural patterns.
POSTER_IMAGES = (
    "coffee", "chelsea", "rocket", "hubble_deep_field", "immunohistochemistry", "retina", "logo",
    "motorcycle", "coins", "checkerboard", "colour_bars",
)
#: Faces a person may wear: ``astronaut`` (scikit-image), ``grace_hopper`` (matplotlib), or
#: ``lfw:<index>`` for one of scikit-image's ``lfw_subset`` faces (index 0..199).
FACE_PHOTOS = ("astronaut", "grace_hopper")
LFW_FACES = 200
OBJECT_SHAPES = ("box", "cylinder", "sphere")
PATH_REPEATS = ("once", "back_and_forth", "loop")
RENDERERS = ("auto", "tiny")
RESOLUTIONS_PX = ((320, 240), (640, 480))

RGB = Tuple[float, float, float]
Interval = Tuple[float, float]


class ScenarioError(ValueError):
    """A scenario file has one or more problems; ``problems`` lists them, one line each."""

    def __init__(self, source: str, problems: Sequence[str]) -> None:
        self.source = source
        self.problems = tuple(problems)
        lines = "\n".join(f"  {source}: {p}" for p in self.problems)
        super().__init__(f"{len(self.problems)} problem(s) in scenario {source}:\n{lines}")


# ------------------------------------------------------------------------------------------------
# The parsed scenario
# ------------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Surface:
    """Look of a wall or the floor: a texture name and a base colour (RGB in [0, 1])."""

    texture: str
    colour: RGB


@dataclass(frozen=True)
class RoomSpec:
    """The room: a box of walls around ``x_range_m`` × ``y_range_m``, ``height_m`` high."""

    x_range_m: Tuple[float, float]
    y_range_m: Tuple[float, float]
    height_m: float
    floor: Surface
    walls: Dict[str, Surface]


@dataclass(frozen=True)
class ObjectSpec:
    """A coloured solid standing in the room (for visual saliency).

    ``size_m`` is the full box size (x, y, z) for a box, (2r, 2r, h) for a cylinder and
    (2r, 2r, 2r) for a sphere; ``position_m`` is the centre of the solid.
    """

    name: str
    shape: str
    size_m: Tuple[float, float, float]
    position_m: Tuple[float, float, float]
    yaw_rad: float
    colour: RGB


@dataclass(frozen=True)
class PosterSpec:
    """A flat picture hung on a wall."""

    name: str
    image: str
    wall: str
    centre_m: Tuple[float, float]
    size_m: Tuple[float, float]


@dataclass(frozen=True)
class PathSpec:
    """Where a person walks: from the start position through ``waypoints_m`` at ``speed_m_s``.

    Before ``start_s`` the person stands at the start. ``repeat``: ``once`` stops at the last
    waypoint, ``back_and_forth`` walks the polyline back and forth, ``loop`` returns to the start.
    """

    waypoints_m: Tuple[Tuple[float, float], ...]
    speed_m_s: float
    start_s: float
    repeat: str


@dataclass(frozen=True)
class PersonSpec:
    """One person in the room.

    ``facing`` is ``"robot"``, ``"path"`` (the walking direction) or a fixed world heading (rad).
    ``looks_at`` are the intervals (s) in which the person turns the head to look at the robot's
    head; outside them the gaze follows ``facing``. ``speaks`` are the intervals of speech.
    """

    name: str
    label: str
    face: str
    height_m: float
    position_m: Tuple[float, float]
    path: Optional[PathSpec]
    facing: Union[str, float]
    looks_at: Tuple[Interval, ...]
    speaks: Tuple[Interval, ...]
    clothes_colour: RGB
    voice_level: float


@dataclass(frozen=True)
class RobotStart:
    """The robot's start pose in the world and its head's start angles (radians)."""

    x_m: float
    y_m: float
    theta_rad: float
    head_pitch_rad: float
    head_yaw_rad: float


@dataclass(frozen=True)
class CameraSettings:
    """The simulated top camera: which camera spec, resolution, frame rate, renderer."""

    name: str
    width_px: int
    height_px: int
    rate_hz: float
    renderer: str


@dataclass(frozen=True)
class FaceDetectorSettings:
    """The face-detector stand-in; it runs on every camera frame.

    A face is reported when its projected centre lies in the image, it is in front of the camera,
    at least ``min_visible_fraction`` of its sample rays reach it unobstructed and it is turned at
    most ``max_face_angle_rad`` away from the camera. ``depth_m`` is reported only inside
    ``depth_range_m`` (0.0 outside). ``mutual_gaze`` is true when the person's gaze points at the
    camera within ``mutual_gaze_angle_rad``. Each face is dropped with probability ``miss_rate``;
    centroids get Gaussian noise of ``centroid_noise_px``; messages are delivered ``latency_s`` after
    the capture they are stamped with.
    """

    latency_s: float
    miss_rate: float
    centroid_noise_px: float
    depth_noise_m: float
    depth_range_m: Tuple[float, float]
    mutual_gaze_angle_rad: float
    min_visible_fraction: float
    max_face_angle_rad: float
    integer_pixels: bool


@dataclass(frozen=True)
class SoundSettings:
    """The sound-localiser stand-in.

    One value per ``period_s`` of speech (16384 samples at 48 kHz ≈ 0.341 s), azimuth relative to
    the head with Gaussian noise ``noise_rad``; values beyond ``limit_rad`` are not published.
    ``front_back_ambiguity``: a two-microphone pair cannot tell front from back, so a source at
    azimuth a is heard at asin(sin a) (135° is heard at 45°). ``sign`` is the wire convention
    (+1: positive degrees = left) used by :func:`overt_attention.ros.conversions.sound_to_msg`.
    """

    sign: int
    noise_rad: float
    period_s: float
    latency_s: float
    limit_rad: float
    miss_rate: float
    front_back_ambiguity: bool


@dataclass(frozen=True)
class Scenario:
    """A whole scenario, as parsed from one file."""

    name: str
    description: str
    source: str
    duration_s: float
    room: RoomSpec
    objects: Tuple[ObjectSpec, ...]
    posters: Tuple[PosterSpec, ...]
    people: Tuple[PersonSpec, ...]
    robot: RobotStart
    camera: CameraSettings
    face_detector: FaceDetectorSettings
    sound: SoundSettings

    def person(self, name: str) -> PersonSpec:
        """The person called ``name``; ``KeyError`` naming the people present otherwise."""
        for person in self.people:
            if person.name == name:
                return person
        raise KeyError(f"no person {name!r} in scenario {self.name}; people: {[p.name for p in self.people]}")


# ------------------------------------------------------------------------------------------------
# Loading
# ------------------------------------------------------------------------------------------------
