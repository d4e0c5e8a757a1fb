"""The online gaze planner: C² retargeting, dead zone, oscillation guard, envelope, realignment."""

import math

import numpy as np
import pytest
from hypothesis import given, seed, settings
from hypothesis import strategies as st

from overt_attention.perception.geometry import wrap_angle_rad
from overt_attention.motion import GazeMotionPlanner, MotionConfig
from overt_attention.control.safety import PEPPER_HEAD_LIMITS, SafetyEnvelope
from overt_attention.sim.plants import BasePlant, HeadPlant
from overt_attention.types import BaseRotation, HeadPose, JointStateSample

DEG = math.pi / 180.0
TICK_S = 0.01  # the C² checks sample the commanded signal at 100 Hz


def _planner(**overrides) -> GazeMotionPlanner:
    planner = GazeMotionPlanner(MotionConfig(**overrides))
    planner.observe_joints(JointStateSample(0.0, -0.2, 0.0))
    return planner


# -- C² continuity -----------------------------------------------------------------------------
retarget_sequences = st.lists(
    st.tuples(
        st.integers(3, 60),  # ticks (10 ms) until the retarget
        st.floats(-0.5, 0.2),  # pitch: inside the envelope at every yaw, so no clamping bites
        st.floats(-115 * DEG, 115 * DEG),
    ),
    min_size=2,
    max_size=12,
)


def _retarget_jumps(sequence, **overrides):
    """Run a retarget sequence through planner and controller; return the worst (vel, acc) jumps, rad."""
    planner = _planner(**overrides)
    plant = HeadPlant()
    plant.step(0.0)
    tick = 0
    worst_vel, worst_acc, sent = 0.0, 0.0, 0
    for wait, pitch, yaw in sequence:
        tick += wait
        now = tick * TICK_S
        plant.step(now)
        before = plant.desired(now)  # what the joint controller commands just before the new goal
        planned = planner.state_at(now)
        trajectory = planner.retarget(HeadPose(pitch, yaw), now)
        if trajectory is None:
            continue
        sent += 1
        first = trajectory.points[0]
        assert first.time_from_start_s == 0.0 and trajectory.start_s == now
        # the new goal starts exactly from the planner's own state ...
        assert (first.pitch_rad, first.yaw_rad) == pytest.approx((planned.pitch_rad, planned.yaw_rad), abs=1e-12)
        assert (first.pitch_vel_rad_s, first.yaw_vel_rad_s) == pytest.approx(
            (planned.pitch_vel_rad_s, planned.yaw_vel_rad_s), abs=1e-12)
        plant.set_trajectory(trajectory)
        after = plant.desired(now)
        # ... and from what the controller was commanding (interpolating the previous points)
        assert np.max(np.abs(after[0] - before[0])) < 1e-4
        worst_vel = max(worst_vel, float(np.max(np.abs(after[1] - before[1]))))
        worst_acc = max(worst_acc, float(np.max(np.abs(after[2] - before[2]))))
    assert sent >= 1
    return worst_vel, worst_acc


@seed(11)
@settings(max_examples=50, deadline=None, derandomize=True)
@given(sequence=retarget_sequences, realign=st.booleans())
def test_commanded_motion_is_c2_across_random_retargets(sequence, realign):
    # With realignment on, goals beyond 50 deg turn the base (smooth velocity profile) while the
    # head counter-rotates; the head's commanded velocity and acceleration never jump.
    worst_vel, worst_acc = _retarget_jumps(sequence, base_interface="velocity", realignment_enabled=realign)
    assert math.degrees(worst_vel) < 1.0
    assert math.degrees(worst_acc) < 20.0


@seed(13)
@settings(max_examples=25, deadline=None, derandomize=True)
@given(sequence=retarget_sequences)
def test_moveto_turns_step_the_head_acceleration_by_at_most_max_acc_theta(sequence):
    # The robot's own moveTo profile is a trapezoid: to keep the gaze still, the head mirrors its
    # acceleration steps (documented limitation of the displacement interface).
    worst_vel, worst_acc = _retarget_jumps(sequence, base_interface="moveto")
    assert math.degrees(worst_vel) < 1.0
    assert worst_acc <= 0.75 + math.radians(20.0)


def test_reversal_mid_move_keeps_velocity_and_acceleration():
    planner = _planner(realignment_enabled=False)
    first = planner.retarget(HeadPose(-0.2, 30 * DEG), 0.0)
    assert first is not None
    state = planner.state_at(0.2)
    assert math.degrees(state.yaw_vel_rad_s) > 50.0  # really moving
    second = planner.retarget(HeadPose(-0.2, -10 * DEG), 0.2)
    p = second.points[0]
    assert p.yaw_vel_rad_s == pytest.approx(state.yaw_vel_rad_s, abs=1e-12)
    assert p.yaw_acc_rad_s2 == pytest.approx(state.yaw_acc_rad_s2, abs=1e-12)
    last = second.points[-1]
    assert (last.yaw_rad, last.yaw_vel_rad_s) == pytest.approx((-10 * DEG, 0.0), abs=1e-9)


# -- the envelope ------------------------------------------------------------------------------
@seed(12)
@settings(max_examples=80, deadline=None, derandomize=True)
@given(
    goals=st.lists(
        st.tuples(st.integers(1, 80), st.floats(-1.2, 1.2), st.floats(-3.1, 3.1)), min_size=1, max_size=10),
    interface=st.sampled_from(["velocity", "moveto"]),
)
def test_every_trajectory_passes_the_safety_envelope(goals, interface):
    planner = _planner(base_interface=interface)
    envelope = SafetyEnvelope()
    tick, produced = 0, 0
    for wait, pitch, yaw in goals:
        tick += wait
        trajectory = planner.retarget(HeadPose(pitch, yaw), tick * TICK_S)
        if trajectory is not None:
            produced += 1
            assert envelope.violations(trajectory) == []
    assert produced >= 1


# -- dead zone ---------------------------------------------------------------------------------
def test_dead_zone_compares_with_where_the_head_is_going():
    planner = _planner()
    assert planner.retarget(HeadPose(-0.2, 30 * DEG), 0.0) is not None
    # Mid-move the head is near 5 deg, but it is going to 30: 31.5 deg is inside the 2 deg zone.
    assert planner.retarget(HeadPose(-0.2, 31.5 * DEG), 0.1) is None
    assert "dead zone" in planner.last_reason
    assert planner.retarget(HeadPose(-0.2 + 1.9 * DEG, 30 * DEG), 0.2) is None
    moved = planner.retarget(HeadPose(-0.2, 32.5 * DEG), 0.3)
    assert moved is not None and moved.final.yaw_rad == pytest.approx(32.5 * DEG)


def test_dead_zone_from_rest_uses_the_measurement():
    planner = GazeMotionPlanner(MotionConfig(dead_zone_deg=3.0))
    planner.observe_joints(JointStateSample(0.0, -0.2, 10 * DEG))
    assert planner.retarget(HeadPose(-0.2, 12.9 * DEG), 0.1) is None
    assert planner.retarget(HeadPose(-0.2, 13.1 * DEG), 0.1) is not None


def test_no_goal_without_a_known_head_state():
    planner = GazeMotionPlanner()
    assert planner.retarget(HeadPose(-0.2, 0.3), 0.0) is None
    assert "unknown" in planner.last_reason


# -- oscillation guard -------------------------------------------------------------------------
def _alternate(planner, count, period_s=0.25, amplitude_deg=10.0, t0=0.0):
    """Alternate goals +/- amplitude; return the planned yaw goal (deg) after each, None when nothing sent."""
    ends = []
    for k in range(count):
        goal = amplitude_deg if k % 2 == 0 else -amplitude_deg
        trajectory = planner.retarget(HeadPose(-0.2, goal * DEG), t0 + k * period_s)
        ends.append(None if trajectory is None else round(math.degrees(trajectory.final.yaw_rad), 6))
    return ends


def test_oscillation_guard_damps_then_holds():
    guarded = _alternate(_planner(), 8)
    # Two reversals are allowed; the third is halved, the fourth quartered, ... then held.
    assert guarded[:3] == [10.0, -10.0, 10.0]
    assert guarded[3] == pytest.approx(0.0)  # halfway from +10 to -10
    assert guarded[4] == pytest.approx(2.5)  # a quarter of the way from 0 to +10
    assert guarded[5:] == [None, None, None]  # the shortened steps fall inside the dead zone
    unguarded = _alternate(_planner(oscillation_max_reversals=100), 8)
    assert unguarded == [10.0, -10.0] * 4


def test_oscillation_guard_forgets_after_the_window():
    planner = _planner()
    _alternate(planner, 6)
    # 2 s later (the window) the old reversals no longer count: a full move again.
    trajectory = planner.retarget(HeadPose(-0.2, -20 * DEG), 1.25 + 2.1)
    assert trajectory is not None and trajectory.final.yaw_rad == pytest.approx(-20 * DEG)


def test_tracking_jitter_does_not_make_the_guard_damp_a_real_shift():
    planner = _planner(dead_zone_deg=1.0)
    now = 0.0
    for i in range(8):  # following a person: retargets jittering +-1.5 deg around 20 deg
        now += 0.07
        planner.retarget(HeadPose(-0.2, (20.0 + (1.5 if i % 2 else -1.5)) * DEG), now)
    now += 0.07
    trajectory = planner.retarget(HeadPose(-0.2, -25.0 * DEG), now)  # a new person speaks: a full shift
    assert trajectory is not None and trajectory.final.yaw_rad == pytest.approx(-25.0 * DEG)
    assert "oscillation" not in planner.last_reason


# -- cancel, measurement, time -----------------------------------------------------------------
def test_after_cancel_the_next_move_starts_from_the_measurement():
    planner = _planner()
    planner.retarget(HeadPose(-0.2, 40 * DEG), 0.0)
    planner.cancel(0.2)
    held = planner.state_at(0.3)
    assert held.yaw_vel_rad_s == 0.0
    planner.observe_joints(JointStateSample(0.25, -0.15, 12 * DEG, 0.0, 0.0))
    trajectory = planner.retarget(HeadPose(-0.2, -30 * DEG), 0.3)
    first = trajectory.points[0]
    assert (first.pitch_rad, first.yaw_rad, first.yaw_vel_rad_s) == pytest.approx((-0.15, 12 * DEG, 0.0))


def test_resync_when_the_head_did_not_follow():
    planner = _planner()
    planner.retarget(HeadPose(-0.2, 30 * DEG), 0.0)
    planner.observe_joints(JointStateSample(2.0, -0.2, 10 * DEG))  # stalled far from 30 deg
    trajectory = planner.retarget(HeadPose(-0.2, 31 * DEG), 2.0)  # in the dead zone of the plan ...
    assert trajectory is not None  # ... but the head is elsewhere, so it moves from the measurement
    assert trajectory.points[0].yaw_rad == pytest.approx(10 * DEG)


def test_time_going_backwards_resets_the_plan():
    planner = _planner()
    planner.retarget(HeadPose(-0.2, 30 * DEG), 10.0)
    planner.retarget(HeadPose(-0.2, 0.0), 1.0)  # a simulator restart
    assert planner.planned_end_s() is None  # forgotten; no measurement on the new clock either
    assert "unknown" in planner.last_reason


# -- realignment -------------------------------------------------------------------------------
def _run_realignment(interface, *, target_world_deg, second_target=None, duration_s=9.0, tick_s=0.1):
    """Closed loop at 10 Hz: a mode aims at a world bearing using the plants' measured state."""
    config = MotionConfig(base_interface=interface, base_command_lookahead_s=tick_s)
    planner = GazeMotionPlanner(config)
    head, base = HeadPlant(initial=HeadPose(-0.2, 0.0)), BasePlant()
    log = []
    turn, turn_log = None, []
    t = 0.0
    head.step(0.0), base.step(0.0)
    while t <= duration_s + 1e-9:
        joints, pose = head.step(t), base.step(t)
        planner.observe_joints(joints)
        target = target_world_deg
        if second_target is not None and t >= second_target[0]:
            target = second_target[1]
        goal_yaw = wrap_angle_rad(target * DEG - pose.theta_rad)
        trajectory = planner.retarget(HeadPose(-0.2, goal_yaw), t)
        if trajectory is not None:
            head.set_trajectory(trajectory)
        command = planner.base_command(t)
        if command is not None:
            base.command(command, t)
        if planner.base_plan is not None and planner.base_plan is not turn:
            turn = planner.base_plan
            turn_log.append((turn, base.heading_unwrapped_rad))
        log.append((t, joints.yaw_rad, base.heading_unwrapped_rad, planner.state_at(t).yaw_rad))
        t = round(t + tick_s, 9)
    # fine samples of the plants after the loop are not needed: the log is at the control rate
    return planner, base, np.array(log), turn_log


@pytest.mark.parametrize("interface", ["moveto", "velocity"])
def test_realignment_keeps_the_gaze_on_a_target_at_100_degrees(interface):
    planner, base, log, turns = _run_realignment(interface, target_world_deg=100.0)
    t, head_yaw, heading, planned_head = log.T
    gaze = np.degrees(head_yaw + heading)
    reached = np.argmax(np.abs(gaze - 100.0) <= 5.0)
    assert np.abs(gaze[reached] - 100.0) <= 5.0
    assert np.max(np.abs(gaze[reached:] - 100.0)) <= 5.0, "measured gaze left the target"
    # planned gaze: head plan + the turn's planned heading profile (relative to its start)
    (turn, heading0), = turns
    planned_gaze = np.degrees(planned_head + np.array([turn.heading_at(x)[0] for x in t]) + heading0)
    first = np.argmax(np.abs(planned_gaze - 100.0) <= 5.0)
    assert np.max(np.abs(planned_gaze[first:] - 100.0)) <= 5.0
    assert abs(math.degrees(head_yaw[-1])) <= 15.0, "the head did not come back near the centre"
    assert abs(math.degrees(heading[-1]) - 100.0) <= 5.0
    assert len(planner.turn_starts_s) == 1
    # the base stayed inside MaxVelTheta / MaxAccTheta
    rates = np.gradient(heading, t)
    assert np.max(np.abs(rates)) <= 1.0 + 1e-3


@pytest.mark.parametrize("interface", ["moveto", "velocity"])
def test_at_most_one_base_turn_per_cooldown(interface):
    # The target jumps 220 deg round as soon as the first turn is under way.
    planner, base, log, turns = _run_realignment(
        interface, target_world_deg=100.0, second_target=(1.0, -120.0), duration_s=16.0)
    starts = planner.turn_starts_s
    assert len(starts) == 2
    first_turn = turns[0][0]
    assert starts[1] >= first_turn.end_s + planner.config.realignment_cooldown_s - 1e-9
    t, head_yaw, heading, _ = log.T
    gaze = np.degrees(head_yaw + heading)
    assert abs(wrap_angle_rad(math.radians(gaze[-1] + 120.0))) <= math.radians(5.0)


def test_base_commands_per_interface():
    moveto = _planner(base_interface="moveto")
    moveto.retarget(HeadPose(-0.2, 80 * DEG), 0.0)
    assert moveto.base_command(0.0) == BaseRotation(angle_rad=pytest.approx(80 * DEG))
    assert moveto.base_command(0.1) is None

    velocity = _planner(base_interface="velocity")
    velocity.retarget(HeadPose(-0.2, 80 * DEG), 0.0)
    end = velocity.base_plan.end_s
    rates = [velocity.base_command(k * 0.1).angular_vel_rad_s for k in range(int(end / 0.1))]
    assert all(0.0 <= r <= 1.0 for r in rates) and max(rates) > 0.5
    assert velocity.base_command(end + 0.05) == BaseRotation(stop=True)
    assert velocity.base_command(end + 0.15) is None

    cancelled = _planner(base_interface="velocity")
    cancelled.retarget(HeadPose(-0.2, 80 * DEG), 0.0)
    cancelled.base_command(0.5)
    cancelled.cancel(1.0)
    assert cancelled.base_command(1.0) == BaseRotation(stop=True)
    assert cancelled.base_command(1.1) is None


def test_no_turn_below_the_threshold_or_when_disabled():
    below = _planner()
    below.retarget(HeadPose(-0.2, 45 * DEG), 0.0)
    assert below.base_plan is None and below.base_command(0.0) is None
    disabled = _planner(realignment_enabled=False)
    disabled.retarget(HeadPose(-0.2, 100 * DEG), 0.0)
    assert disabled.base_plan is None
    assert disabled.state_at(5.0).yaw_rad == pytest.approx(100 * DEG)


def test_the_base_state_runs_planned_sent_stop_owed_idle():
    from overt_attention.motion import BaseState

    planner = GazeMotionPlanner(MotionConfig(base_interface="velocity"))
    planner.observe_joints(JointStateSample(0.0, -0.2, 0.0))
    assert planner.base_state is BaseState.IDLE
    planner.retarget(HeadPose(-0.2, 100 * DEG), 0.0)  # beyond the threshold: a turn
    assert planner.base_state is BaseState.PLANNED
    assert planner.base_command(0.0).angular_vel_rad_s is not None
    assert planner.base_state is BaseState.SENT
    planner.cancel(0.5)
    assert planner.base_state is BaseState.STOP_OWED
    assert planner.base_command(0.52).stop
    assert planner.base_state is BaseState.IDLE and planner.base_command(0.54) is None


def test_the_head_source_runs_measured_planned_held_and_back():
    from overt_attention.motion import HeadSource

    planner = GazeMotionPlanner(MotionConfig())
    planner.observe_joints(JointStateSample(0.0, -0.2, 0.0, 0.0, 0.3))
    assert planner.head_source is HeadSource.MEASURED
    assert planner.state_at(0.0).yaw_vel_rad_s == pytest.approx(0.3)  # the measured velocity counts
    assert planner.retarget(HeadPose(-0.2, 30 * DEG), 0.0) is not None
    assert planner.head_source is HeadSource.PLANNED
    planner.cancel(0.1)
    assert planner.head_source is HeadSource.HELD
    assert planner.state_at(0.1).yaw_vel_rad_s == 0.0  # a measurement from before the cancel: at rest
    planner.resync_head(0.2)
    assert planner.head_source is HeadSource.MEASURED


def _scheduled(yaw_deg: float, *, turn_deg: float = 90.0, stabilise: bool = True):
    from overt_attention.types import GazeRequest

    planner = GazeMotionPlanner(MotionConfig())
    planner.observe_joints(JointStateSample(0.0, -0.2, 0.0))
    request = GazeRequest(HeadPose(-0.2, yaw_deg * DEG), scheduled=True, base_turn_rad=turn_deg * DEG,
                          stabilise=stabilise)
    return planner, planner.schedule(request, 0.0)


def test_a_scheduled_shift_during_a_turn_arrives_early_when_the_head_can_counter_rotate():
    planner, head = _scheduled(-40.0)
    turn = planner.base_plan
    assert turn is not None and turn.angle_rad == pytest.approx(90 * DEG)
    assert planner.arrival_s < turn.end_s - 0.5  # the gaze rests in the world before the turn ends
    assert head.final.yaw_rad == pytest.approx(-40 * DEG, abs=1e-6)  # relative to the base after the turn
    # While the base turns the gaze (heading + head yaw) stays at the goal's world direction.
    for point in head.points:
        t = head.start_s + point.time_from_start_s
        if planner.arrival_s + 0.02 < t < turn.end_s:
            heading = float(turn.heading_at(t)[0])
            assert math.degrees(heading + point.yaw_rad) == pytest.approx(50.0, abs=0.5)


@pytest.mark.parametrize("yaw_deg, stabilise", [(-40.0, False), (90.0, True)])
def test_a_scheduled_shift_moves_with_the_base_when_told_or_when_it_would_leave_the_range(yaw_deg, stabilise):
    # +90 deg after a +90 deg turn: counter-rotating, the gaze would reach 180 deg long before the base
    # has turned 60 deg, which needs a head yaw beyond its range.
    planner, head = _scheduled(yaw_deg, stabilise=stabilise)
    turn = planner.base_plan
    assert planner.arrival_s == pytest.approx(turn.end_s)
    assert all(abs(p.yaw_rad) <= PEPPER_HEAD_LIMITS.yaw_max_rad + 1e-9 for p in head.points)
    assert head.final.yaw_rad == pytest.approx(yaw_deg * DEG, abs=1e-6)


def test_a_scheduled_shift_has_no_dead_zone_and_no_oscillation_guard():
    from overt_attention.types import GazeRequest

    planner = GazeMotionPlanner(MotionConfig())
    planner.observe_joints(JointStateSample(0.0, -0.2, 0.0))
    finals = []
    for k, yaw in enumerate((-40, 0, 40, 0, -40, 0, 40, 0, 0.5)):  # reversals, then a 0.5 deg step
        head = planner.schedule(GazeRequest(HeadPose(-0.2, yaw * DEG), scheduled=True), k * 0.8)
        finals.append(round(math.degrees(head.final.yaw_rad), 6))
    assert finals == [-40, 0, 40, 0, -40, 0, 40, 0, 0.5]
    assert planner.base_plan is None  # no turn was asked for, none is made
