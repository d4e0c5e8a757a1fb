"""The supervised tick: a failing mode never escapes, the robot is made safe, the mode comes back or is held."""

from __future__ import annotations

import logging
import math

import pytest

from overt_attention.settings.config import DEFAULT_CONFIG_PATH, load_config
from overt_attention.control.controller import MODE_TABLE, AttentionController
from overt_attention.perception.geometry import base_to_world, head_joint_in_base_m
from overt_attention.modes.base import Mode
from overt_attention.runtime.supervisor import FIRST_RETRY_DELAY_S, MAX_FAILURES_IN_ROW, TickSupervisor
from overt_attention.types import (
    BaseRotation, Decision, GazeRequest, HeadPose, JointStateSample, ModeName, ModeStatus, Percepts, RobotPose,
)

CONFIG = load_config(DEFAULT_CONFIG_PATH)


class FlakyMode(Mode):
    """Social's slot, raising while ``failing`` is set; counts its entries."""

    name = ModeName.SOCIAL
    failing = False
    entries = 0

    def enter(self, now_s, request) -> None:
        FlakyMode.entries += 1

    def step(self, percepts, now_s) -> Decision:
        if FlakyMode.failing:
            raise ValueError("image size must be positive")
        return Decision(ModeStatus.DEFAULT, gaze=GazeRequest(HeadPose(0.0, 0.3)))


@pytest.fixture()
def supervised():
    FlakyMode.failing, FlakyMode.entries = False, 0
    controller = AttentionController(CONFIG, mode_table={**MODE_TABLE, ModeName.SOCIAL: FlakyMode})
    return TickSupervisor(controller)


PERCEPTS = Percepts(joints=JointStateSample(0.0, -0.2, 0.0), pose=RobotPose(0.0, 0.0, 0.0, 0.0))


def test_a_failing_tick_returns_the_safe_decision_and_logs_the_traceback_once(supervised, caplog):
    assert supervised.set_mode("social").success
    supervised.step(PERCEPTS, 0.0)
    FlakyMode.failing = True
    with caplog.at_level(logging.ERROR, logger="overt_attention.runtime.supervisor"):
        decision = supervised.step(PERCEPTS, 0.1)
        for i in range(3):  # retries fail too, within the throttle period
            supervised.step(PERCEPTS, 0.2 + 10.0 * i)
    assert decision.cancel_head and decision.head is None and decision.base == BaseRotation(stop=True)
    assert "image size must be positive" in decision.reason
    with_traceback = [r for r in caplog.records if r.exc_info]
    assert len(with_traceback) == 1 and "Traceback" not in with_traceback[0].getMessage()
    assert supervised.state.errors_total >= 2
    assert supervised.state.last_error == "ValueError: image size must be positive"


def test_the_mode_is_re_entered_after_a_delay_that_doubles(supervised):
    supervised.set_mode("social")
    supervised.step(PERCEPTS, 0.0)
    entries = FlakyMode.entries
    FlakyMode.failing = True
    supervised.step(PERCEPTS, 1.0)  # failure 1: retry at 1.0 + 0.25
    assert supervised.state.retry_at_s == pytest.approx(1.0 + FIRST_RETRY_DELAY_S)
    held = supervised.step(PERCEPTS, 1.1)
    assert held.head is None and held.gaze is None and FlakyMode.entries == entries  # waiting: not re-entered
    supervised.step(PERCEPTS, 1.3)  # re-entered, fails again: failure 2, delay 0.5
    assert FlakyMode.entries == entries + 1
    assert supervised.state.retry_at_s == pytest.approx(1.3 + 2 * FIRST_RETRY_DELAY_S)
    FlakyMode.failing = False
    decision = supervised.step(PERCEPTS, 1.9)
    assert FlakyMode.entries == entries + 2 and supervised.state.failures_in_row == 0
    assert decision.head is not None  # the mode runs again and moves the head


def test_after_repeated_failures_the_mode_is_held_until_a_new_request(supervised, caplog):
    supervised.set_mode("social")
    FlakyMode.failing = True
    now = 0.0
    with caplog.at_level(logging.ERROR):
        for _ in range(MAX_FAILURES_IN_ROW * 4):
            now += 10.0
            supervised.step(PERCEPTS, now)
    state = supervised.state
    assert state.held and state.failures_in_row == MAX_FAILURES_IN_ROW and state.errors_total == MAX_FAILURES_IN_ROW
    assert any("held (head still, base stopped)" in r.getMessage() for r in caplog.records)
    quiet = supervised.step(PERCEPTS, now + 1)
    assert quiet.head is None and quiet.gaze is None and quiet.base is None
    FlakyMode.failing = False
    assert supervised.set_mode("social").success
    assert not supervised.state.held
    assert supervised.step(PERCEPTS, now + 2).head is not None


def test_set_mode_refuses_a_location_inside_the_head_with_the_pose_known(supervised):
    pose = RobotPose(0.0, 1.0, 2.0, math.radians(30))
    inside = tuple(float(v) for v in base_to_world(head_joint_in_base_m(), pose))  # the head's pivot
    result = supervised.set_mode("location", inside, pose=pose)
    assert not result.success and "cannot be looked at" in result.message
    assert supervised.controller.mode is ModeName.DISABLED
    assert supervised.set_mode("location", (3.0, 2.0, 1.2), pose=pose).success


def test_a_request_that_raises_is_answered_not_raised(supervised, monkeypatch):
    def broken(*_args):
        raise RuntimeError("broken table")

    monkeypatch.setattr(supervised.controller, "set_mode", broken)
    result = supervised.set_mode("social")
    assert not result.success and "broken table" in result.message
