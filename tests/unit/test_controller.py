"""The controller and the disabled and location modes, tick by tick with a fake clock.

Closed-loop tests drive the simulated head and base plants with what the controller decides and
feed their joint states and pose back, as the ROS node does with the robot.
"""

import dataclasses
import logging
import math

import numpy as np
import pytest

from overt_attention.settings.config import DEFAULT_CONFIG_PATH, load_config
from overt_attention.control.controller import MODE_TABLE, AttentionController, validate_mode_table
from overt_attention.perception.geometry import CAMERAS, axis_miss_angle_rad, point_to_head_angles, world_to_base
from overt_attention.modes.base import CENTRE_POSE, Mode
from overt_attention.modes.location import LocationState
from overt_attention.sim.plants import BasePlant, HeadPlant, apply_action
from overt_attention.types import (
    Action,
    Decision,
    GazeRequest,
    HeadPose,
    JointStateSample,
    ModeName,
    ModeStatus,
    Percepts,
    RobotPose,
)

CONFIG = load_config(DEFAULT_CONFIG_PATH)
JOINTS = JointStateSample(0.0, 0.1, 0.3)
ORIGIN = RobotPose(0.0, 0.0, 0.0, 0.0)
DT_S = 0.02
FRONT = CAMERAS["FrontCamera"]


def make(mode_table=None, **overrides):
    config = load_config(DEFAULT_CONFIG_PATH, {k: str(v) for k, v in overrides.items()}) if overrides else CONFIG
    return AttentionController(config, mode_table=mode_table)


class Loop:
    """The controller closed over a head plant and a base plant, stepped at 50 Hz."""

    def __init__(self, controller, pose=ORIGIN, head=HeadPose(0.1, 0.3), start_s=0.0):
        self.controller = controller
        self.head = HeadPlant(initial=head)
        self.base = BasePlant(pose=RobotPose(start_s, pose.x_m, pose.y_m, pose.theta_rad))
        self.now_s = start_s
        self.head.step(start_s)
        self.base.step(start_s)
        self.decisions = []
        self.samples = []  # (t, joints, pose)

    def tick(self):
        t = self.now_s
        joints, pose = self.head.step(t), self.base.step(t)
        decision = self.controller.step(Percepts(joints=joints, pose=pose), t)
        apply_action(decision, self.head, self.base, t)
        self.decisions.append((t, decision))
        self.samples.append((t, joints, pose))
        self.now_s = t + DT_S
        return decision

    def run(self, duration_s):
        end = self.now_s + duration_s
        while self.now_s < end - 1e-9:
            self.tick()

    def camera_miss_deg(self, target):
        point = world_to_base(np.asarray(target, dtype=float), self.base.step(self.now_s))
        return math.degrees(axis_miss_angle_rad(self.head.pose, FRONT, point))

    def heads(self):
        return [d.head for _, d in self.decisions if d.head is not None]

    def base_turns(self):
        return [(t, c) for t, c in self.base.commands if not c.stop and c.angle_rad is not None] or \
               self._velocity_turns()

    def _velocity_turns(self):
        starts, moving = [], False
        for t, c in self.base.commands:
            if not c.stop and c.angular_vel_rad_s and not moving:
                starts.append((t, c))
            moving = not c.stop and bool(c.angular_vel_rad_s)
        return starts


# -- disabled --------------------------------------------------------------------------------------


def test_starts_disabled_and_centres_once():
    controller = make()
    percepts = Percepts(joints=JOINTS)
    first = controller.step(percepts, 0.0)            # expect: centring goal + base stop
    assert first.status is ModeStatus.IDLE
    assert first.head.final.pitch_rad == pytest.approx(CENTRE_POSE.pitch_rad)
    assert first.head.final.yaw_rad == pytest.approx(CENTRE_POSE.yaw_rad)
    assert first.base.stop
    # minimum jerk from the measured joints: starts there, at rest, 17.2 deg of yaw in 0.35 + 0.086 s
    assert (first.head.points[0].pitch_rad, first.head.points[0].yaw_rad) == pytest.approx((0.1, 0.3))
    assert first.head.duration_s == pytest.approx(0.35 + 0.005 * math.degrees(0.3), abs=1e-9)
    assert first.head.points[-1].yaw_vel_rad_s == pytest.approx(0.0, abs=1e-12)
    for tick in range(1, 50):                         # expect: nothing more, ever
        later = controller.step(percepts, tick * DT_S)
        assert later.head is None and later.base is None and not later.cancel_head
    assert controller.idle                            # the move ended at 0.44 s


def test_disabled_stays_still_in_closed_loop():
    loop = Loop(make())
    loop.run(3.0)
    assert len(loop.heads()) == 1
    assert loop.head.pose.yaw_rad == pytest.approx(0.0, abs=1e-6)
    assert loop.head.pose.pitch_rad == pytest.approx(-0.2, abs=1e-6)
    assert [c.stop for _, c in loop.base.commands] == [True]


def test_disabled_again_recentres():
    controller = make()
    controller.step(Percepts(joints=JOINTS), 0.0)
    assert controller.set_mode("disabled").success
    assert controller.status is ModeStatus.IDLE
    assert controller.step(Percepts(joints=JOINTS), 1.0).head is not None


def test_unknown_state_is_refused_and_mode_unchanged():
    controller = make()
    controller.step(Percepts(joints=JOINTS), 0.0)
    result = controller.set_mode("scan")
    assert not result.success
    assert result.message.startswith("unknown mode 'scan'; expected one of: disabled, location")
    assert controller.mode is ModeName.DISABLED


@pytest.mark.parametrize("bad", [(math.nan, 0, 0), (0, math.inf, 0), (0, 0, -math.inf)])
def test_non_finite_location_is_refused(bad):
    controller = make()
    assert not controller.set_mode("location", bad).success
    assert controller.mode is ModeName.DISABLED


def test_mode_table_is_validated():
    validate_mode_table(MODE_TABLE)
    with pytest.raises(ValueError, match="maps to DisabledMode"):
        validate_mode_table({ModeName.LOCATION: MODE_TABLE[ModeName.DISABLED], ModeName.DISABLED: MODE_TABLE[ModeName.DISABLED]})
    with pytest.raises(ValueError, match="needs 'disabled'"):
        validate_mode_table({ModeName.LOCATION: MODE_TABLE[ModeName.LOCATION]})


# -- location --------------------------------------------------------------------------------------


def run_location(controller, target, pose=ORIGIN, joints=JOINTS):
    assert controller.set_mode("location", target).success
    return controller.step(Percepts(joints=joints, pose=pose), 1.0)


@pytest.mark.parametrize(
    "target, pose",
    [((3, 0, 1.2), ORIGIN), ((3, 3, 1), ORIGIN), ((1, 1, 0.9), RobotPose(0, 0, 0, math.pi / 2)),
     ((2.0, 7.8, 0.82), RobotPose(0, 2.0, 6.6, math.pi / 2)), ((4, -1, 1.8), RobotPose(0, 1.0, -2.0, math.radians(20))),
     ((2, 0.5, 2.6), ORIGIN), ((2.5, -1.0, 0.3), RobotPose(0, 0.5, 0.2, -0.3))],
    ids=["front", "side", "rotated", "far-pose", "right", "high", "low"],
)
def test_location_in_reach_aims_the_camera_axis_at_the_point(target, pose):
    controller = make()
    decision = run_location(controller, target, pose)
    assert decision.base is None and decision.status is ModeStatus.DEFAULT
    final = decision.head.final
    point = world_to_base(np.array(target, dtype=float), pose)
    assert math.degrees(axis_miss_angle_rad(final, FRONT, point)) < 0.5
    # executed once per request: the next ticks send nothing
    for tick in range(40):
        later = controller.step(Percepts(joints=JOINTS, pose=pose), 1.02 + tick * DT_S)
        assert later.head is None and later.base is None
    assert controller.idle


def test_location_waits_for_the_pose_and_says_so():
    controller = make()
    assert controller.set_mode("location", (3, 3, 1)).success
    decision = controller.step(Percepts(joints=JOINTS), 1.0)
    assert decision.head is None and decision.cancel_head  # entering pre-empts the old goal
    assert controller.active_mode.waiting_for == ("RobotPose",)
    assert controller.active_mode.state is LocationState.WAIT_POSE
    assert controller.step(Percepts(joints=JOINTS, pose=ORIGIN), 1.1).head is not None
    assert controller.active_mode.waiting_for == ()
    assert controller.active_mode.state is LocationState.AIMING


def test_pitch_beyond_range_saturates_instead_of_zeroing():
    controller = make()
    decision = run_location(controller, (0.6, 0.0, 0.0))  # the floor right in front: too low
    low, high = controller.envelope.head.pitch_range_at_yaw(0.0)
    assert decision.head.final.pitch_rad == pytest.approx(high)
    assert decision.head.final.yaw_rad == pytest.approx(0.0)


@pytest.mark.parametrize("interface", ["moveto", "velocity"])
@pytest.mark.parametrize(
    "target, pose",
    [((-2, 1, 1), ORIGIN), ((-2, -1, 1), ORIGIN), ((0.5, 3, 1.0), ORIGIN), ((-1.5, 0.2, 2.2), ORIGIN),
     ((1.0, 4.0, 0.4), RobotPose(0, 2.0, 1.0, math.radians(-100)))],
    ids=["behind-left", "behind-right", "beyond-threshold", "behind-high", "behind-other-pose"],
)
def test_location_behind_or_beyond_threshold_turns_the_base_once(target, pose, interface):
    controller = make(baseInterface=interface)
    loop = Loop(controller, pose=pose)
    loop.tick()                                        # disabled: centre
    loop.run(1.0)
    assert controller.set_mode("location", target).success
    start_yaw = point_to_head_angles(world_to_base(np.asarray(target, float), loop.base.pose), FRONT).yaw_rad
    first = loop.tick()
    assert first.head is not None                      # the gaze moves at once, the base with it
    assert first.base is not None and not first.base.stop
    if interface == "moveto":
        assert first.base.angle_rad == pytest.approx(start_yaw, abs=1e-9)
    loop.run(7.0)
    turns = loop.base_turns()
    assert len(turns) == 1
    assert abs(math.degrees(loop.base.heading_unwrapped_rad - pose.theta_rad - start_yaw)) < 0.5
    assert loop.camera_miss_deg(target) < 0.5         # the camera axis ends on the point
    assert abs(math.degrees(loop.head.pose.yaw_rad)) < 2.0  # and the head near the centre
    speeds = [abs(c.angular_vel_rad_s) for _, c in loop.base.commands if c.angular_vel_rad_s is not None]
    assert max(speeds, default=0.0) <= 1.0 + 1e-9
    if interface == "velocity":
        assert loop.base.commands[-1][1].stop          # the stream ends with a stop
    assert not loop.base.is_moving() and controller.idle


def test_location_gaze_stays_on_the_point_while_the_base_turns():
    loop = Loop(make())
    loop.tick()
    loop.run(1.0)
    target = (-2.0, 1.0, 1.0)
    controller = loop.controller
    assert controller.set_mode("location", target).success
    loop.run(6.0)
    start = len(loop.samples) - int(6.0 / DT_S)
    misses = []
    for t, joints, pose in loop.samples[start:]:
        point = world_to_base(np.asarray(target, float), pose)
        misses.append(math.degrees(axis_miss_angle_rad(joints.pose, FRONT, point)))
    first_on = next(i for i, m in enumerate(misses) if m < 2.0)
    assert first_on * DT_S < 1.5                      # on the point (153 deg away) in 1.5 s ...
    assert max(misses[first_on:]) < 5.0               # ... and on it, within 5 deg, while the base turns


# -- pre-emption and pass-through ------------------------------------------------------------------


def test_mode_entry_pre_empts_a_base_turn_and_the_head_goal():
    controller = make(baseInterface="velocity")
    loop = Loop(controller)
    loop.tick()
    loop.run(1.0)
    assert controller.set_mode("location", (-2, 1, 1)).success
    loop.run(1.0)                                      # half way through the turn
    assert loop.base.is_moving()
    assert controller.set_mode("disabled").success
    decision = loop.tick()
    assert decision.base.stop                          # the stream is stopped at once ...
    assert decision.head is not None
    assert (decision.head.final.pitch_rad, decision.head.final.yaw_rad) == pytest.approx((-0.2, 0.0), abs=1e-9)
    loop.run(3.0)
    later = [d for _, d in loop.decisions[-int(3.0 / DT_S):]]
    assert all(d.base is None or d.base.stop for d in later)  # ... and no velocity command follows
    assert not loop.base.is_moving()


def test_mode_entry_with_nothing_to_move_cancels_the_running_goal():
    controller = make()
    loop = Loop(controller, head=HeadPose(-0.2, 0.0))
    loop.tick()
    assert controller.set_mode("location", (3, 0.6, 1.2)).success
    loop.tick()
    loop.run(0.1)                                      # the head is moving toward the point
    assert controller.set_mode("location", (3, 0.6, 1.2)).success
    decision = loop.tick()
    # the same point again: the new plan starts from where the head is, a smooth continuation
    assert decision.head is not None
    assert abs(decision.head.points[0].yaw_rad - loop.samples[-1][1].yaw_rad) < math.radians(2.0)


class GazeOnceMode(Mode):
    """A test-only mode that asks for one gaze target on its 60th tick and nothing else."""

    name = ModeName.SOCIAL

    def enter(self, now_s, request):
        self._tick = 0

    def step(self, seen, now_s):
        self._tick += 1
        if self._tick == 60:
            return Decision(ModeStatus.DEFAULT, gaze=GazeRequest(HeadPose(-0.2, 0.2)))
        return Decision(ModeStatus.DEFAULT)


def test_a_mode_decides_where_to_look_and_only_the_controller_moves():
    # A mode's decision has no place for a raw command; the controller's action carries the motion layer's.
    decision_fields = {f.name for f in dataclasses.fields(Decision)}
    assert decision_fields == {"status", "gaze", "cancel_head", "reason"}
    with pytest.raises(TypeError):
        Decision(ModeStatus.DEFAULT, head=None)  # type: ignore[call-arg]
    controller = make(mode_table={**MODE_TABLE, ModeName.SOCIAL: GazeOnceMode})
    loop = Loop(controller, head=HeadPose(-0.2, 0.0))
    loop.tick()
    loop.run(0.6)
    assert controller.set_mode("social").success
    first = loop.tick()
    switch_s = loop.decisions[-1][0]
    assert isinstance(first, Action) and first.head is None and first.cancel_head  # the switch pre-empts
    loop.run(2.0)                                      # 60th mode tick: the gaze request
    shift = next(d.head for t, d in loop.decisions if t > switch_s and d.head is not None)
    assert shift.points[0].yaw_rad == pytest.approx(0.0, abs=1e-3)  # from where the head is
    assert shift.final.yaw_rad == pytest.approx(0.2, abs=1e-9)


def test_time_going_backwards_restarts_the_mode():
    controller = make()
    run_location(controller, (3, 3, 1))
    assert controller.step(Percepts(joints=JOINTS, pose=ORIGIN), 2.0).head is None
    again = controller.step(Percepts(joints=JOINTS, pose=ORIGIN), 0.5)
    assert again.head is not None  # the location is executed again after the clock jumped back
    point = world_to_base(np.array([3.0, 3.0, 1.0]), ORIGIN)  # the same point, not the default (0, 0, 0)
    assert math.degrees(axis_miss_angle_rad(again.head.final, FRONT, point)) < 0.5


def test_motion_keys_reach_the_planner():
    controller = make(gazeBaseDuration=0.5, gazeDurationPerDegree=0.0, gazeDeadZone=4,
                      realignmentCooldown=7, realignmentThreshold=60, baseInterface="velocity")
    cfg = controller.planner.config
    assert (cfg.base_duration_s, cfg.duration_per_deg_s, cfg.dead_zone_deg) == (0.5, 0.0, 4.0)
    assert (cfg.realignment_cooldown_s, cfg.realignment_threshold_deg, cfg.base_interface) == (7.0, 60.0, "velocity")
    assert cfg.base_command_lookahead_s == pytest.approx(1.0 / CONFIG.control_rate_hz)
    first = controller.step(Percepts(joints=JOINTS), 0.0)
    assert first.head.duration_s == pytest.approx(0.5)


def test_verbose_logs_one_metrics_line_per_shift(caplog):
    controller = make(verboseMode="true")
    loop = Loop(controller)
    with caplog.at_level(logging.INFO, logger="overt_attention.control.controller"):
        loop.tick()
        loop.run(1.5)
        assert controller.set_mode("location", (3, 2, 1.2)).success
        loop.run(1.5)
    lines = [r.getMessage() for r in caplog.records if "overshoot" in r.getMessage()]
    assert len(lines) == 2
    assert lines[0].startswith("disabled mode: gaze shift (yaw): -17.2 deg")
    assert lines[1].startswith("location mode: gaze shift (yaw): +33.")
    assert "overshoot 0.00 deg" in lines[1] and "reversals 0" in lines[1]


def test_a_new_request_turns_the_base_at_once_despite_the_cooldown():
    controller = make()
    loop = Loop(controller)
    loop.tick()
    loop.run(1.0)
    turns_at = []
    for target in [(0.6, 1.5, 1.0), (-2.0, 1.0, 1.0), (-1.0, -2.0, 1.3)]:   # each needs a base turn
        assert controller.set_mode("location", target).success
        loop.run(4.0)                                  # the next request comes ~1 s after the turn ends
        assert loop.camera_miss_deg(target) < 0.5
        assert abs(math.degrees(loop.head.pose.yaw_rad)) < 2.0
        turns_at.append(loop.base_turns()[-1][0])
    assert len(loop.base_turns()) == 3
    assert np.diff(turns_at) == pytest.approx([4.0, 4.0], abs=0.05)  # each turn starts with its request
