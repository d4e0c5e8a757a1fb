"""The core on its own, with no shell validating for it: no percept makes work or memory unbounded.

A measured head yaw of 2e5 rad (finite, far outside the joint range) once made the core plan a
head move of about 10^5 s and sample it at 50 Hz: gigabytes of trajectory points from one joint
state (a property run of 60 examples grew to 5 GB). The controller now leaves a percept outside
:mod:`overt_attention.perception.limits` out of the tick. The property run here gives raw wild values
straight to :meth:`AttentionController.step` in a child process whose address space is limited,
so that a regression fails at once with a MemoryError instead of filling the machine.
"""

from __future__ import annotations

import math
import resource
import subprocess
import sys
import tracemalloc
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from overt_attention.settings.config import DEFAULT_CONFIG_PATH, load_config
from overt_attention.control.controller import AttentionController
from overt_attention.types import (
    CameraFrame, Face, FaceFrame, JointStateSample, Percepts, RobotPose, SoundDirection,
)

CONFIG = load_config(DEFAULT_CONFIG_PATH)
MODES = ("location", "social", "scanning", "seeking")
#: No head goal of the core has more points than this (a full yaw sweep has about 150 at 50 Hz).
MAX_POINTS = 1000
#: The child's address space (the interpreter with numpy takes a few hundred MB of it).
CHILD_ADDRESS_SPACE_BYTES = 2_000_000_000

WILD = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.floats(allow_nan=True, allow_infinity=True, width=32),
    st.sampled_from([math.nan, math.inf, -math.inf, 1e308, -1e308, 3e38, 2e5, -2e5, 5e4, 1e-320, 0.0, -0.0]),
)
SIZES = st.sampled_from([(0, 0), (1, 1), (1, 4000), (4000, 1), (7, 7), (8, 8), (64, 48), (2561, 1920)])


@st.composite
def wild_percepts(draw, now_s: float):
    def maybe(strategy):
        return draw(st.one_of(st.none(), strategy))

    stamp = st.one_of(st.just(now_s), WILD)
    faces = st.lists(st.builds(Face, st.text(max_size=3), WILD, WILD, WILD, WILD, WILD, st.booleans()),
                     max_size=3).map(tuple)
    width, height = draw(SIZES)
    image = CameraFrame(draw(stamp), np.zeros((height, width, 3), np.uint8))
    return Percepts(
        joints=maybe(st.builds(JointStateSample, stamp, WILD, WILD, WILD, WILD)),
        faces=maybe(st.builds(FaceFrame, stamp, faces)),
        sound=maybe(st.builds(SoundDirection, stamp, WILD)),
        pose=maybe(st.builds(RobotPose, stamp, WILD, WILD, WILD)),
        image=image if draw(st.booleans()) else None,
    )


@settings(max_examples=60, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(st.data())
def wild_values_straight_to_the_core(data):
    """Run in the child: every tick returns, every head goal is small, nothing raises."""
    controller = AttentionController(CONFIG)
    mode = data.draw(st.sampled_from(MODES), label="mode")
    assert controller.set_mode(mode, (3.0, 0.5, 1.2)).success
    now = data.draw(st.sampled_from([0.0, 1e9, 1e15]), label="start")
    for _ in range(data.draw(st.integers(3, 8), label="ticks")):
        decision = controller.step(data.draw(wild_percepts(now)), now)
        assert decision.head is None or len(decision.head.points) <= MAX_POINTS, len(decision.head.points)
        now += data.draw(st.sampled_from([0.0, 0.02, 0.5, 3.0]), label="dt")


CHILD = """
import resource, sys
resource.setrlimit(resource.RLIMIT_AS, ({limit}, {limit}))
sys.path.insert(0, {here!r})
import test_core_bounds
test_core_bounds.wild_values_straight_to_the_core()
print("peak MB", resource.getrusage(resource.RUSAGE_SELF).ru_maxrss // 1024)
"""


def test_wild_values_straight_to_the_core_stay_in_bounded_memory():
    here = str(Path(__file__).resolve().parent)
    child = subprocess.run([sys.executable, "-c", CHILD.format(limit=CHILD_ADDRESS_SPACE_BYTES, here=here)],
                           capture_output=True, text=True, timeout=600)
    print(child.stdout[-500:])
    assert child.returncode == 0, child.stdout[-3000:] + child.stderr[-5000:]
    peak_mb = int(child.stdout.split("peak MB")[-1])
    assert peak_mb < 500, peak_mb


@pytest.mark.parametrize("yaw_rad, yaw_vel_rad_s", [(2e5, 0.0), (5e4, 0.0), (-3e3, 0.0), (0.3, 1e308), (0.3, 3e38)])
def test_a_wild_measured_joint_state_plans_no_huge_head_move(yaw_rad, yaw_vel_rad_s):
    controller = AttentionController(CONFIG)
    assert controller.set_mode("location", (3.0, 0.5, 1.2)).success
    tracemalloc.start()
    try:
        decision = controller.step(Percepts(joints=JointStateSample(0.0, -0.2, yaw_rad, 0.0, yaw_vel_rad_s),
                                            pose=RobotPose(0.0, 0.0, 0.0, 0.0)), 0.0)
        peak_bytes = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak_bytes < 20e6, peak_bytes  # 2e5 rad planned 2.5 GB of points before
    assert decision.head is None or len(decision.head.points) <= MAX_POINTS


def test_an_inadmissible_percept_is_left_out_and_an_admissible_one_kept(caplog):
    controller = AttentionController(CONFIG)
    assert controller.set_mode("location", (3.0, 0.5, 1.2)).success
    pose = RobotPose(0.0, 0.0, 0.0, 0.0)
    wild_joints = controller.step(Percepts(joints=JointStateSample(0.0, -0.2, 2e5), pose=pose), 0.0)
    assert wild_joints.head is None  # the head's position is unknown: nothing is planned from it
    assert "a joints percept was left out of the tick: HeadYaw" in caplog.text
    good = controller.step(Percepts(joints=JointStateSample(0.1, -0.2, 0.0), pose=RobotPose(0.1, 0.0, 0.0, 0.0)), 0.1)
    assert good.head is not None and good.head.duration_s < 5.0
    with pytest.raises(ValueError):
        controller.step(Percepts(), math.nan)


def test_the_child_really_is_limited():
    """The limit catches an allocation the size of the old spike (so the property run can fail)."""
    code = (f"import resource, numpy; resource.setrlimit(resource.RLIMIT_AS, ({CHILD_ADDRESS_SPACE_BYTES},) * 2)\n"
            "numpy.ones(600_000_000)")
    child = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert child.returncode != 0 and "MemoryError" in child.stderr, child.stderr[-2000:]
