"""The node's configuration: ``overtAttentionConfiguration.ini`` and the topic files.

File format, as the original node: one ``key value`` pair per line (the key, then the rest of the
line), plus ``#`` comments and blank lines. Unknown keys, bad values, duplicate keys and missing
required keys are errors; all problems of a file are reported together, each naming the file, the
line, the key and what would have been accepted.
"""

from __future__ import annotations

import sys
from dataclasses import dataclass, field as dataclass_field, fields
from pathlib import Path
from typing import Dict, List, Mapping, Optional, Sequence, Tuple

from .keys import ALL_KEYS, CORE_KEYS, GROUPS, SETTINGS
from .keys.core import HeadGoalPoints, HeadGoalStart
from .keys.motion import MotionConfig
from .keys.scanning import ScanningSettings
from .keys.seeking import SeekingSettings
from .keys.social import SocialSettings
from .keys.spec import KeySpec, build_settings

PACKAGE_ROOT = Path(__file__).resolve().parents[3]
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


KEYS: Tuple[KeySpec, ...] = ALL_KEYS
_KEYS_BY_NAME = {spec.key: spec for spec in KEYS}
if len(_KEYS_BY_NAME) != len(KEYS):
    raise RuntimeError("a configuration key is defined in two groups")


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
    """The validated configuration (immutable), every value typed once at load.

    The core keys are attributes of their own (:data:`~overt_attention.settings.keys.CORE_KEYS`);
    each group's keys are one frozen record: ``motion``, ``social``, ``scanning``, ``seeking``.
    """

    path: Path
    platform: str
    camera: str
    yaw_offset_rad: float
    """``xOffsetToHeadYaw``: subtracted from every yaw target."""
    pitch_offset_rad: float
    """``yOffsetToHeadPitch``: subtracted from every pitch target."""
    robot_topics: str
    simulator_topics: str
    verbose: bool
    camera_projection: str
    face_image_size: Optional[Tuple[int, int]]
    """The face detector's image size (width, height) in pixels; None: the camera images' size."""
    face_detection_latency_s: float
    sound_detection_latency_s: float
    head_goal_start: HeadGoalStart
    head_goal_points: HeadGoalPoints
    status_rate_hz: float
    control_rate_hz: float
    topics_path: Path
    topics: Topics
    motion: MotionConfig
    social: SocialSettings
    scanning: ScanningSettings
    seeking: SeekingSettings
    file_values: Mapping[str, object] = dataclass_field(default_factory=dict, repr=False)
    """Every key's value as parsed, in the file's units, by key name: for :meth:`describe` only."""

    def describe(self) -> List[str]:
        """Lines for the start-up log: every key and its value."""
        lines = [f"configuration file: {self.path}"]
        for spec in KEYS:
            value = self.file_values[spec.key]
            lines.append(f"  {spec.key:22s} {'camera' if value is None else value}")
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

    by_key: Dict[str, object] = {}
    for key, entry in entries.items():
        spec = _KEYS_BY_NAME.get(key)
        if spec is None:
            problems.append(
                f"{entry.where}: unknown key '{key}'; known keys: {', '.join(s.key for s in KEYS)}"
            )
            continue
        try:
            by_key[key] = spec.parse(entry.value)
        except ValueError as error:
            problems.append(f"{entry.where}: key '{key}': {error}")
    for spec in KEYS:
        if spec.key in entries:
            continue
        if spec.default is None:
            problems.append(f"{path}: required key '{spec.key}' is missing (accepted: {spec.accepted})")
        else:
            by_key[spec.key] = spec.parse(spec.default)
    if problems:
        raise ConfigError(problems)
    values = {spec.field: spec.core_value(by_key[spec.key]) for spec in CORE_KEYS}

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
    groups = {name: build_settings(record, by_key) for name, record in SETTINGS if name != "motion"}
    # A velocity command asks for the planned rate one control tick ahead (not a key of its own).
    groups["motion"] = build_settings(MotionConfig, by_key, base_command_lookahead_s=1.0 / float(values["control_rate_hz"]))
    return Config(path=path, topics_path=topics_path, topics=topics, file_values=by_key,  # type: ignore[arg-type]
                  **values, **groups)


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
    """The configuration reference table (kept in the README by ``tools/sync_config_docs.py``)."""
    rows = ["| key | accepted | default | effect |", "|---|---|---|---|"]
    for spec in KEYS:
        default = spec.default if spec.default is not None else "required"
        rows.append(f"| `{spec.key}` | {spec.accepted} | {default} | {spec.description} |")
    return "\n".join(rows)


#: Values the shipped configuration file uses instead of a key's default (required keys).
SHIPPED_VALUES = {"camera": "FrontCamera", "robotTopics": "pepperTopics.dat", "simulatorTopics": "simulatorTopics.dat"}


def shipped_configuration_text() -> str:
    """The shipped ``overtAttentionConfiguration.ini``: every key with its default, grouped."""
    lines = [
        "# overtAttention configuration: one \"key value\" pair per line; '#' starts a comment.",
        "# Every key is listed with its default; the README explains each. Generated from the key",
        "# definitions in src/overt_attention/settings/keys by tools/sync_config_docs.py.",
    ]
    for group, specs in GROUPS:
        if not specs:
            continue
        lines.append("")
        lines.append(f"# -- {group}")
        for spec in specs:
            value = SHIPPED_VALUES.get(spec.key, spec.default)
            lines.append(f"{spec.key + ' ':26s}{value}")
    return "\n".join(lines) + "\n"


def load_config_for_command(path: Optional[str], overrides: Optional[Mapping[str, str]] = None, *,
                            prefix: str = "error") -> Optional[Config]:
    """A command's configuration (the given file, else the default), or None with every problem printed."""
    try:
        return load_config(path, overrides) if path else load_config(overrides=overrides)
    except ConfigError as error:
        for problem in error.problems:
            print(f"{prefix}: {problem}", file=sys.stderr)
        return None
