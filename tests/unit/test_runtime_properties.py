"""Property tests: random and adversarial percepts into the supervised controller, in every mode.

Asserted for every generated run: nothing escapes the tick (guarantee 1), every head goal and base
command lies inside the safety envelope (guarantee 4), a mode change is atomic (the mode reported
after a request and a tick is the one requested, and the active mode is that mode), and the
validator refuses every value the core must not see (guarantee 3).
"""

from __future__ import annotations

import math

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from overt_attention.settings.config import DEFAULT_CONFIG_PATH, load_config
from overt_attention.control.controller import AttentionController
from overt_attention.runtime.supervisor import TickSupervisor
from overt_attention.runtime.validation import InputValidator
from overt_attention.types import (
    CameraFrame, Face, FaceFrame, JointStateSample, ModeName, Percepts, RobotPose, SoundDirection,
)

CONFIG = load_config(DEFAULT_CONFIG_PATH)
MODES = ("disabled", "location", "social", "scanning", "seeking", "seek", "Social", "")

wild = st.one_of(st.floats(allow_nan=True, allow_infinity=True, width=32),
                 st.sampled_from([0.0, -0.0, 1e308, -1e308, math.nan, math.inf, -math.inf, 1e-320]))
sane_angle = st.floats(-3.5, 3.5)
stamp_offset = st.one_of(st.floats(-5.0, 0.5), wild)


@st.composite
def faces(draw):
    count = draw(st.integers(0, 12))
    label_pool = draw(st.sampled_from(["fixed", "changing"]))
    return tuple(
        Face(label=str(i) if label_pool == "fixed" else str(draw(st.integers(0, 10**6))),
             x_px=draw(st.one_of(st.floats(-100, 800), wild)), y_px=draw(st.one_of(st.floats(-100, 600), wild)),
             depth_m=draw(st.one_of(st.floats(-1, 10), wild)), width_px=draw(st.floats(0, 300)),
             height_px=draw(st.floats(0, 300)), mutual_gaze=draw(st.booleans()))
        for i in range(count))


@st.composite
def percepts(draw, now_s: float):
    def maybe(strategy):
        return draw(st.one_of(st.none(), strategy))

    joints = maybe(st.builds(JointStateSample, st.just(now_s) | stamp_offset.map(lambda d: now_s + d),
                             st.one_of(sane_angle, wild), st.one_of(sane_angle, wild), wild, wild))
    pose = maybe(st.builds(RobotPose, st.just(now_s), st.one_of(st.floats(-50, 50), wild),
                           st.one_of(st.floats(-50, 50), wild), st.one_of(st.floats(-10, 10), wild)))
    sound = maybe(st.builds(SoundDirection, stamp_offset.map(lambda d: now_s + d), st.one_of(sane_angle, wild)))
    face_frame = maybe(st.builds(FaceFrame, stamp_offset.map(lambda d: now_s + d), faces()))
    size = draw(st.sampled_from([(0, 0), (1, 1), (3, 7), (64, 48), (160, 120)]))
    image = maybe(st.just(CameraFrame(now_s, np.full((size[1], size[0], 3), draw(st.integers(0, 255)), np.uint8))))
    return Percepts(joints=joints, faces=face_frame, sound=sound, pose=pose, image=image)


def assert_inside_envelope(controller: AttentionController, decision) -> None:
    if decision.head is not None:
        assert controller.envelope.violations(decision.head) == []
    base = decision.base
    if base is not None and not base.stop:
        value = base.angle_rad if base.angle_rad is not None else base.angular_vel_rad_s
        assert math.isfinite(value)
        bound = (controller.envelope.base.max_angle_per_command_rad if base.angle_rad is not None
                 else controller.envelope.base.max_vel_rad_s)
        assert abs(value) <= bound + 1e-12


@settings(max_examples=30, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(st.data())
def test_random_percepts_never_escape_the_tick_nor_the_envelope(data):
    controller = AttentionController(CONFIG)
    supervisor = TickSupervisor(controller)
    now = 0.0
    for _ in range(data.draw(st.integers(5, 15), label="ticks")):
        if data.draw(st.booleans(), label="request"):
            state = data.draw(st.sampled_from(MODES), label="state")
            location = tuple(data.draw(st.lists(st.one_of(st.floats(-20, 20), wild), min_size=3, max_size=3)))
            accepted = supervisor.set_mode(state, location).success
            if accepted:
                expected = ModeName.SEEKING if state == "seek" else ModeName(state)
                assert controller.mode is expected  # reported at once
                decision = supervisor.step(data.draw(percepts(now)), now)
                assert controller.active_mode.name is expected and controller.mode is expected  # atomic
                assert_inside_envelope(controller, decision)
        now += data.draw(st.sampled_from([0.0, 0.001, 0.05, 0.1, 1.0, -3.0]), label="dt")  # time may go back
        decision = supervisor.step(data.draw(percepts(now)), now)
        assert_inside_envelope(controller, decision)


@settings(max_examples=150, deadline=None, derandomize=True)
@given(st.data())
def test_the_validator_lets_through_only_values_the_core_may_see(data):
    validator = InputValidator()
    limits = validator.head_limits
    now = data.draw(st.floats(0, 1e4))
    joints = data.draw(st.builds(JointStateSample, st.floats(0, 1e4) | wild, wild | sane_angle, wild | sane_angle,
                                 wild | st.just(0.0), wild | st.just(0.0)))
    checked = validator.joints(joints, now)
    if checked.ok:
        assert all(math.isfinite(v) for v in (joints.pitch_rad, joints.yaw_rad, joints.stamp_s))
        assert limits.yaw_min_rad - 0.1 <= joints.yaw_rad <= limits.yaw_max_rad + 0.1
    else:
        assert checked.problem
    sound = validator.sound(SoundDirection(now, data.draw(wild | sane_angle)), now)
    assert not sound.ok or abs(sound.value.azimuth_rad) <= math.pi + 1e-9
    pose = validator.pose(RobotPose(now, data.draw(wild), data.draw(wild), data.draw(wild | sane_angle)), now)
    assert not pose.ok or all(math.isfinite(v) for v in (pose.value.x_m, pose.value.y_m, pose.value.theta_rad))
    frame = validator.faces(FaceFrame(now, data.draw(faces())), now)
    assert not frame.ok or all(math.isfinite(f.x_px) and math.isfinite(f.y_px) for f in frame.value.faces)
