"""Scenario files: the room, the people, the robot's start, the camera and the sensor stand-ins.

A scenario is a YAML mapping, parsed once into frozen dataclasses by :func:`load_scenario`. Every
problem in a file is collected and reported together in one :class:`ScenarioError` whose lines name
the file, the key (``people[1].path.speed_m_s``) and the value received. Unknown keys are errors.

World frame: x, y in metres on the floor, z up; headings in degrees counter-clockwise from +x in
the file, radians in the dataclasses. The four walls are named as seen from the origin looking
along +x: ``front`` (x max), ``back`` (x min), ``left`` (y max), ``right`` (y min). A poster's
``centre_m`` is (position along its wall, height above the floor); along the wall means y for the
front and back walls and x for the left and right walls.

The shipped scenarios live in ``scenarios/`` beside this module; :func:`scenario_names` lists them
and :func:`load_scenario` takes either a name or a path.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import yaml

from ..perception.geometry import CAMERAS
from ._reader import Reader as _Reader

from .scenario_spec import (  # noqa: F401  (the records are part of this module's API)
    SCENARIO_DIR, WALL_NAMES, SURFACE_TEXTURES, POSTER_IMAGES, FACE_PHOTOS, LFW_FACES,
    OBJECT_SHAPES, PATH_REPEATS, RENDERERS, RESOLUTIONS_PX, RGB, Interval,
    ScenarioError, Surface, RoomSpec, ObjectSpec, PosterSpec, PathSpec,
    PersonSpec, RobotStart, CameraSettings, FaceDetectorSettings, SoundSettings, Scenario,
)

# ------------------------------------------------------------------------------------------------

def scenario_names() -> Tuple[str, ...]:
    """Names of the shipped scenarios (file names without ``.yaml``), sorted."""
    return tuple(sorted(p.stem for p in SCENARIO_DIR.glob("*.yaml")))


def scenario_path(path_or_name: Union[str, Path]) -> Path:
    """Resolve a shipped scenario name or a file path; ``FileNotFoundError`` lists the names."""
    candidate = Path(path_or_name)
    if candidate.suffix in (".yaml", ".yml") and candidate.is_file():
        return candidate
    shipped = SCENARIO_DIR / f"{path_or_name}.yaml"
    if shipped.is_file():
        return shipped
    raise FileNotFoundError(
        f"no scenario {str(path_or_name)!r}: not a .yaml file and not one of: {', '.join(scenario_names())}"
    )


def load_scenario(path_or_name: Union[str, Path]) -> Scenario:
    """Load and validate a scenario by shipped name or path."""
    path = scenario_path(path_or_name)
    return parse_scenario(path.read_text(encoding="utf-8"), source=path.name, default_name=path.stem)


def parse_scenario(text: str, *, source: str = "<text>", default_name: str = "scenario") -> Scenario:
    """Parse and validate scenario YAML ``text``; ``source`` names it in error messages."""
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise ScenarioError(source, [f"not valid YAML: {exc}"]) from exc
    reader = _Reader()
    if not isinstance(data, dict):
        raise ScenarioError(source, [f"the file must hold a mapping; got {type(data).__name__}"])
    scenario = _parse_root(reader, data, source, default_name)
    if reader.problems:
        raise ScenarioError(source, reader.problems)
    assert scenario is not None
    return scenario


# ------------------------------------------------------------------------------------------------
# Validation helpers: each records a problem and returns a safe placeholder so parsing goes on
# ------------------------------------------------------------------------------------------------

def _parse_root(r: _Reader, data: Dict[str, Any], source: str, default_name: str) -> Optional[Scenario]:
    top = r.mapping(
        data, "",
        ("name", "description", "duration_s", "room", "objects", "posters", "people", "robot", "camera",
         "face_detector", "sound"),
    )
    name = r.text(top, "name", "", default_name)
    description = str(top.get("description", ""))
    duration_s = r.number(top, "duration_s", "", low=0.0, high=3600.0, low_open=True)
    room = _parse_room(r, top.get("room"))
    objects = tuple(_parse_object(r, item, f"objects[{i}]") for i, item in enumerate(r.items(top, "objects")))
    posters = tuple(_parse_poster(r, item, f"posters[{i}]", room) for i, item in enumerate(r.items(top, "posters")))
    people = tuple(
        _parse_person(r, item, f"people[{i}]", i) for i, item in enumerate(r.items(top, "people"))
    )
    _check_unique(r, "objects", [o.name for o in objects])
    _check_unique(r, "posters", [p.name for p in posters])
    _check_unique(r, "people", [p.name for p in people])
    _check_unique(r, "people (label)", [p.label for p in people])
    for i, person in enumerate(people):
        _check_inside(r, f"people[{i}].position_m", person.position_m, room)
        if person.path is not None:
            for j, point in enumerate(person.path.waypoints_m):
                _check_inside(r, f"people[{i}].path.waypoints_m[{j}]", point, room)
    robot = _parse_robot(r, top.get("robot"))
    _check_inside(r, "robot", (robot.x_m, robot.y_m), room)
    camera = _parse_camera(r, top.get("camera"))
    faces = _parse_face_detector(r, top.get("face_detector"))
    sound = _parse_sound(r, top.get("sound"))
    return Scenario(
        name=name, description=description, source=source, duration_s=duration_s, room=room,
        objects=objects, posters=posters, people=people, robot=robot, camera=camera,
        face_detector=faces, sound=sound,
    )


def _check_unique(r: _Reader, key: str, names: List[str]) -> None:
    seen = set()
    for n in names:
        if n in seen:
            r.fail(key, "names must be unique", n)
        seen.add(n)


def _check_inside(r: _Reader, key: str, xy: Tuple[float, ...], room: RoomSpec) -> None:
    (x0, x1), (y0, y1) = room.x_range_m, room.y_range_m
    if not (x0 < xy[0] < x1 and y0 < xy[1] < y1):
        r.fail(key, f"must lie inside the room x in ({x0:g}, {x1:g}), y in ({y0:g}, {y1:g})", list(xy))


def _parse_surface(r: _Reader, data: Any, key: str, default: Surface) -> Surface:
    m = r.mapping(data, key, ("texture", "colour"))
    if not m:
        return default
    return Surface(
        texture=r.choice(m, "texture", key, SURFACE_TEXTURES, default.texture),
        colour=r.colour(m, "colour", key, default.colour),
    )


def _parse_room(r: _Reader, data: Any) -> RoomSpec:
    m = r.mapping(data, "room", ("x_range_m", "y_range_m", "height_m", "floor", "walls"))
    if data is None:
        r.fail("room", "is required")
    x_range = r.vector(m, "x_range_m", "room", 2, (-4.0, 4.0), low=-50.0, high=50.0)
    y_range = r.vector(m, "y_range_m", "room", 2, (-4.0, 4.0), low=-50.0, high=50.0)
    for key, rng in (("x_range_m", x_range), ("y_range_m", y_range)):
        if rng[1] - rng[0] < 1.0:
            r.fail(f"room.{key}", "must span at least 1 m (min, max)", list(rng))
    height = r.number(m, "height_m", "room", 2.7, low=1.5, high=10.0)
    floor = _parse_surface(r, m.get("floor"), "room.floor", Surface("wood", (0.55, 0.42, 0.30)))
    walls_data = r.mapping(m.get("walls"), "room.walls", WALL_NAMES)
    default_wall = Surface("plaster", (0.85, 0.83, 0.78))
    walls = {w: _parse_surface(r, walls_data.get(w), f"room.walls.{w}", default_wall) for w in WALL_NAMES}
    return RoomSpec((x_range[0], x_range[1]), (y_range[0], y_range[1]), height, floor, walls)


def _parse_object(r: _Reader, data: Any, key: str) -> ObjectSpec:
    m = r.mapping(data, key, ("name", "shape", "size_m", "radius_m", "height_m", "position_m", "yaw_deg", "colour"))
    name = r.text(m, "name", key)
    shape = r.choice(m, "shape", key, OBJECT_SHAPES)
    if shape == "box":
        size = r.vector(m, "size_m", key, 3, low=0.01, high=5.0)
    elif shape == "cylinder":
        radius = r.number(m, "radius_m", key, low=0.01, high=2.5)
        height = r.number(m, "height_m", key, low=0.01, high=5.0)
        size = (2 * radius, 2 * radius, height)
    else:
        radius = r.number(m, "radius_m", key, low=0.01, high=2.5)
        size = (2 * radius,) * 3
    for other in ("size_m",) if shape != "box" else ("radius_m", "height_m"):
        if other in m:
            r.fail(f"{key}.{other}", f"does not apply to a {shape}", m[other])
    position = r.vector(m, "position_m", key, 3, low=-50.0, high=50.0)
    yaw = math.radians(r.number(m, "yaw_deg", key, 0.0, low=-360.0, high=360.0))
    colour = r.colour(m, "colour", key)
    return ObjectSpec(name, shape, (size[0], size[1], size[2]), (position[0], position[1], position[2]), yaw, colour)


def _parse_poster(r: _Reader, data: Any, key: str, room: RoomSpec) -> PosterSpec:
    m = r.mapping(data, key, ("name", "image", "wall", "centre_m", "size_m"))
    name = r.text(m, "name", key)
    image = r.choice(m, "image", key, POSTER_IMAGES)
    wall = r.choice(m, "wall", key, WALL_NAMES)
    centre = r.vector(m, "centre_m", key, 2)
    size = r.vector(m, "size_m", key, 2, low=0.05, high=5.0)
    along = room.y_range_m if wall in ("front", "back") else room.x_range_m
    if not along[0] + size[0] / 2 <= centre[0] <= along[1] - size[0] / 2:
        r.fail(f"{key}.centre_m", f"puts the poster off the {wall} wall (along-wall range {list(along)})", list(centre))
    if not size[1] / 2 <= centre[1] <= room.height_m - size[1] / 2:
        r.fail(f"{key}.centre_m", f"puts the poster below the floor or above the ceiling ({room.height_m:g} m)", list(centre))
    return PosterSpec(name, image, wall, (centre[0], centre[1]), (size[0], size[1]))


def _parse_face(r: _Reader, m: Dict[str, Any], key: str) -> str:
    value = m.get("face", "astronaut")
    if value in FACE_PHOTOS:
        return str(value)
    if isinstance(value, str) and value.startswith("lfw:"):
        index = value[4:]
        if index.isdigit() and 0 <= int(index) < LFW_FACES:
            return value
    r.fail(f"{key}.face", f"must be one of {', '.join(FACE_PHOTOS)} or lfw:<0..{LFW_FACES - 1}>", value)
    return "astronaut"


def _parse_path(r: _Reader, data: Any, key: str) -> Optional[PathSpec]:
    if data is None:
        return None
    m = r.mapping(data, key, ("waypoints_m", "speed_m_s", "start_s", "repeat"))
    points = []
    for i, point in enumerate(r.items(m, "waypoints_m", key)):
        ok = isinstance(point, (list, tuple)) and len(point) == 2 and all(
            isinstance(v, (int, float)) and not isinstance(v, bool) for v in point
        )
        if not ok:
            r.fail(f"{key}.waypoints_m[{i}]", "must be [x_m, y_m]", point)
            continue
        points.append((float(point[0]), float(point[1])))
    if not points:
        r.fail(f"{key}.waypoints_m", "must list at least one [x_m, y_m] point", m.get("waypoints_m"))
    speed = r.number(m, "speed_m_s", key, low=0.0, high=3.0, low_open=True, hint=" (walking speed)")
    start = r.number(m, "start_s", key, 0.0, low=0.0)
    repeat = r.choice(m, "repeat", key, PATH_REPEATS, "once")
    return PathSpec(tuple(points), speed, start, repeat)


def _parse_person(r: _Reader, data: Any, key: str, index: int) -> PersonSpec:
    m = r.mapping(
        data, key,
        ("name", "label", "face", "height_m", "position_m", "path", "facing", "looks_at_robot", "speaks",
         "clothes_colour", "voice_level"),
    )
    name = r.text(m, "name", key)
    label = m.get("label", str(index + 1))
    if not isinstance(label, str) or not label:
        r.fail(f"{key}.label", "must be a non-empty string (the detector's face_label_id)", label)
        label = str(index + 1)
    face = _parse_face(r, m, key)
    height = r.number(m, "height_m", key, 1.70, low=0.9, high=2.2, hint=" (a person's height in metres)")
    position = r.vector(m, "position_m", key, 2)
    path = _parse_path(r, m.get("path"), f"{key}.path")
    facing_value = m.get("facing", "robot")
    facing: Union[str, float]
    if facing_value in ("robot", "path"):
        facing = str(facing_value)
        if facing == "path" and path is None:
            r.fail(f"{key}.facing", "is `path` but the person has no `path`", facing_value)
    elif isinstance(facing_value, (int, float)) and not isinstance(facing_value, bool) and math.isfinite(facing_value):
        facing = math.radians(float(facing_value))
    else:
        r.fail(f"{key}.facing", "must be `robot`, `path` or a heading in degrees", facing_value)
        facing = "robot"
    looks = r.intervals(m, "looks_at_robot", key)
    speaks = r.intervals(m, "speaks", key)
    clothes = r.colour(m, "clothes_colour", key, (0.2, 0.3, 0.6))
    voice = r.number(m, "voice_level", key, 1.0, low=0.0, high=10.0, low_open=True)
    return PersonSpec(name, label, face, height, (position[0], position[1]), path, facing, looks, speaks, clothes, voice)


def _parse_robot(r: _Reader, data: Any) -> RobotStart:
    m = r.mapping(data, "robot", ("x_m", "y_m", "theta_deg", "head_pitch_deg", "head_yaw_deg"))
    return RobotStart(
        x_m=r.number(m, "x_m", "robot", 0.0),
        y_m=r.number(m, "y_m", "robot", 0.0),
        theta_rad=math.radians(r.number(m, "theta_deg", "robot", 0.0, low=-360.0, high=360.0)),
        head_pitch_rad=math.radians(r.number(m, "head_pitch_deg", "robot", -11.46, low=-40.5, high=36.5)),
        head_yaw_rad=math.radians(r.number(m, "head_yaw_deg", "robot", 0.0, low=-119.5, high=119.5)),
    )


def _parse_camera(r: _Reader, data: Any) -> CameraSettings:
    m = r.mapping(data, "camera", ("name", "width_px", "height_px", "rate_hz", "renderer"))
    name = r.choice(m, "name", "camera", tuple(CAMERAS), "FrontCamera")
    width = m.get("width_px", 320)
    height = m.get("height_px", 240)
    if (width, height) not in RESOLUTIONS_PX:
        r.fail("camera.width_px/height_px", f"must be one of {', '.join(f'{w}x{h}' for w, h in RESOLUTIONS_PX)}",
               f"{width}x{height}")
        width, height = RESOLUTIONS_PX[0]
    rate = r.number(m, "rate_hz", "camera", 15.0, low=0.0, high=60.0, low_open=True)
    renderer = r.choice(m, "renderer", "camera", RENDERERS, "auto")
    return CameraSettings(name, int(width), int(height), rate, renderer)


def _parse_face_detector(r: _Reader, data: Any) -> FaceDetectorSettings:
    key = "face_detector"
    m = r.mapping(
        data, key,
        ("latency_s", "miss_rate", "centroid_noise_px", "depth_noise_m", "depth_range_m", "mutual_gaze_angle_deg",
         "min_visible_fraction", "max_face_angle_deg", "integer_pixels"),
    )
    depth_range = r.vector(m, "depth_range_m", key, 2, (0.3, 4.0), low=0.0, high=20.0)
    if depth_range[0] >= depth_range[1]:
        r.fail(f"{key}.depth_range_m", "must be [min, max] with min < max", list(depth_range))
    return FaceDetectorSettings(
        latency_s=r.number(m, "latency_s", key, 0.1, low=0.0, high=5.0),
        miss_rate=r.number(m, "miss_rate", key, 0.0, low=0.0, high=1.0),
        centroid_noise_px=r.number(m, "centroid_noise_px", key, 0.0, low=0.0, high=50.0),
        depth_noise_m=r.number(m, "depth_noise_m", key, 0.0, low=0.0, high=2.0),
        depth_range_m=(depth_range[0], depth_range[1]),
        mutual_gaze_angle_rad=math.radians(
            r.number(m, "mutual_gaze_angle_deg", key, 10.0, low=0.0, high=90.0, low_open=True, hint=" degrees")
        ),
        min_visible_fraction=r.number(m, "min_visible_fraction", key, 0.5, low=0.0, high=1.0, low_open=True),
        max_face_angle_rad=math.radians(
            r.number(m, "max_face_angle_deg", key, 75.0, low=0.0, high=90.0, low_open=True, hint=" degrees")
        ),
        integer_pixels=r.flag(m, "integer_pixels", key, True),
    )


def _parse_sound(r: _Reader, data: Any) -> SoundSettings:
    key = "sound"
    m = r.mapping(data, key, ("sign", "noise_deg", "period_s", "latency_s", "limit_deg", "miss_rate",
                              "front_back_ambiguity"))
    sign = m.get("sign", 1)
    if sign not in (1, -1) or isinstance(sign, bool):
        r.fail(f"{key}.sign", "must be 1 (positive degrees = left) or -1 (positive = right)", sign)
        sign = 1
    return SoundSettings(
        sign=int(sign),
        noise_rad=math.radians(r.number(m, "noise_deg", key, 3.0, low=0.0, high=45.0)),
        period_s=r.number(m, "period_s", key, 16384 / 48000, low=0.01, high=5.0),
        latency_s=r.number(m, "latency_s", key, 0.05, low=0.0, high=5.0),
        limit_rad=math.radians(r.number(m, "limit_deg", key, 67.0, low=0.0, high=90.0, low_open=True)),
        miss_rate=r.number(m, "miss_rate", key, 0.0, low=0.0, high=1.0),
        front_back_ambiguity=r.flag(m, "front_back_ambiguity", key, True),
    )


def interval_contains(intervals: Sequence[Interval], t_s: float) -> bool:
    """True when ``t_s`` lies in one of the half-open intervals [start, end)."""
    return any(start <= t_s < end for start, end in intervals)

