"""Issue 4 in the simulated room: the controller's gaze motion measured on SimWorld's ground truth.

The controller runs in process against :class:`~overt_attention.sim.world.SimWorld` at 50 Hz, as
the node does against the robot: joint states, the pose and face frames in, head goals and base
commands out. Where the camera really looks comes from pybullet's forward kinematics of the URDF,
not from the core's geometry.
"""

import math
from dataclasses import replace

import numpy as np
import pytest

from overt_attention.settings.config import DEFAULT_CONFIG_PATH, load_config
from overt_attention.control.controller import AttentionController
from overt_attention.modes.base import Mode
from overt_attention.modes.registry import MODE_TABLE
from overt_attention.evaluation.motion_metrics import shift_metrics
from overt_attention.sim.scenario import load_scenario
from overt_attention.sim.world import SimWorld
from overt_attention.types import CameraFrame, Decision, GazeRequest, ModeName, ModeStatus, Percepts

pytest.importorskip("pybullet")

DT_S = 0.02
DEG = math.pi / 180.0


def miss_deg(world, point_world_m):
    """Angle between the simulated camera's optical axis and a world point (ground truth)."""
    camera = world.camera_pose()
    to_point = np.asarray(point_world_m, dtype=float) - camera.position_m
    axis = camera.rotation[:, 0]
    return math.degrees(math.atan2(float(np.linalg.norm(np.cross(axis, to_point))), float(axis @ to_point)))


class Runner:
    """Steps the world and the controller together; records time, joints, pose and a miss angle."""

    def __init__(self, world, controller):
        self.world, self.controller = world, controller
        self.faces = None
        self.records = []
        # Face pixels refer to the detector's image; the node knows its size from the camera topic.
        camera = world.scenario.camera
        self.image = CameraFrame(0.0, np.zeros((camera.height_px, camera.width_px, 3), dtype=np.uint8))

    def run_until(self, end_s, point=None):
        world = self.world
        while world.now_s < end_s - 1e-9:
            t = world.now_s + DT_S
            world.step(t)
            frames = world.poll_faces(t)
            if frames:
                self.faces = frames[-1]
            joints, pose = world.joint_state(), world.robot_pose()
            percepts = Percepts(joints=joints, pose=pose, faces=self.faces, image=self.image)
            decision = self.controller.step(percepts, t)
            world.apply_decision(decision, t)
            target = point() if callable(point) else point
            self.records.append((t, joints, pose, miss_deg(world, target) if target is not None else math.nan))

    def since(self, start_s):
        return [r for r in self.records if r[0] >= start_s]


def controller_for(interface="moveto", mode_table=None):
    config = load_config(DEFAULT_CONFIG_PATH, {"baseInterface": interface})
    return AttentionController(config, mode_table=mode_table)


def world_point(world, bearing_deg, distance_m=2.5, height_m=1.2):
    pose = world.robot_pose()
    theta = pose.theta_rad + bearing_deg * DEG
    return np.array([pose.x_m + distance_m * math.cos(theta), pose.y_m + distance_m * math.sin(theta), height_m])


def test_step_to_30_deg_overshoots_under_1_deg_and_settles_in_under_0_8_s():
    with SimWorld.from_scenario("empty_room", seed=0) as world:
        runner = Runner(world, controller_for())
        runner.run_until(1.0)                          # disabled: centred
        point = world_point(world, 30.0)
        assert runner.controller.set_mode("location", tuple(point)).success
        start = world.now_s
        runner.run_until(start + 2.0, point)
        after = runner.since(start)
        t = np.array([r[0] for r in after])
        yaw = np.array([r[1].yaw_rad for r in after])
        final_yaw = yaw[-1]
        metrics = shift_metrics(t, yaw, target_rad=final_yaw, start_s=start)
        assert final_yaw == pytest.approx(30 * DEG, abs=3 * DEG)
        assert math.degrees(metrics.overshoot_rad) < 1.0
        assert metrics.settling_time_s < 0.8
        assert after[-1][3] < 0.5                      # the real camera axis ends on the point
        assert not world.base.commands or all(c.stop for _, c in world.base.commands)


@pytest.mark.parametrize("interface", ["moveto", "velocity"])
def test_target_at_100_deg_turns_the_base_with_the_gaze_on_the_target(interface):
    with SimWorld.from_scenario("empty_room", seed=0) as world:
        runner = Runner(world, controller_for(interface))
        runner.run_until(1.0)
        point = world_point(world, 100.0)
        assert runner.controller.set_mode("location", tuple(point)).success
        start = world.now_s
        runner.run_until(start + 6.0, point)
        after = runner.since(start)
        misses = np.array([r[3] for r in after])
        on = int(np.argmax(misses < 5.0))
        assert misses[on] < 5.0 and after[on][0] - start < 1.0   # the gaze gets there in under 1 s ...
        assert misses[on:].max() < 5.0                 # ... and stays within 5 deg while the base turns
        assert misses[-1] < 0.5
        assert abs(math.degrees(world.joint_state().yaw_rad)) < 15.0  # the head ends near the centre
        turned = math.degrees(world.base.heading_unwrapped_rad)
        assert turned == pytest.approx(100.0, abs=5.0)
        moves = [c for _, c in world.base.commands if not c.stop]
        if interface == "moveto":
            assert len(moves) == 1
        else:
            assert world.base.commands[-1][1].stop and max(abs(c.angular_vel_rad_s) for c in moves) <= 1.0 + 1e-9


class WorldBearingMode(Mode):
    """Test-only: looks at a world point at a given bearing from the start heading; the bearing
    can be changed while the mode runs (a target that moves), unlike a location request."""

    name = ModeName.SOCIAL
    point_m = np.array([1.0, 0.0, 1.2])

    def enter(self, now_s, request):
        pass

    def step(self, seen, now_s):
        from overt_attention.perception.geometry import point_to_head_angles, world_to_base

        pose = seen.percepts.pose
        goal = point_to_head_angles(world_to_base(self.point_m, pose), self.context.camera)
        return Decision(ModeStatus.DEFAULT, gaze=GazeRequest(goal))


def test_at_most_one_base_turn_per_cooldown():
    table = {**MODE_TABLE, ModeName.SOCIAL: WorldBearingMode}
    with SimWorld.from_scenario("empty_room", seed=0) as world:
        controller = controller_for("moveto", table)
        runner = Runner(world, controller)
        runner.run_until(1.0)
        mode = controller._modes[ModeName.SOCIAL]
        mode.point_m = world_point(world, 100.0)
        assert controller.set_mode("social").success
        runner.run_until(2.0)
        first_turn = controller.planner.base_plan
        assert first_turn is not None
        runner.run_until(first_turn.end_s + 0.5)       # the turn is over; the target jumps 100 deg on
        mode.point_m = world_point(world, 100.0)
        runner.run_until(first_turn.end_s + 8.0)
        starts = controller.planner.turn_starts_s
        assert len(starts) == 2
        gap_s = starts[1] - first_turn.end_s
        assert gap_s >= controller.planner.config.realignment_cooldown_s - 1e-9
        assert gap_s < controller.planner.config.realignment_cooldown_s + 2 * DT_S  # and not later
        assert miss_deg(world, mode.point_m) < 2.5     # dead zone 2 deg


class FollowFaceMode(Mode):
    """Test-only: looks at the first face of each new face frame, with the head pose at capture."""

    name = ModeName.SOCIAL

    def enter(self, now_s, request):
        self._last_stamp_s = -math.inf

    def step(self, seen, now_s):
        frame = seen.faces
        if frame is None or not frame.faces or frame.stamp_s <= self._last_stamp_s:
            return Decision(ModeStatus.DEFAULT)
        self._last_stamp_s = frame.stamp_s
        gaze = frame.faces[0].gaze
        if gaze is None:
            return Decision(ModeStatus.DEFAULT)
        return Decision(ModeStatus.DEFAULT, gaze=GazeRequest(seen.head_pose(gaze), allow_base=False))


def test_200_ms_percept_delay_while_the_head_moves_overshoots_under_2_deg():
    scenario = load_scenario("one_person")
    bearing = 22.0 * DEG                               # inside the camera's half field of view (28 deg)
    person = replace(scenario.people[0], position_m=(2.0 * math.cos(bearing), 2.0 * math.sin(bearing)))
    scenario = replace(scenario, people=(person,), face_detector=replace(scenario.face_detector, latency_s=0.2))
    table = {**MODE_TABLE, ModeName.SOCIAL: FollowFaceMode}
    world = SimWorld(scenario, seed=0)
    try:
        controller = controller_for("moveto", table)
        runner = Runner(world, controller)
        runner.run_until(1.0)
        assert controller.set_mode("social").success
        start = world.now_s
        face = lambda: world.people()[0].head_centre_m  # noqa: E731
        runner.run_until(start + 3.0, face)
        after = runner.since(start)
        t = np.array([r[0] for r in after])
        yaw = np.array([r[1].yaw_rad for r in after])
        final_yaw = float(np.mean(yaw[-25:]))
        metrics = shift_metrics(t, yaw, target_rad=final_yaw, start_s=start)
        assert math.degrees(final_yaw) > 15.0          # the head did turn to the face
        assert math.degrees(metrics.overshoot_rad) < 2.0
        assert metrics.reversals == 0
        assert after[-1][3] < 2.0                      # and the camera axis is on the face
        assert not world.base.commands or all(c.stop for _, c in world.base.commands)
    finally:
        world.close()
