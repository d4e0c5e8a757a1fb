"""Social mode, the design's case 3 over a real master: a single voice burst, no face.

D5.3: with no face and a voice, "the head is focused towards the direction of sound". The node and
the simulator run as processes (``social_voice_only``: a person 35 degrees to the left, turned away,
who speaks once for 0.6 s); the simulator's ground truth says where the head and the base were.
Done when: the head is at the voice within 1 s of the onset and the base does not move in the
next 5 s (``voiceBackSearch`` off, the default).
"""

from __future__ import annotations

import math

import pytest

from test_social_ros import CONFIG, finished_run

pytestmark = pytest.mark.ros

#: The head is "at the voice" when its yaw in the world is this close to the speaker's bearing.
AT_VOICE_DEG = 5.0
#: The base "does not move": heading and position within these of the start.
BASE_STILL_DEG = 0.5
BASE_STILL_M = 0.01


@pytest.fixture(scope="module")
def voice_only(ros_client):
    return finished_run(ros_client, "social_voice_only", "social", 8.4)


def head_world_yaw_deg(truth: dict) -> float:
    return truth["head"]["yaw_deg"] + truth["robot"]["theta_deg"]


def bearing_deg(truth: dict, name: str) -> float:
    p = next(p for p in truth["people"] if p["name"] == name)
    robot = truth["robot"]
    x, y = p["face_centre_m"][0] - robot["x_m"], p["face_centre_m"][1] - robot["y_m"]
    return math.degrees(math.atan2(y, x))


def test_a_single_voice_burst_turns_the_head_to_it_and_the_base_stays(voice_only):
    assert CONFIG.social.voice_back_search is False  # the shipped default
    speaker = voice_only.scenario.person("kwame")
    (onset_s, end_s), = speaker.speaks
    truths = voice_only.truths()
    assert not any(p["face_visible"] for g in truths for p in g["people"]), "the speaker's face must stay unseen"
    start = next(g for g in truths if g["stamp_s"] >= onset_s)
    miss0 = abs(head_world_yaw_deg(start) - bearing_deg(start, "kwame"))
    assert miss0 > 20.0, f"the head must look elsewhere at the onset (it was {miss0:.1f} deg from the voice)"
    misses = [(g["stamp_s"], abs(head_world_yaw_deg(g) - bearing_deg(g, "kwame"))) for g in truths
              if g["stamp_s"] >= onset_s]
    reached = next((t for t, miss in misses if miss <= AT_VOICE_DEG), None)
    assert reached is not None, f"the head never came within {AT_VOICE_DEG} deg of the voice"
    # The base: still over the 5 s after the head reached the voice. The head: on the voice until
    # then too, unless neutralPoseTimeout (5 s after the last voice message) brings it back first.
    window = [g for g in truths if onset_s <= g["stamp_s"] <= reached + 5.0]
    assert window[-1]["stamp_s"] >= reached + 4.9
    hold_until_s = min(reached + 5.0, end_s + CONFIG.social.neutral_pose_timeout_s - 0.1)
    stays = [miss for t, miss in misses if reached + 0.2 <= t <= hold_until_s]
    turn = max(abs(g["robot"]["theta_deg"] - start["robot"]["theta_deg"]) for g in window)
    moved = max(math.hypot(g["robot"]["x_m"] - start["robot"]["x_m"], g["robot"]["y_m"] - start["robot"]["y_m"])
                for g in window)
    wheel_cmds = [(t, m) for t, m in voice_only.wheels.all()
                  if onset_s <= t <= reached + 5.0 and (m.angular.z != 0.0 or m.linear.x != 0.0 or m.linear.y != 0.0)]
    print(f"voice only: head at the voice {reached - onset_s:.2f} s after the onset "
          f"(from {miss0:.1f} deg); then within {max(stays):.2f} deg of it up to {hold_until_s:.1f} s; "
          f"base turned {turn:.3f} deg, moved {moved * 1000:.1f} mm, {len(wheel_cmds)} non-zero wheel commands")
    assert reached - onset_s <= 1.0
    assert max(stays) <= AT_VOICE_DEG, "the head left the voice's direction"
    assert turn <= BASE_STILL_DEG and moved <= BASE_STILL_M
    assert not wheel_cmds, f"the base was commanded: {wheel_cmds[:3]}"
