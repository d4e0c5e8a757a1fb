"""The event tracker: the right events in the right order, every head goal bracketed by a shift's start and end."""

import math

import numpy as np
import pytest

from overt_attention.explanation.events import (
    EventKind, EventTracker, ScoredTarget, TargetChoice, TickRecord, gaze_direction_world,
)
from overt_attention.types import (
    Action, BaseRotation, HeadPose, HeadTrajectory, ModeName, ModeStatus, TrajectoryPoint,
)


def _goal(start_s, duration_s, yaw_rad=0.3):
    return HeadTrajectory(start_s, (TrajectoryPoint(0.0, -0.2, 0.0), TrajectoryPoint(duration_s, -0.2, yaw_rad)))


def _kinds(events):
    return [e.kind for e in events]


def test_mode_target_shift_and_base_in_order():
    tracker = EventTracker()
    alice = ScoredTarget("alice", 0.9, (1.0, 0.0, 0.0))
    bob = ScoredTarget("bob", 0.4, (0.0, 1.0, 0.0))
    ticks = [
        TickRecord(0.0, ModeName.SOCIAL, ModeStatus.DEFAULT, Action(ModeStatus.DEFAULT)),
        TickRecord(0.1, ModeName.SOCIAL, ModeStatus.DEFAULT, Action(ModeStatus.DEFAULT, head=_goal(0.1, 0.5)),
                   choice=TargetChoice(alice, bob, "nearest face")),
        TickRecord(0.7, ModeName.SOCIAL, ModeStatus.DEFAULT, Action(ModeStatus.DEFAULT)),
        TickRecord(0.8, ModeName.SOCIAL, ModeStatus.DEFAULT,
                   Action(ModeStatus.DEFAULT, head=_goal(0.8, 1.0), base=BaseRotation(angle_rad=1.2)),
                   base_turning=True, choice=TargetChoice(bob, alice, "voice")),
        TickRecord(1.0, ModeName.SOCIAL, ModeStatus.DEFAULT, Action(ModeStatus.DEFAULT), base_turning=True),
        TickRecord(1.2, ModeName.SOCIAL, ModeStatus.DEFAULT, Action(ModeStatus.DEFAULT, head=_goal(1.2, 1.0)),
                   base_turning=False),
        TickRecord(1.3, ModeName.SOCIAL, ModeStatus.DEFAULT, Action(ModeStatus.DEFAULT, cancel_head=True),
                   choice=TargetChoice(None, None, "bob left")),
    ]
    events = [e for tick in ticks for e in tracker.observe(tick)]
    assert _kinds(events) == [
        EventKind.MODE_CHANGED,
        EventKind.TARGET_CHANGED, EventKind.SHIFT_STARTED,
        EventKind.SHIFT_DONE,
        EventKind.TARGET_CHANGED, EventKind.SHIFT_STARTED, EventKind.BASE_TURN_STARTED,
        EventKind.SHIFT_DONE, EventKind.SHIFT_STARTED, EventKind.BASE_TURN_DONE,
        EventKind.TARGET_LOST, EventKind.SHIFT_DONE,
    ]
    changed = events[1]
    assert (changed.target_id, changed.score, changed.runner_up_id, changed.runner_up_score) == ("alice", 0.9, "bob", 0.4)
    assert events[3].reason == "reached" and events[3].stamp_s == 0.7
    assert events[7].reason == "replaced by a new goal"
    assert events[-1].reason == "cancelled" and events[-2].target_id == "bob"
    assert "by 68.8 deg" in events[6].reason


def test_seeking_result_once_per_outcome_and_inputs_stale_and_back():
    tracker = EventTracker(stale_after_s={"faces": 0.5, "joints": 0.2})
    seq = [
        (0.0, ModeStatus.WORKING, {"faces": 0.1, "joints": None}),
        (0.1, ModeStatus.WORKING, {"faces": 0.6, "joints": 0.05}),
        (0.2, ModeStatus.SUCCESS, {"faces": 0.7, "joints": 0.3}),
        (0.3, ModeStatus.SUCCESS, {"faces": 0.05, "joints": 0.01}),
    ]
    events = [e for now, status, ages in seq
              for e in tracker.observe(TickRecord(now, ModeName.SEEKING, status, Action(status), input_ages_s=ages))]
    assert [(e.kind, e.stamp_s) for e in events] == [
        (EventKind.MODE_CHANGED, 0.0),
        (EventKind.INPUT_STALE, 0.1),
        (EventKind.INPUT_STALE, 0.2),
        (EventKind.SEEKING_RESULT, 0.2),
        (EventKind.INPUT_BACK, 0.3),
        (EventKind.INPUT_BACK, 0.3),
    ]
    assert events[1].reason.startswith("faces") and events[2].reason.startswith("joints")
    assert events[3].reason.startswith("success")


@pytest.mark.parametrize("seed", range(20))
def test_every_head_goal_is_bracketed_by_shift_started_and_done(seed):
    rng = np.random.default_rng(seed)
    tracker = EventTracker()
    events, goals = [], 0
    now = 0.0
    for _ in range(200):
        now += float(rng.uniform(0.01, 0.2))
        roll = rng.random()
        head = _goal(now, float(rng.uniform(0.05, 1.0))) if roll < 0.3 else None
        goals += head is not None
        decision = Action(ModeStatus.WORKING, head=head, cancel_head=head is None and roll > 0.95)
        mode = ModeName.SCANNING if rng.random() < 0.9 else ModeName.SOCIAL
        events += tracker.observe(TickRecord(now, mode, ModeStatus.WORKING, decision, base_turning=bool(rng.random() < 0.2)))
    events += tracker.close(now + 1.0, ModeName.SCANNING)
    shifts = [e.kind for e in events if e.kind in (EventKind.SHIFT_STARTED, EventKind.SHIFT_DONE)]
    assert shifts.count(EventKind.SHIFT_STARTED) == goals
    assert shifts == [EventKind.SHIFT_STARTED, EventKind.SHIFT_DONE] * goals
    turns = [e.kind for e in events if e.kind in (EventKind.BASE_TURN_STARTED, EventKind.BASE_TURN_DONE)]
    assert turns == [EventKind.BASE_TURN_STARTED, EventKind.BASE_TURN_DONE] * (len(turns) // 2)
    stamps = [e.stamp_s for e in events]
    assert stamps == sorted(stamps)


def test_gaze_direction_world_follows_head_and_heading():
    ahead = gaze_direction_world(HeadPose(0.0, 0.0), 0.0)
    assert ahead == pytest.approx((1.0, 0.0, 0.0))
    left = gaze_direction_world(HeadPose(0.0, math.radians(30.0)), math.radians(60.0))
    assert left == pytest.approx((0.0, 1.0, 0.0), abs=1e-12)
    down = gaze_direction_world(HeadPose(math.radians(20.0), 0.0), math.pi)
    assert down[2] == pytest.approx(-math.sin(math.radians(20.0)))
    assert down[0] == pytest.approx(-math.cos(math.radians(20.0)))
    assert np.linalg.norm(down) == pytest.approx(1.0)


def test_describe_is_one_readable_line():
    tracker = EventTracker()
    tracker.observe(TickRecord(0.0, ModeName.SOCIAL, ModeStatus.DEFAULT, Action(ModeStatus.DEFAULT)))
    [event] = tracker.observe(TickRecord(0.1, ModeName.SOCIAL, ModeStatus.DEFAULT, Action(ModeStatus.DEFAULT),
                                         choice=TargetChoice(ScoredTarget("face:3", 0.75), ScoredTarget("voice", 0.5), "saliency")))
    line = event.describe()
    assert "\n" not in line
    assert line == "0.100 target_changed [social] target=face:3 score=0.750 runner_up=voice(0.500) - saliency"
