"""Head goals reduced to the points a quintic-interpolating controller needs (``motion.goal_points``)."""

import math

import numpy as np
import pytest

from overt_attention.motion import GazeMotionPlanner, MinJerkTrajectory, MotionConfig, sample_head_trajectory
from overt_attention.motion import evaluate_quintic, goal_points, quintic_coefficients
from overt_attention.motion.duration import KNOT_POSITION_TOLERANCE_RAD, KNOT_VELOCITY_TOLERANCE_RAD_S
from overt_attention.control.safety import PEPPER_HEAD_LIMITS
from overt_attention.sim.plants import HeadPlant
from overt_attention.types import HeadPose, HeadTrajectory, JointStateSample

DEG = math.pi / 180.0


def interpolated(knots, times):
    """(positions, velocities) at ``times`` of the quintics joining consecutive ``knots`` (what a
    ``JointTrajectoryController`` computes)."""
    knot_times = [p.time_from_start_s for p in knots]
    positions, velocities = [], []
    for t in times:
        k = min(max(int(np.searchsorted(knot_times, t, side="right")) - 1, 0), len(knots) - 2)
        a, b = knots[k], knots[k + 1]
        duration = b.time_from_start_s - a.time_from_start_s
        c = quintic_coefficients(a.position, a.velocity, a.acceleration, b.position, b.velocity, b.acceleration,
                                 duration)
        q, qd, _ = evaluate_quintic(c, duration, np.array([(t - a.time_from_start_s) / duration]))
        positions.append(q[0])
        velocities.append(qd[0])
    return np.array(positions), np.array(velocities)


def assert_reproduced(trajectory: HeadTrajectory) -> None:
    """One quintic (two knots): every point exactly; subsampled knots: within the tolerances."""
    points = trajectory.points
    knots = goal_points(trajectory)
    assert knots[0] == points[0] and knots[-1] == points[-1]
    assert set(knots) <= set(points)  # the trajectory's own points, unchanged
    times = [p.time_from_start_s for p in points]
    q, qd = interpolated(knots, times)
    exact = len(knots) == 2
    assert np.max(np.abs(q - np.array([p.position for p in points]))) < (1e-9 if exact else KNOT_POSITION_TOLERANCE_RAD)
    assert np.max(np.abs(qd - np.array([p.velocity for p in points]))) < (1e-7 if exact else KNOT_VELOCITY_TOLERANCE_RAD_S)


def random_goals(rng, count):
    """Mostly within the head's reach, some beyond the realignment threshold or behind the robot."""
    for _ in range(count):
        far = rng.uniform() < 0.15
        yield HeadPose(rng.uniform(-0.7, 0.5), rng.uniform(-2.5, 2.5) if far else rng.uniform(-0.8, 0.8))


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_planned_goals_are_reproduced_from_their_knots(seed):
    """Retargets from moving starts, realignments with base turns, goals at the envelope's edge."""
    rng = np.random.default_rng(seed)
    planner = GazeMotionPlanner(MotionConfig(realignment_cooldown_s=0.0))
    planner.observe_joints(JointStateSample(0.0, -0.2, 0.0))
    now_s, counts = 0.0, {"two": 0, "some": 0, "all": 0}
    for goal in random_goals(rng, 120):
        now_s += float(rng.uniform(0.02, 0.6))
        head = planner.retarget(goal, now_s)
        if head is None:
            continue
        assert_reproduced(head)
        kept = len(goal_points(head))
        counts["two" if kept == 2 else "all" if kept == len(head.points) else "some"] += 1
    assert counts["two"] > 20 and counts["some"] > 3, counts  # both kinds were exercised


@pytest.mark.parametrize("profile", ["smooth", "trapezoid"])
def test_a_shift_without_base_turn_is_two_points_and_one_with_a_turn_a_few(profile):
    planner = GazeMotionPlanner(MotionConfig(base_velocity_profile=profile))
    planner.observe_joints(JointStateSample(0.0, -0.2, 0.0))
    shift = planner.retarget(HeadPose(-0.1, 20 * DEG), 0.0)
    assert len(shift.points) > 10 and len(goal_points(shift)) == 2
    turn = planner.retarget(HeadPose(-0.1, 150 * DEG), 0.1)  # behind the robot: the base turns
    assert planner.base_active(0.2)
    # The head counter-rotates along the turn's profile: no one quintic, a few follow it.
    assert 2 < len(goal_points(turn)) <= len(turn.points) // 5 + 2, (len(goal_points(turn)), len(turn.points))
    assert_reproduced(turn)


def test_a_clamped_or_held_stretch_is_not_one_quintic_but_followed_within_the_tolerances():
    # Pitch far beyond the envelope: the sampled goal is clamped, so it is no longer one quintic.
    beyond = MinJerkTrajectory.plan([0.0, 0.0], [0, 0], [0, 0], [PEPPER_HEAD_LIMITS.pitch_max_rad + 0.3, 0.0], 0.5)
    clamped = sample_head_trajectory(beyond, start_s=0.0)
    assert 2 < len(goal_points(clamped)) < len(clamped.points)
    assert_reproduced(clamped)
    # Sampled past its end (the goal held) or from before its start: not one quintic either.
    shift = MinJerkTrajectory.plan([0.0, 0.0], [0, 0], [0, 0], [0.1, 0.3], 0.5, start_s=1.0)
    for held in (sample_head_trajectory(shift, start_s=1.0, end_s=2.0), sample_head_trajectory(shift, start_s=0.9)):
        assert len(goal_points(held)) > 2
        assert_reproduced(held)
    assert sample_head_trajectory(shift, start_s=1.0).quintic_knots == (0, 25)


def test_a_stretch_no_quintic_follows_keeps_every_point():
    """Points no few quintics pass within the tolerances (a zigzag): every one is kept."""
    from overt_attention.motion.duration import subsampled_knots

    times = np.linspace(0.0, 1.0, 51)
    q = np.stack([0.05 * (-1.0) ** np.arange(51), np.zeros(51)], axis=1)
    assert subsampled_knots(times, q, np.zeros_like(q), np.zeros_like(q)) == ()


def test_the_plant_follows_the_knots_as_it_follows_every_point():
    start = MinJerkTrajectory.plan([-0.2, 0.0], [0.0, 0.4], [0.0, -1.0], [-0.1, 0.5], 0.5, start_s=1.0)
    full = sample_head_trajectory(start, start_s=1.0)
    knots = HeadTrajectory(full.start_s, goal_points(full))
    assert len(knots.points) == 2
    plants = [HeadPlant(initial=HeadPose(-0.2, 0.0)) for _ in range(2)]
    for plant, goal in zip(plants, (full, knots)):
        plant.step(1.0)
        plant.set_trajectory(goal)
    for t in np.linspace(1.0, 1.7, 71):
        a, b = (plant.step(float(t)) for plant in plants)
        assert (a.pitch_rad, a.yaw_rad) == pytest.approx((b.pitch_rad, b.yaw_rad), abs=1e-9)


def test_the_plant_follows_a_turns_knots_as_it_follows_every_point():
    planner = GazeMotionPlanner(MotionConfig())
    planner.observe_joints(JointStateSample(1.0, -0.2, 0.0))
    full = planner.retarget(HeadPose(-0.1, 150 * DEG), 1.0)  # the base turns, the head counter-rotates
    knots = HeadTrajectory(full.start_s, goal_points(full))
    assert 2 < len(knots.points) < len(full.points) // 3
    plants = [HeadPlant(initial=HeadPose(-0.2, 0.0)) for _ in range(2)]
    for plant, goal in zip(plants, (full, knots)):
        plant.step(1.0)
        plant.set_trajectory(goal)
    worst = 0.0
    for t in np.linspace(1.0, 1.0 + full.duration_s + 0.2, 400):
        a, b = (plant.step(float(t)) for plant in plants)
        worst = max(worst, abs(a.pitch_rad - b.pitch_rad), abs(a.yaw_rad - b.yaw_rad))
    # Between the 50 Hz points the full goal's own quintics differ from the turn's profile too.
    assert worst < 2 * KNOT_POSITION_TOLERANCE_RAD, math.degrees(worst)
