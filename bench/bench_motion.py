"""Benchmark of the gaze motion layer against the way the original node moved the head.

Run: ``.venv/bin/python bench/bench_motion.py``

1. A fixed set of gaze shifts (5, 10, 20, 30, 60 deg and a retarget mid-move) executed on the
   simulated head (``HeadPlant``, a joint trajectory controller) twice: with ``GazeMotionPlanner``
   (mode tick 10 Hz, 50 Hz points, min-jerk from the current state), and the original's way (one
   0.5 s single-point goal, then a 1 s wait before the next decision: at most 0.67 shifts a
   second). The joints are recorded at 100 Hz and measured with ``motion_metrics``.
2. A step to a target 30 deg off-axis: overshoot (< 1 deg required) and settling within ±1 deg
   (< 0.8 s required).
3. A 200 ms percept delay while the head moves: a face seen by a 56.3 deg pinhole camera at
   ~14 Hz, each detection arriving 200 ms after its frame; the pixel offset is converted to a head
   goal with the head pose at the frame's time (pose history) vs with the pose at arrival.
   Overshoot with compensation must stay < 2 deg.
4. A target at 100 deg: the base turns while the head counter-rotates (both base interfaces).

The script prints; everything it measures comes from the simulated plants, deterministic.
"""

from __future__ import annotations

import math
from typing import Callable, Dict, List, Optional, Sequence, Tuple

import numpy as np

from _harness import Row, cli  # noqa: E402  (the bench folder is on sys.path; puts src first)
from overt_attention.perception.geometry import CameraModel, wrap_angle_rad  # noqa: E402
from overt_attention.motion import GazeMotionPlanner, MotionConfig  # noqa: E402
from overt_attention.evaluation.motion_metrics import ShiftMetrics, shift_metrics_from_samples  # noqa: E402
from overt_attention.perception.pose_history import PoseHistory  # noqa: E402
from overt_attention.control.safety import SafetyEnvelope  # noqa: E402
from overt_attention.sim.plants import BasePlant, HeadPlant  # noqa: E402
from overt_attention.types import HeadPose, HeadTrajectory, JointStateSample, TrajectoryPoint  # noqa: E402

DEG = math.pi / 180.0
PITCH_RAD = -0.2
SIM_DT_S = 0.01  # joints recorded at 100 Hz
TICK_S = 0.1  # the node's control tick (10 Hz)
ORIGINAL_GOAL_S = 0.5
ORIGINAL_WAIT_S = 1.0

#: (label, [(time the target appears, target yaw deg)], metrics measured from this time)
SHIFTS: Sequence[Tuple[str, List[Tuple[float, float]]]] = (
    ("5 deg", [(0.0, 5.0)]),
    ("10 deg", [(0.0, 10.0)]),
    ("20 deg", [(0.0, 20.0)]),
    ("30 deg", [(0.0, 30.0)]),
    ("60 deg", [(0.0, 60.0)]),
    ("30 then -10 at 0.2 s", [(0.0, 30.0), (0.2, -10.0)]),
)


def _target_at(schedule: List[Tuple[float, float]], t_s: float) -> float:
    yaw = schedule[0][1]
    for start, value in schedule:
        if t_s >= start - 1e-9:
            yaw = value
    return yaw * DEG


def run_ours(schedule: List[Tuple[float, float]], duration_s: float = 2.5) -> List[JointStateSample]:
    """Our planner: a retarget with the current target every control tick."""
    planner = GazeMotionPlanner(MotionConfig(realignment_enabled=False))
    envelope = SafetyEnvelope()
    plant = HeadPlant(initial=HeadPose(PITCH_RAD, 0.0))
    samples = []
    steps = int(round(duration_s / SIM_DT_S))
    for k in range(steps + 1):
        t = round(k * SIM_DT_S, 9)
        sample = plant.step(t)
        samples.append(sample)
        planner.observe_joints(sample)
        if k % int(round(TICK_S / SIM_DT_S)) == 0 or any(abs(t - s) < 1e-9 for s, _ in schedule):
            trajectory = planner.retarget(HeadPose(PITCH_RAD, _target_at(schedule, t)), t)
            if trajectory is not None:
                assert envelope.violations(trajectory) == [], envelope.violations(trajectory)
                plant.set_trajectory(trajectory)
    return samples


def run_original(schedule: List[Tuple[float, float]], duration_s: float = 2.5) -> List[JointStateSample]:
    """The original: a 0.5 s single-point goal to the latest target, then a 1 s sleep, repeated."""
    plant = HeadPlant(initial=HeadPose(PITCH_RAD, 0.0))
    samples = []
    next_decision_s = 0.0
    last_goal: Optional[float] = None
    steps = int(round(duration_s / SIM_DT_S))
    for k in range(steps + 1):
        t = round(k * SIM_DT_S, 9)
        samples.append(plant.step(t))
        if t >= next_decision_s - 1e-9:
            goal = _target_at(schedule, t)
            if goal != last_goal:
                plant.set_trajectory(HeadTrajectory(t, (TrajectoryPoint(ORIGINAL_GOAL_S, PITCH_RAD, goal),)))
                last_goal = goal
            next_decision_s = t + ORIGINAL_GOAL_S + ORIGINAL_WAIT_S
    return samples


def measure(samples: List[JointStateSample], schedule: List[Tuple[float, float]]) -> ShiftMetrics:
    start_s, final_deg = schedule[-1]
    used = [s for s in samples if s.stamp_s >= start_s - 1e-9]
    return shift_metrics_from_samples(used, target_rad=final_deg * DEG, start_s=start_s)


COLUMNS: Sequence[Tuple[str, Callable[[ShiftMetrics], float], str]] = (
    ("peak vel deg/s", lambda m: math.degrees(m.peak_vel_rad_s), "{:.0f}"),
    ("peak acc deg/s2", lambda m: math.degrees(m.peak_acc_rad_s2), "{:.0f}"),
    ("jerk^2 rad2/s5", lambda m: m.jerk_integral_rad2_s5, "{:.3g}"),
    ("overshoot deg", lambda m: math.degrees(m.overshoot_rad), "{:.2f}"),
    ("settle(1deg) s", lambda m: m.settling_time_s, "{:.2f}"),
    ("reversals", lambda m: float(m.reversals), "{:.0f}"),
    ("t to 1deg s", lambda m: m.time_to_band_s, "{:.2f}"),
)


def _ratio(ours: float, original: float, *, zero: float = 1e-6) -> str:
    if abs(original) < zero:
        return "=" if abs(ours) < zero else "inf"
    return f"{ours / original:.2f}"


def shifts_table() -> None:
    print("== 1. Gaze shifts: ours (min-jerk, retarget each 10 Hz tick) vs original (0.5 s single point + 1 s wait)")
    print(f"   joints sampled at {1 / SIM_DT_S:.0f} Hz; jerk and acceleration of a linear ramp grow with the rate")
    header = f"{'shift':<22}{'run':<10}" + "".join(f"{name:>17}" for name, _, _ in COLUMNS)
    print(header)
    print("-" * len(header))
    for label, schedule in SHIFTS:
        ours, original = measure(run_ours(schedule), schedule), measure(run_original(schedule), schedule)
        for name, metrics in (("ours", ours), ("original", original)):
            cells = "".join(f"{fmt.format(fn(metrics)):>17}" for _, fn, fmt in COLUMNS)
            print(f"{label:<22}{name:<10}{cells}")
        cells = "".join(f"{_ratio(fn(ours), fn(original)):>17}" for _, fn, _ in COLUMNS)
        print(f"{'':<22}{'ratio':<10}{cells}")
    print("   decisions per second: ours up to 10 (every tick), original <= 0.67 (0.5 s goal + 1 s sleep)")


def step_30() -> Tuple[float, float]:
    """Overshoot (deg) and settling time (s) of a step to 30 deg."""
    print("\n== 2. Step to a target 30 deg off-axis (planner + simulated head)")
    schedule = [(0.0, 30.0)]
    metrics = measure(run_ours(schedule), schedule)
    over, settle = math.degrees(metrics.overshoot_rad), metrics.settling_time_s
    ok = over < 1.0 and settle < 0.8
    print(f"   overshoot {over:.3f} deg (required < 1), settled within +/-1 deg after {settle:.2f} s (required < 0.8)"
          f"  -> {'PASS' if ok else 'FAIL'}")
    return over, settle


def delayed_percepts(compensate: bool, *, delay_s: float = 0.2, target_deg: float = 25.0,
                     duration_s: float = 3.0) -> Tuple[ShiftMetrics, List[JointStateSample]]:
    """A face at ``target_deg`` seen by the top camera; detections arrive ``delay_s`` after capture."""
    camera = CameraModel.from_fov(640, 480, 56.3, 43.7, projection="pinhole")
    planner = GazeMotionPlanner(MotionConfig(realignment_enabled=False))
    plant = HeadPlant(initial=HeadPose(PITCH_RAD, 0.0))
    history = PoseHistory()
    target = target_deg * DEG
    frame_period_s = 0.07  # about 14 Hz
    pending: List[Tuple[float, float, float]] = []  # (arrival, capture stamp, pixel x)
    latest: Optional[Tuple[float, float]] = None  # (capture stamp, pixel x) of the newest arrived detection
    used_capture_s = -1.0
    samples = []
    steps = int(round(duration_s / SIM_DT_S))
    for k in range(steps + 1):
        t = round(k * SIM_DT_S, 9)
        sample = plant.step(t)
        samples.append(sample)
        if k % 2 == 0:  # /joint_states at 50 Hz
            history.add_joints(sample)
            planner.observe_joints(sample)
        if k % int(round(frame_period_s / SIM_DT_S)) == 0:  # a camera frame is captured now
            x_px, _ = camera.angles_to_pixel(target - sample.yaw_rad, 0.0)
            if 0.0 <= x_px < camera.width_px:
                pending.append((t + delay_s, t, math.floor(x_px) + 0.5))  # detector reports a pixel centre
        while pending and pending[0][0] <= t + 1e-9:
            _, capture_s, x_px = pending.pop(0)
            latest = (capture_s, x_px)
        if k % int(round(TICK_S / SIM_DT_S)) == 0 and latest is not None and latest[0] != used_capture_s:
            capture_s, x_px = latest
            used_capture_s = capture_s
            dyaw, _ = camera.pixel_to_angles(x_px, camera.height_px / 2)
            if compensate:
                found = history.head_at(capture_s)
                head_yaw = found.pose.yaw_rad
            else:
                head_yaw = sample.yaw_rad  # the pose at arrival, as the original did
            trajectory = planner.retarget(HeadPose(PITCH_RAD, head_yaw + dyaw), t)
            if trajectory is not None:
                plant.set_trajectory(trajectory)
    metrics = shift_metrics_from_samples(samples, target_rad=target)
    return metrics, samples


def delay_case() -> float:
    """Overshoot (deg) with the pose at capture time under a 200 ms percept delay."""
    print("\n== 3. 200 ms percept delay while the head moves (face at 25 deg, pinhole 56.3 deg camera, ~14 Hz frames)")
    results: Dict[str, ShiftMetrics] = {}
    for name, compensate in (("pose at capture (history)", True), ("pose at arrival", False)):
        metrics, _ = delayed_percepts(compensate)
        results[name] = metrics
        print(f"   {name:<27} overshoot {math.degrees(metrics.overshoot_rad):6.2f} deg, "
              f"settled(1 deg) {metrics.settling_time_s:5.2f} s, reversals {metrics.reversals}, "
              f"final error {math.degrees(metrics.final_error_rad):+.2f} deg")
    ok = math.degrees(results["pose at capture (history)"].overshoot_rad) < 2.0
    print(f"   compensated overshoot < 2 deg -> {'PASS' if ok else 'FAIL'}")
    return math.degrees(results["pose at capture (history)"].overshoot_rad)


def realignment() -> None:
    print("\n== 4. Target at 100 deg: base turn with head counter-rotation (10 Hz loop on both plants)")
    for interface in ("moveto", "velocity"):
        planner = GazeMotionPlanner(MotionConfig(base_interface=interface))
        head, base = HeadPlant(initial=HeadPose(PITCH_RAD, 0.0)), BasePlant()
        gaze_deg, times = [], []
        for k in range(int(round(8.0 / SIM_DT_S)) + 1):
            t = round(k * SIM_DT_S, 9)
            joints, pose = head.step(t), base.step(t)
            gaze_deg.append(math.degrees(joints.yaw_rad + base.heading_unwrapped_rad))
            times.append(t)
            if k % int(round(TICK_S / SIM_DT_S)) == 0:
                planner.observe_joints(joints)
                trajectory = planner.retarget(HeadPose(PITCH_RAD, wrap_angle_rad(100 * DEG - pose.theta_rad)), t)
                if trajectory is not None:
                    head.set_trajectory(trajectory)
                command = planner.base_command(t)
                if command is not None:
                    base.command(command, t)
        gaze = np.array(gaze_deg)
        first = int(np.argmax(np.abs(gaze - 100.0) <= 1.0))
        turn_s = planner.turn_starts_s
        print(f"   {interface:<9} gaze within 1 deg after {times[first]:.2f} s, then max error "
              f"{np.max(np.abs(gaze[first:] - 100.0)):.2f} deg; head ends at {math.degrees(head.pose.yaw_rad):+.2f} deg, "
              f"base at {math.degrees(base.heading_unwrapped_rad):.2f} deg; base turns: {len(turn_s)}")


def run(quick: bool) -> List[Row]:
    """Deterministic (simulated plants): the quick run is the full run."""
    shifts_table()
    over_deg, settle_s = step_30()
    delayed_over_deg = delay_case()
    realignment()
    return [
        Row("motion", "30 deg step: overshoot", over_deg, "deg", target_max=1.0),
        Row("motion", "30 deg step: settling within 1 deg", settle_s, "s", target_max=0.8),
        Row("motion", "200 ms percept delay: overshoot", delayed_over_deg, "deg", target_max=2.0),
    ]


if __name__ == "__main__":
    cli(run, __doc__)
