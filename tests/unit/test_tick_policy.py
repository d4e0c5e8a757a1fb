"""When a timer tick steps the core: every tick, the idle rate, or the mode's quiet rate (``timer_tick_steps``).

The shells' loop and the offline runner share the policy; these tests drive the offline runner, whose
ticks are the node's on a recording's clock.
"""

import numpy as np
import pytest

from overt_attention.settings.config import DEFAULT_CONFIG_PATH, load_config
from overt_attention.runtime.offline import Arrival, ModeCall, OfflineRunner, timer_tick_steps
from overt_attention.modes.scanning import ScanningMode
from overt_attention.modes.social import SocialMode
from overt_attention.types import CameraFrame, Face, FaceFrame, JointStateSample, RobotPose

CONFIG = load_config(DEFAULT_CONFIG_PATH)


def arrivals(seconds: float, *, image_hz: float = 0.0, face_hz: float = 0.0):
    """Joint states and the pose at 50 Hz, camera images and a face at the rates given, in time order."""
    items = []
    rng = np.random.default_rng(0)
    for k in range(int(seconds * 50)):
        t = 0.001 + k / 50
        items += [Arrival(t, "JointStates", JointStateSample(t, -0.2, 0.0)), Arrival(t, "RobotPose", RobotPose(t, 0, 0, 0))]
    for rate, make in ((image_hz, lambda t: Arrival(t, "Camera", CameraFrame(
            t, rng.integers(0, 255, (240, 320, 3), dtype=np.uint8)))),
                       (face_hz, lambda t: Arrival(t, "FaceDetection", FaceFrame(t, (Face("1", 160.0, 120.0, 1.2),))))):
        if rate:
            items += [make(0.0037 + k / rate) for k in range(int(seconds * rate))]
    return sorted(items, key=lambda item: item.stamp_s)


def step_times(mode: str, items, seconds: float):
    runner = OfflineRunner(CONFIG)
    ticks = list(runner.run([ModeCall(0.0, mode)] + items))
    return np.array([t.now_s for t in ticks if 1.0 <= t.now_s < seconds])  # after the mode's start


def test_social_without_faces_steps_at_its_quiet_rate():
    times = step_times("social", arrivals(4.0), 4.0)
    gaps = np.diff(times)
    assert SocialMode.quiet_rate_hz == 10.0
    assert np.all(gaps >= 0.1 - 1e-9) and np.all(gaps <= 0.1 + 0.02 + 1e-9), gaps  # 10 Hz on the 50 Hz timer
    # Camera images do not count for a mode that does not read them.
    assert len(step_times("social", arrivals(4.0, image_hz=30.0), 4.0)) == len(times)


def test_every_face_message_steps_at_once():
    items = arrivals(3.0, face_hz=15.0)
    times = step_times("social", items, 3.0)
    faces = [item.stamp_s for item in items if item.role == "FaceDetection" and 1.0 <= item.stamp_s < 3.0]
    assert all(np.any(np.abs(times - t) < 1e-9) for t in faces)  # a woken tick at each face's arrival


def test_scanning_steps_on_every_image():
    items = arrivals(3.0, image_hz=30.0)
    times = step_times("scanning", items, 3.0)
    images = [item.stamp_s for item in items if item.role == "Camera" and 1.0 <= item.stamp_s < 2.98]
    assert ScanningMode.quiet_rate_hz == 10.0
    for t in images:  # the first timer tick after each image steps
        after = times[times >= t]
        assert after.size and after[0] - t <= 0.02 + 1e-9
    assert len(times) < 0.8 * 50 * 2.0  # fewer steps than the timer's ticks


class _Controller:
    """What the policy reads of a controller."""

    def __init__(self, idle=False, quiet_rate_hz=None, reads_images=False):
        self.idle = idle
        self.quiet_rate_hz = quiet_rate_hz
        self.active_mode = type("Mode", (), {"reads_images": reads_images})()


@pytest.mark.parametrize("controller, since_s, new_image, steps", [
    (_Controller(idle=True), 0.1, False, False), (_Controller(idle=True), 0.2, False, True),
    (_Controller(), 0.0, False, True),  # no quiet rate: every tick
    (_Controller(quiet_rate_hz=10.0), 0.05, False, False), (_Controller(quiet_rate_hz=10.0), 0.1, False, True),
    (_Controller(quiet_rate_hz=10.0), 0.02, True, False),  # an image, but the mode does not read them
    (_Controller(quiet_rate_hz=10.0, reads_images=True), 0.02, True, True),
])
def test_the_policy(controller, since_s, new_image, steps):
    assert timer_tick_steps(controller, since_s, new_image) is steps


def test_a_pending_request_or_a_busy_base_steps_every_tick():
    from overt_attention.control.controller import AttentionController

    controller = AttentionController(CONFIG)
    controller.step(OfflineRunner(CONFIG).snapshot(), 0.0)
    assert controller.set_mode("social").success
    assert controller.quiet_rate_hz is None  # the request is still pending
    controller.step(OfflineRunner(CONFIG).snapshot(), 0.02)
    assert controller.quiet_rate_hz == 10.0
    controller.planner.stop_base(0.04)  # a stop is owed to the base
    assert controller.quiet_rate_hz is None
    assert controller.step(OfflineRunner(CONFIG).snapshot(), 0.06).base.stop
    assert controller.quiet_rate_hz == 10.0  # sent


@pytest.mark.parametrize("interface, quiet_during_turn", [("moveto", True), ("velocity", False)])
def test_a_base_turn_needs_every_tick_only_to_stream_its_rate(interface, quiet_during_turn):
    from overt_attention.control.controller import AttentionController
    from overt_attention.types import HeadPose, Percepts

    config = load_config(DEFAULT_CONFIG_PATH, {"baseInterface": interface})
    controller = AttentionController(config)
    percepts = Percepts(joints=JointStateSample(0.0, -0.2, 0.0), pose=RobotPose(0.0, 0.0, 0.0, 0.0))
    controller.step(percepts, 0.0)
    assert controller.set_mode("social").success
    controller.step(percepts, 0.02)
    controller.planner.retarget(HeadPose(-0.2, 2.5), 0.04)  # behind the robot: the base turns
    first = controller.planner.base_command(0.04)
    assert first is not None and not first.stop and controller.planner.base_active(0.5)
    assert (controller.quiet_rate_hz == 10.0) is quiet_during_turn
