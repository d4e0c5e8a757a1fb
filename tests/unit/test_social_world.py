"""Social mode in the simulated room, in-process: SimWorld + AttentionController, closed loop at 50 Hz.

The controller (with its motion layer) drives the simulated head and base; the world's face and
sound stand-ins feed it with their latencies; the world's ground truth judges the result.
"""

import math

import numpy as np
import pytest

from overt_attention.settings.config import DEFAULT_CONFIG_PATH, load_config
from overt_attention.control.controller import AttentionController
from overt_attention.types import CameraFrame, ModeStatus, Percepts

sim_world = pytest.importorskip("overt_attention.sim.world")

DT_S = 0.02


class WorldLoop:
    """The controller in social mode closed over a simulated world."""

    def __init__(self, scenario: str, seed: int = 0, **overrides):
        try:
            self.world = sim_world.SimWorld.from_scenario(scenario, seed=seed)
        except sim_world.SimModelMissingError as error:  # pragma: no cover - make setup builds it
            pytest.fail(f"the simulator model is missing ({error}); run make setup")
        camera = self.world.scenario.camera
        overrides.setdefault("camera", camera.name)
        config = load_config(DEFAULT_CONFIG_PATH, {k: str(v) for k, v in overrides.items()})
        self.controller = AttentionController(config)
        # The face node's image size: faces are in pixels of this image (the node gets it from the camera).
        self.image = CameraFrame(0.0, np.zeros((camera.height_px, camera.width_px, 3), dtype=np.uint8))
        self.faces = self.sound = None
        self.now_s = 0.0
        self.log = []  # (t, decision, ground truth)
        assert self.controller.set_mode("social").success

    def tick(self):
        self.now_s += DT_S
        t, w = self.now_s, self.world
        w.step(t)
        for frame in w.poll_faces(t):
            self.faces = frame
        for sound in w.poll_sound(t):
            self.sound = sound
        percepts = Percepts(joints=w.joint_state(), faces=self.faces, sound=self.sound, pose=w.robot_pose(),
                            image=self.image)
        decision = self.controller.step(percepts, t)
        w.apply_decision(decision, t)
        self.log.append((t, decision, w.ground_truth(t)))

    def run(self, seconds: float):
        for _ in range(int(round(seconds / DT_S))):
            self.tick()
        return self

    def close(self):
        self.world.close()


@pytest.fixture
def loop():
    loops = []

    def make(scenario, **overrides):
        loops.append(WorldLoop(scenario, **overrides))
        return loops[-1]

    yield make
    for item in loops:
        item.close()


def test_group_of_three_head_reaches_the_speaker_within_1s_of_speech_onset(loop):
    world = loop("group_of_three")
    onset_s = world.world.scenario.person("kofi").speaks[0][0]  # 1.0 s
    world.run(onset_s + 3.0)
    # Reached: the optical axis within 5 deg of the speaker's face (a face is ~4.5 deg wide at 2 m).
    reached = [t for t, _, g in world.log if t >= onset_s and math.degrees(g.person("kofi").angle_from_axis_rad) < 5.0]
    assert reached, "the head never reached the speaker"
    assert reached[0] - onset_s <= 1.0
    # ... and stays with the speaker while they speak.
    assert all(math.degrees(g.person("kofi").angle_from_axis_rad) < 5.0 for t, _, g in world.log
               if reached[0] + 0.2 <= t <= onset_s + 3.0)


def test_walker_stays_within_3_deg_of_the_image_centre(loop):
    world = loop("walker")
    world.run(22.0)
    visible_since = None
    errors = []
    for t, _, g in world.log:
        person = g.person("amara")
        if not person.face_visible:
            visible_since = None
            continue
        visible_since = t if visible_since is None else visible_since
        if t - visible_since >= 1.0 and person.walking:  # tracking, after (re)acquisition
            errors.append(math.degrees(person.angle_from_axis_rad))
    assert len(errors) >= 500  # ~10 s of tracking at 50 Hz
    assert max(errors) <= 3.0
    assert float(np.median(errors)) <= 1.5


def test_voice_from_behind_heard_once_turns_the_head_to_where_it_seemed_and_not_the_base(loop):
    # person_behind speaks from 135 deg; the two microphones hear 45 deg, and the simulated sound
    # node sends three messages (3.07-3.75 s) before the source is lateral: one burst. Issue 14:
    # the head turns toward the voice and stays; no back search for a single burst (even when on).
    for overrides in ({}, {"voiceBackSearch": "true"}):
        world = loop("person_behind", **overrides)
        world.run(9.0)
        headings = [math.degrees(g.robot.theta_rad) for _, _, g in world.log]
        assert max(abs(h) for h in headings) < 0.5, overrides
        assert not any("looking behind" in d.reason for _, d, _ in world.log), overrides
        yaws = [math.degrees(g.head.yaw_rad) for t, _, g in world.log if 4.5 <= t <= 8.0]
        assert min(yaws) > 35.0 and max(yaws) < 60.0, (overrides, min(yaws), max(yaws))


def test_mutual_gaze_gives_success_within_half_a_second(loop):
    world = loop("social_visitor")
    gaze_from_s = world.world.scenario.person("amara").looks_at[0][0]  # 3.0 s
    world.run(gaze_from_s + 1.5)
    statuses = [(t, d.status) for t, d, _ in world.log]
    assert all(status is ModeStatus.DEFAULT for t, status in statuses if t < gaze_from_s)
    first = next(t for t, status in statuses if status is ModeStatus.SUCCESS)
    assert first - gaze_from_s <= 0.5
    assert all(status is ModeStatus.SUCCESS for t, status in statuses if t >= first)


def test_no_face_switch_faster_than_min_fixation(loop):
    world = loop("social_quiet_group")
    world.run(20.0)
    mode = world.controller.active_mode
    assert mode.settings.min_fixation_s == pytest.approx(1.5)
    switches = []
    previous = None
    for t, decision, _ in world.log:
        if " wins with " in decision.reason and "; stays" not in decision.reason:
            label = decision.reason.split("face ", 1)[1].split(" ", 1)[0]
            if label != previous:
                switches.append((t, label))
                previous = label
    assert len(switches) >= 5  # habituation keeps attention moving among the three
    gaps = [b[0] - a[0] for a, b in zip(switches, switches[1:])]
    assert min(gaps) >= 1.5 - 1e-9
    assert {label for _, label in switches} == {"1", "2", "3"}
