"""Scenario files: the shipped ones load; bad ones fail with file, key and value named."""

import math

import numpy as np
import pytest

from overt_attention.sim.people import PersonMotion
from overt_attention.sim.scenario import ScenarioError, load_scenario, parse_scenario, scenario_names

SHIPPED = ("busy_room", "empty_room", "group_of_three", "one_person", "person_behind", "walker")
VALID = "duration_s: 5\nroom: {x_range_m: [-3, 5], y_range_m: [-3, 3]}\n"


def test_shipped_scenarios_are_all_there_and_load():
    assert set(SHIPPED) <= set(scenario_names())
    for name in SHIPPED:
        scenario = load_scenario(name)
        assert scenario.name == name and scenario.duration_s > 0


def test_shipped_scenarios_say_what_they_promise():
    group = load_scenario("group_of_three")
    assert len(group.people) == 3 and sum(bool(p.speaks) for p in group.people) == 1
    behind = load_scenario("person_behind").people[0]
    assert math.degrees(math.atan2(behind.position_m[1], behind.position_m[0])) == pytest.approx(135.0, abs=0.1)
    assert behind.looks_at == ((0.0, math.inf),)
    busy = load_scenario("busy_room")
    assert len(busy.objects) + len(busy.posters) >= 6 and 2 <= len(busy.people) <= 3
    walker = load_scenario("walker").people[0]
    assert walker.path.speed_m_s == 0.5 and walker.position_m[0] == 2.0


def test_walker_walks_at_half_a_metre_per_second_across_at_two_metres():
    motion = PersonMotion(load_scenario("walker").people[0])
    head = np.array([0.0, 0.0, 1.2])
    a, b = motion.state_at(2.0, head), motion.state_at(6.0, head)
    assert b.position_m[1] - a.position_m[1] == pytest.approx(2.0)  # 4 s at 0.5 m/s
    assert a.position_m[0] == b.position_m[0] == 2.0
    assert math.degrees(a.heading_rad) == pytest.approx(90.0)  # facing its path (+y)
    back = motion.state_at(1.0 + 12.0 + 2.0, head)  # 6 m across takes 12 s, then 2 s back
    assert back.position_m[1] == pytest.approx(2.0) and math.degrees(back.heading_rad) == pytest.approx(-90.0)


def test_unknown_scenario_name_lists_the_shipped_ones():
    with pytest.raises(FileNotFoundError, match="one_person"):
        load_scenario("no_such_room")


def test_errors_name_file_key_and_value_and_are_all_reported():
    text = VALID + """
people:
  - {name: a, height_m: 17.0, position_m: [1.0, 0.0], facing: sideways}
  - {name: b, position_m: [9.0, 0.0], speaks: [[3.0, 1.0]]}
camera: {name: FrontCam, width_px: 800, height_px: 600}
sound: {sign: 0}
colour_of_sky: blue
"""
    with pytest.raises(ScenarioError) as info:
        parse_scenario(text, source="bad.yaml")
    message = str(info.value)
    problems = info.value.problems
    assert len(problems) == 8, problems
    for fragment in (
        "bad.yaml: `people[0].height_m` must be in [0.9, 2.2] (a person's height in metres); got 17.0",
        "bad.yaml: `people[0].facing` must be `robot`, `path` or a heading in degrees; got 'sideways'",
        "`people[1].position_m` must lie inside the room",
        "`people[1].speaks[0]` must be a pair [start_s, end_s]",
        "`camera.name` must be one of: FrontCamera, StereoCamera, RealSenseCamera; got 'FrontCam'",
        "`camera.width_px/height_px` must be one of 320x240, 640x480; got '800x600'",
        "`colour_of_sky` is not a known key",
        "`sound.sign` must be 1 (positive degrees = left) or -1 (positive = right); got 0",
    ):
        assert fragment in message, fragment


def test_missing_required_keys_and_bad_types():
    with pytest.raises(ScenarioError) as info:
        parse_scenario("room: {height_m: tall}\nobjects: [{name: x, shape: cone}]\n", source="thin.yaml")
    message = str(info.value)
    assert "`duration_s` is required" in message
    assert "`room.height_m` must be a finite number; got 'tall'" in message
    assert "`objects[0].shape` must be one of: box, cylinder, sphere; got 'cone'" in message
    assert "`objects[0].position_m` is required" in message


def test_not_yaml_and_not_a_mapping():
    with pytest.raises(ScenarioError, match="x.yaml: not valid YAML"):
        parse_scenario("a: [1, 2", source="x.yaml")
    with pytest.raises(ScenarioError, match="must hold a mapping; got list"):
        parse_scenario("- 1\n- 2\n", source="y.yaml")
