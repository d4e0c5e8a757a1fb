"""What the modes report for the events: social's winner and runner-up with their map scores, the
target lost, and scanning's winner, runner-up and maps, tick by tick with a fake clock."""

import math

import numpy as np

from overt_attention.explanation.events import EventKind, EventTracker, TickRecord
from overt_attention.attention.social_saliency import proximity_weight

from test_social import Driver, x_for_yaw
from overt_attention.types import Action, Face


def unmoved(decision) -> Action:
    """The mode's decision as the tracker sees a tick's action with no motion (the driver has no motion layer)."""
    return Action(decision.status, decision.gaze, cancel_head=decision.cancel_head, reason=decision.reason)


def test_social_reports_the_winner_and_runner_up_with_their_scores_then_the_loss():
    driver = Driver(lostTargetTimeout="0.5", minFixationTime="5.0")
    driver.faces = (Face("1", x_for_yaw(10.0), 120, 1.0, 30, 30), Face("2", x_for_yaw(-12.0), 120, 2.5, 20, 20))
    tracker = EventTracker()
    events = []
    for _ in range(40):
        decision = driver.tick()
        events += tracker.observe(TickRecord(driver.now_s, driver.mode.name, decision.status, unmoved(decision),
                                             choice=driver.mode.target_choice))
    changed = [e for e in events if e.kind is EventKind.TARGET_CHANGED]
    assert len(changed) == 1
    first = changed[0]
    # the nearer face wins with its proximity weight; the farther one is the runner-up
    assert (first.target_id, first.runner_up_id) == ("face 1", "face 2")
    assert math.isclose(first.score, proximity_weight(1.0), rel_tol=1e-6)
    assert math.isclose(first.runner_up_score, proximity_weight(2.5), rel_tol=1e-6)
    assert first.direction_world is not None and first.direction_world[1] > 0.0  # to the left
    maps = driver.mode.debug_maps
    assert maps is not None and maps.saliency.max() == np.float32(proximity_weight(1.0))
    driver.faces = ()
    driver.frame = None
    for _ in range(60):
        decision = driver.tick()
        events += tracker.observe(TickRecord(driver.now_s, driver.mode.name, decision.status, unmoved(decision),
                                             choice=driver.mode.target_choice))
    lost = [e for e in events if e.kind is EventKind.TARGET_LOST]
    assert len(lost) == 1 and lost[0].target_id == "face 1"


def test_scanning_reports_each_shift_with_a_runner_up_and_shows_habituation_and_inhibition():
    from test_scanning import FIVE_PLUS, Rig

    from overt_attention.explanation.debug_images import render_attention

    rig = Rig(FIVE_PLUS)
    tracker = EventTracker()
    events = []
    for _ in range(int(6.0 * 15)):
        rig.step()
        decision = rig.decisions[-1]
        events += tracker.observe(TickRecord(rig.now_s, rig.mode.name, decision.status, decision,
                                             choice=rig.mode.target_choice))
    changed = [e for e in events if e.kind is EventKind.TARGET_CHANGED]
    shifts = rig.mode.shifts
    assert len(shifts) >= 4 and len(changed) == len(shifts)
    for event, shift in zip(changed, shifts):
        assert event.score == shift.salience
        assert event.runner_up_id and 0.0 < event.runner_up_score <= event.score + 1e-6
    # the runner-up lies outside the winner's memory patch
    choice = rig.mode.target_choice
    cosine = float(np.dot(choice.winner.direction_world, choice.runner_up.direction_world))
    assert math.degrees(math.acos(min(1.0, cosine))) >= rig.mode.memory.config.patch_radius_deg
    maps = rig.mode.debug_maps
    assert maps.saliency.shape == maps.attention.shape == maps.habituation.shape == maps.inhibited.shape
    assert maps.inhibited.any() or (maps.habituation > 0).any()  # places already attended are shown
    image = render_attention(maps.attention, habituation=maps.habituation, inhibited=maps.inhibited,
                             winner_px=maps.winner_px)
    assert image.shape[2] == 3 and image.dtype == np.uint8
