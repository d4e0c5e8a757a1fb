"""The node's configuration: ``overtAttentionConfiguration.ini`` and the topic files.

File format, as the original node: one ``key value`` pair per line (the key, then the rest of the
line), plus ``#`` comments and blank lines. Unknown keys, bad values, duplicate keys and missing
required keys are errors; all problems of a file are reported together, each naming the file, the
line, the key and what would have been accepted.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Callable, Dict, List, Mapping, Optional, Sequence, Tuple

from .geometry import CAMERAS, PROJECTIONS

PACKAGE_ROOT = Path(__file__).resolve().parents[2]
DATA_DIR = PACKAGE_ROOT / "data"
CONFIG_DIR = PACKAGE_ROOT / "config"
DEFAULT_CONFIG_PATH = CONFIG_DIR / "overtAttentionConfiguration.ini"

#: Topic keys every platform's topic file must define (the camera's key is added from ``camera``).
REQUIRED_TOPIC_KEYS = ("JointStates", "FaceDetection", "SoundLocalization", "RobotPose", "Head", "Wheels")


class ConfigError(ValueError):
    """One or more configuration problems, each naming file, line and key."""

    def __init__(self, problems: Sequence[str]) -> None:
        self.problems = list(problems)
        super().__init__("\n".join(self.problems))


@dataclass(frozen=True)
class Entry:
    """A raw ``key value`` line."""

    key: str
    value: str
    source: str
    line: int

    @property
    def where(self) -> str:
        return f"{self.source}:{self.line}" if self.line else self.source


def parse_key_values(text: str, source: str) -> Tuple[Dict[str, Entry], List[str]]:
    """Split text into ``key -> Entry``; returns the entries and the problems found (duplicates)."""
    entries: Dict[str, Entry] = {}
    problems: List[str] = []
    for number, raw in enumerate(text.splitlines(), start=1):
        line = raw.split("#", 1)[0].strip()
        if not line:
            continue
        parts = line.split(None, 1)
        key = parts[0]
        value = parts[1].strip() if len(parts) > 1 else ""
        if key in entries:
            problems.append(
                f"{source}:{number}: key '{key}' is given twice (first at line {entries[key].line}); keep one"
            )
            continue
        entries[key] = Entry(key, value, source, number)
    return entries, problems


# -- value parsers: each returns the value or raises ValueError with the accepted values ----------


def _choice(options: Sequence[str], *, lower: bool = False) -> Callable[[str], str]:
    def parse(value: str) -> str:
        candidate = value.lower() if lower else value
        if candidate not in options:
            raise ValueError(f"'{value}' is not one of: {', '.join(options)}")
        return candidate

    return parse


def _boolean(value: str) -> bool:
    lowered = value.lower()
    if lowered not in ("true", "false"):
        raise ValueError(f"'{value}' is not one of: true, false")
    return lowered == "true"


def _number(low: float, high: float, *, low_open: bool = False, unit: str = "") -> Callable[[str], float]:
    def parse(value: str) -> float:
        try:
            number = float(value)
        except ValueError:
            raise ValueError(f"'{value}' is not a number (expected {_range_text(low, high, low_open, unit)})") from None
        if not math.isfinite(number) or number < low or number > high or (low_open and number == low):
            raise ValueError(f"{value} is outside {_range_text(low, high, low_open, unit)}")
        return number

    return parse


def _range_text(low: float, high: float, low_open: bool, unit: str) -> str:
    bracket = "(" if low_open else "["
    return f"{bracket}{low:g}, {high:g}]{' ' + unit if unit else ''}"


def _file_name(value: str) -> str:
    if not value:
        raise ValueError("a file name is required")
    return value


@dataclass(frozen=True)
class KeySpec:
    """One configuration key: its field, parser, default (``None``: required) and description."""

    key: str
    field: str
    parse: Callable[[str], object]
    default: Optional[str]
    accepted: str
    description: str


KEYS: Tuple[KeySpec, ...] = (
    KeySpec("platform", "platform", _choice(("robot", "simulator"), lower=True), "robot",
            "robot, simulator", "which topic file to use: robotTopics or simulatorTopics"),
    KeySpec("camera", "camera", _choice(tuple(sorted(CAMERAS))), None,
            ", ".join(sorted(CAMERAS)), "the RGB camera to use; also its key in the topic file"),
    KeySpec("realignmentThreshold", "realignment_threshold_deg", _number(0.0, 119.5, low_open=True, unit="degrees"),
            "50", "(0, 119.5] degrees", "head yaw beyond which the base turns so the head comes back to centre"),
    KeySpec("xOffsetToHeadYaw", "x_offset_to_head_yaw_deg", _number(-30.0, 30.0, unit="degrees"), "0",
            "[-30, 30] degrees", "calibration offset subtracted from every yaw target"),
    KeySpec("yOffsetToHeadPitch", "y_offset_to_head_pitch_deg", _number(-30.0, 30.0, unit="degrees"), "0",
            "[-30, 30] degrees", "calibration offset subtracted from every pitch target"),
    KeySpec("robotTopics", "robot_topics", _file_name, None, "a file name",
            "topic file for the physical robot"),
    KeySpec("simulatorTopics", "simulator_topics", _file_name, None, "a file name",
            "topic file for the simulator"),
    KeySpec("socialAttentionMode", "social_attention_mode", _choice(("saliency", "random")), "saliency",
            "saliency, random", "how social mode picks a face"),
    KeySpec("verboseMode", "verbose", _boolean, "false", "true, false",
            "log every decision and the per-shift motion metrics"),
    KeySpec("cameraProjection", "camera_projection", _choice(PROJECTIONS), "pinhole",
            ", ".join(PROJECTIONS), "pixel-to-angle model: pinhole (exact) or linear (the design's equations 1, 2)"),
    KeySpec("baseInterface", "base_interface", _choice(("moveto", "velocity")), "moveto",
            "moveto, velocity",
            "how the Wheels topic is driven: relative displacements (naoqi cmd_moveto) or velocities (cmd_vel)"),
    KeySpec("statusRate", "status_rate_hz", _number(1.0, 100.0, unit="Hz"), "10", "[1, 100] Hz",
            "rate of /overtAttention/mode"),
    KeySpec("controlRate", "control_rate_hz", _number(5.0, 200.0, unit="Hz"), "50", "[5, 200] Hz",
            "rate of the control loop"),
)
_KEYS_BY_NAME = {spec.key: spec for spec in KEYS}


@dataclass(frozen=True)
class Topics:
    """Topic names looked up in the platform's topic file."""

    camera: str
    joint_states: str
    face_detection: str
    sound_localization: str
    robot_pose: str
    head: str
    wheels: str


@dataclass(frozen=True)
class Config:
    """The validated configuration (immutable)."""

    path: Path
    platform: str
    camera: str
    realignment_threshold_deg: float
    x_offset_to_head_yaw_deg: float
    y_offset_to_head_pitch_deg: float
    robot_topics: str
    simulator_topics: str
    social_attention_mode: str
    verbose: bool
    camera_projection: str
    base_interface: str
    status_rate_hz: float
    control_rate_hz: float
    topics_path: Path
    topics: Topics

    def describe(self) -> List[str]:
        """Lines for the start-up log: every key and its value."""
        lines = [f"configuration file: {self.path}"]
        for spec in KEYS:
            lines.append(f"  {spec.key:22s} {getattr(self, spec.field)}")
        lines.append(f"  topics file            {self.topics_path}")
        for field in fields(Topics):
            lines.append(f"    {field.name:20s} {getattr(self.topics, field.name)}")
        return lines


def resolve_data_file(name: str, config_dir: Path) -> Optional[Path]:
    """Find a file named in the configuration: next to the configuration file, then in ``data/``."""
    candidate = Path(name)
    if candidate.is_absolute():
        return candidate if candidate.is_file() else None
    for folder in (config_dir, DATA_DIR):
        path = folder / candidate
        if path.is_file():
            return path
    return None


def load_config(path: Path | str = DEFAULT_CONFIG_PATH, overrides: Optional[Mapping[str, str]] = None) -> Config:
    """Read and validate a configuration file and its topic file.

    ``overrides`` maps configuration keys to values that replace the file's (the node's private
    parameters, e.g. ``~platform``). Raises :class:`ConfigError` listing every problem.
    """
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as error:
        raise ConfigError([f"{path}: cannot read the configuration file ({error.strerror or error})"]) from None
    entries, problems = parse_key_values(text, str(path))
    for key, value in (overrides or {}).items():
        entries[key] = Entry(key, str(value), f"parameter ~{key}", 0)

    values: Dict[str, object] = {}
    for key, entry in entries.items():
        spec = _KEYS_BY_NAME.get(key)
        if spec is None:
            problems.append(
                f"{entry.where}: unknown key '{key}'; known keys: {', '.join(s.key for s in KEYS)}"
            )
            continue
        try:
            values[spec.field] = spec.parse(entry.value)
        except ValueError as error:
            problems.append(f"{entry.where}: key '{key}': {error}")
    for spec in KEYS:
        if spec.key in entries:
            continue
        if spec.default is None:
            problems.append(f"{path}: required key '{spec.key}' is missing (accepted: {spec.accepted})")
        else:
            values[spec.field] = spec.parse(spec.default)
    if problems:
        raise ConfigError(problems)

    platform = str(values["platform"])
    topics_name = str(values["robot_topics"] if platform == "robot" else values["simulator_topics"])
    topics_key = "robotTopics" if platform == "robot" else "simulatorTopics"
    topics_path = resolve_data_file(topics_name, path.parent)
    if topics_path is None:
        where = entries[topics_key].where
        raise ConfigError(
            [f"{where}: key '{topics_key}': topic file '{topics_name}' not found next to {path.name} or in {DATA_DIR}"]
        )
    topics = load_topics(topics_path, camera_key=str(values["camera"]))
    return Config(path=path, topics_path=topics_path, topics=topics, **values)  # type: ignore[arg-type]


def load_topics(path: Path, *, camera_key: str) -> Topics:
    """Read a topic file and return the topics the node uses; every missing key is reported."""
    entries, problems = parse_key_values(path.read_text(), str(path))
    wanted = {
        "camera": camera_key,
        "joint_states": "JointStates",
        "face_detection": "FaceDetection",
        "sound_localization": "SoundLocalization",
        "robot_pose": "RobotPose",
        "head": "Head",
        "wheels": "Wheels",
    }
    found: Dict[str, str] = {}
    for field_name, key in wanted.items():
        entry = entries.get(key)
        if entry is None or not entry.value:
            problems.append(f"{path}: topic key '{key}' is missing; every platform needs: "
                            f"{', '.join((camera_key,) + REQUIRED_TOPIC_KEYS)}")
            continue
        if not entry.value.startswith("/"):
            problems.append(f"{entry.where}: topic key '{key}': '{entry.value}' is not an absolute topic name")
            continue
        found[field_name] = entry.value
    if problems:
        raise ConfigError(problems)
    return Topics(**found)


def key_reference_markdown() -> str:
    """The configuration reference table (kept in the README)."""
    rows = ["| key | accepted | default | effect |", "|---|---|---|---|"]
    for spec in KEYS:
        default = spec.default if spec.default is not None else "required"
        rows.append(f"| `{spec.key}` | {spec.accepted} | {default} | {spec.description} |")
    return "\n".join(rows)
