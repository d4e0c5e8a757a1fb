"""Configuration parsing: the shipped files, every error path, overrides and file resolution."""

from pathlib import Path

import pytest

from overt_attention.settings.config import (
    DEFAULT_CONFIG_PATH,
    KEYS,
    Config,
    ConfigError,
    key_reference_markdown,
    load_config,
    parse_key_values,
)
from overt_attention.settings.keys import CORE_KEYS, SETTINGS
from overt_attention.settings.keys.social import SocialStrategy

GOOD = """\
# a comment
platform    robot
camera      FrontCamera   # trailing comment
realignmentThreshold 42.5
robotTopics pepperTopics.dat
simulatorTopics simulatorTopics.dat

verboseMode TRUE
"""


def write(tmp_path: Path, text: str, name: str = "attention.ini") -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


def problems_of(path: Path, **kwargs) -> list:
    with pytest.raises(ConfigError) as info:
        load_config(path, **kwargs)
    return info.value.problems


def test_shipped_configuration_loads():
    config = load_config(DEFAULT_CONFIG_PATH)
    assert config.platform == "robot"
    assert config.camera == "FrontCamera"
    assert config.motion.realignment_threshold_deg == 50.0
    assert config.topics.head == "/pepper_dcm/Head_controller/follow_joint_trajectory"
    assert config.topics.camera == "/naoqi_driver/camera/front/image_raw"
    assert config.topics.wheels == "/pepper_dcm/cmd_moveto"


def test_simulator_platform_has_every_topic():
    config = load_config(DEFAULT_CONFIG_PATH, {"platform": "simulator"})
    assert config.topics_path.name == "simulatorTopics.dat"
    assert config.topics.face_detection == "/faceDetection/data"
    assert config.topics.robot_pose == "/robotLocalization/pose"


def test_comments_blank_lines_floats_and_case_insensitive_booleans(tmp_path):
    config = load_config(write(tmp_path, GOOD))
    assert config.motion.realignment_threshold_deg == 42.5
    assert config.verbose is True
    assert config.social.strategy is SocialStrategy.SALIENCY  # default
    assert config.yaw_offset_rad == 0.0


def test_value_is_the_rest_of_the_line():
    entries, problems = parse_key_values("robotTopics   my topics.dat  \n", "f.ini")
    assert problems == []
    assert entries["robotTopics"].value == "my topics.dat"
    assert entries["robotTopics"].line == 1


def test_missing_file_names_the_file(tmp_path):
    problems = problems_of(tmp_path / "absent.ini")
    assert len(problems) == 1 and "absent.ini" in problems[0] and "cannot read" in problems[0]


@pytest.mark.parametrize(
    "line, key, expected",
    [
        ("camera Front", "camera", "not one of: FrontCamera, RealSenseCamera, StereoCamera"),
        ("realignmentThreshold abc", "realignmentThreshold", "not a number"),
        ("realignmentThreshold 0", "realignmentThreshold", "outside (0, 119.5] degrees"),
        ("realignmentThreshold nan", "realignmentThreshold", "outside"),
        ("verboseMode yes", "verboseMode", "not one of: true, false"),
        ("socialAttentionMode Random", "socialAttentionMode", "not one of: saliency, random"),
        ("platform moon", "platform", "not one of: robot, simulator"),
        ("cameraProjection fisheye", "cameraProjection", "not one of: pinhole, linear"),
        ("statusRate 0.1", "statusRate", "outside [1, 100] Hz"),
    ],
)
def test_bad_value_names_file_line_key_and_accepted_values(tmp_path, line, key, expected):
    text = GOOD.replace("verboseMode TRUE", "verboseMode false") + line + "\n"
    if line.split()[0] in GOOD:
        text = "\n".join(l for l in GOOD.splitlines() if not l.startswith(line.split()[0])) + "\n" + line + "\n"
    path = write(tmp_path, text)
    problems = problems_of(path)
    assert len(problems) == 1, problems
    number = text.splitlines().index(line) + 1
    assert problems[0].startswith(f"{path}:{number}: key '{key}'")
    assert expected in problems[0]


def test_unknown_key_lists_the_known_keys(tmp_path):
    problems = problems_of(write(tmp_path, GOOD + "cmaera FrontCamera\n"))
    assert len(problems) == 1
    assert ":9: unknown key 'cmaera'" in problems[0]
    assert "camera" in problems[0] and "realignmentThreshold" in problems[0]


def test_duplicate_key_names_both_lines(tmp_path):
    problems = problems_of(write(tmp_path, GOOD + "camera StereoCamera\n"))
    assert problems == [f"{tmp_path / 'attention.ini'}:9: key 'camera' is given twice (first at line 3); keep one"]


def test_missing_required_keys_are_all_reported(tmp_path):
    problems = problems_of(write(tmp_path, "platform robot\n"))
    missing = sorted(p.split("'")[1] for p in problems)
    assert missing == ["camera", "robotTopics", "simulatorTopics"]


def test_all_problems_reported_together(tmp_path):
    problems = problems_of(write(tmp_path, "camera X\nverboseMode maybe\nfoo 1\n"))
    assert len(problems) == 5  # camera, verboseMode, foo, robotTopics, simulatorTopics


def test_missing_topic_file(tmp_path):
    path = write(tmp_path, GOOD.replace("pepperTopics.dat", "nowhere.dat"))
    problems = problems_of(path)
    assert len(problems) == 1
    assert f"{path}:5: key 'robotTopics': topic file 'nowhere.dat' not found" in problems[0]


def test_topic_file_next_to_config_wins_over_package_data(tmp_path):
    (tmp_path / "pepperTopics.dat").write_text(
        "FrontCamera /cam\nHead /head\nWheels /wheels\nRobotPose /pose\nJointStates /joints\n"
        "FaceDetection /faces\nSoundLocalization /sound\n"
    )
    config = load_config(write(tmp_path, GOOD))
    assert config.topics_path == tmp_path / "pepperTopics.dat"
    assert config.topics.camera == "/cam" and config.topics.head == "/head"


def test_missing_topic_keys_are_reported_with_the_file(tmp_path):
    (tmp_path / "pepperTopics.dat").write_text("FrontCamera /cam\nHead /head\nWheels relative\n")
    problems = problems_of(write(tmp_path, GOOD))
    text = "\n".join(problems)
    for key in ("JointStates", "FaceDetection", "SoundLocalization", "RobotPose"):
        assert f"topic key '{key}' is missing" in text
    assert "pepperTopics.dat:3: topic key 'Wheels': 'relative' is not an absolute topic name" in text


def test_camera_key_must_exist_in_topic_file(tmp_path):
    (tmp_path / "pepperTopics.dat").write_text(
        "Head /head\nWheels /wheels\nRobotPose /pose\nJointStates /joints\nFaceDetection /f\nSoundLocalization /s\n"
    )
    problems = problems_of(write(tmp_path, GOOD))
    assert len(problems) == 1 and "topic key 'FrontCamera' is missing" in problems[0]


def test_overrides_replace_file_values_and_are_validated(tmp_path):
    path = write(tmp_path, GOOD)
    assert load_config(path, {"camera": "RealSenseCamera"}).topics.camera == "/camera/color/image_raw"
    problems = problems_of(path, overrides={"camera": "Nope"})
    assert problems[0].startswith("parameter ~camera: key 'camera'")


def test_reference_table_lists_every_key():
    table = key_reference_markdown()
    for spec in KEYS:
        assert f"`{spec.key}`" in table


def test_shipped_file_and_readme_table_are_generated_from_the_keys():
    import subprocess
    import sys

    from overt_attention.settings.config import PACKAGE_ROOT

    result = subprocess.run([sys.executable, str(PACKAGE_ROOT / "tools" / "sync_config_docs.py"), "--check"],
                            capture_output=True, text=True)
    assert result.returncode == 0, result.stdout + result.stderr


def test_every_key_is_in_the_shipped_file():
    from overt_attention.settings.config import parse_key_values

    entries, problems = parse_key_values(DEFAULT_CONFIG_PATH.read_text(), str(DEFAULT_CONFIG_PATH))
    assert problems == []
    assert sorted(entries) == sorted(spec.key for spec in KEYS)


# -- typed settings ------------------------------------------------------------------------------
def _landings():
    """(key, record name, field) for every key: Config itself ("") or one group's record."""
    found = [(spec.key, "", spec.field) for spec in CORE_KEYS]
    for name, record in SETTINGS:
        found += [(spec.key, name, spec.field) for spec in record.KEY_SPECS]
    return found


def test_every_key_lands_in_exactly_one_typed_field():
    landings = _landings()
    keys = [key for key, _, _ in landings]
    assert sorted(keys) == sorted(spec.key for spec in KEYS)  # every key, none twice
    assert len(set(keys)) == len(keys)
    places = [(name, field) for _, name, field in landings]
    assert len(set(places)) == len(places)  # no field holds two keys
    config = load_config(DEFAULT_CONFIG_PATH)
    core_fields = set(Config.__dataclass_fields__)
    for key, name, field in landings:
        if name:
            assert hasattr(getattr(config, name), field), (key, name, field)
        else:
            assert field in core_fields, key
    # Every field of a group's record holds a key, except the one derived at load.
    for name, record in SETTINGS:
        fields = set(record.__dataclass_fields__) - {spec.field for spec in record.KEY_SPECS}
        assert fields == ({"base_command_lookahead_s"} if name == "motion" else set()), name


def test_values_are_typed_in_core_units_once_at_load(tmp_path):
    import math

    config = load_config(DEFAULT_CONFIG_PATH, {
        "seekPitch": "-20", "seekYawAngles": "-30, 30", "seekTimeout": "0", "scanYawRange": "-10 10",
        "iorTime": "0", "habituationTime": "3", "voiceFaceTolerance": "10", "socialAttentionMode": "random",
        "xOffsetToHeadYaw": "2", "controlRate": "20", "gazeDeadZone": "3"})
    assert config.seeking.pitch_rad == pytest.approx(math.radians(-20.0))
    assert config.seeking.yaws_rad == pytest.approx((math.radians(-30.0), math.radians(30.0)))
    assert config.seeking.timeout_s is None  # 0: no limit
    assert config.scanning.yaw_range_rad == pytest.approx((math.radians(-10.0), math.radians(10.0)))
    assert config.scanning.ior_time_s is None and config.scanning.habituation_time_s == 3.0
    assert config.social.voice_face_tolerance_rad == pytest.approx(math.radians(10.0))
    assert config.social.strategy is SocialStrategy.RANDOM
    assert config.yaw_offset_rad == pytest.approx(math.radians(2.0))
    assert config.motion.dead_zone_deg == 3.0 and config.motion.base_command_lookahead_s == pytest.approx(0.05)
    assert isinstance(config.seeking.rotations, int) and isinstance(config.motion.oscillation_max_reversals, int)


def test_a_record_built_in_code_has_the_keys_defaults():
    loaded = load_config(DEFAULT_CONFIG_PATH)
    for name, record in SETTINGS:
        built = record() if name != "motion" else record(base_command_lookahead_s=loaded.motion.base_command_lookahead_s)
        assert built == getattr(loaded, name), name


def test_records_are_frozen():
    config = load_config(DEFAULT_CONFIG_PATH)
    for name, _ in SETTINGS:
        with pytest.raises(Exception):
            setattr(getattr(config, name), "anything", 1)
    with pytest.raises(Exception):
        config.social.min_fixation_s = 3.0  # type: ignore[misc]


def test_keyword_keys_arrive_as_enums_that_read_as_their_words():
    from overt_attention.settings.keys.core import HeadGoalPoints, HeadGoalStart
    from overt_attention.settings.keys.motion import BaseInterface, BaseProfile

    config = load_config(DEFAULT_CONFIG_PATH, {"baseInterface": "velocity", "baseVelocityProfile": "trapezoid",
                                               "headGoalStart": "arrival", "headGoalPoints": "all"})
    assert config.motion.base_interface is BaseInterface.VELOCITY
    assert config.motion.base_velocity_profile is BaseProfile.TRAPEZOID
    assert config.head_goal_start is HeadGoalStart.ARRIVAL
    assert config.head_goal_points is HeadGoalPoints.ALL and load_config(DEFAULT_CONFIG_PATH).head_goal_points == "knots"
    # Equal to the word, and written as the word (logs, the start-up description, JSON).
    assert config.motion.base_interface == "velocity" and f"{config.motion.base_interface}" == "velocity"
    assert str(config.head_goal_start) == "arrival" and "%s" % config.motion.base_velocity_profile == "trapezoid"
