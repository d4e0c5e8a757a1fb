"""Scanning coverage in the simulator's rooms: seeded rooms of objects and posters, and the trial.

Why: the synthetic scenes of :mod:`overt_attention.evaluation.coverage` are discs on a plain background; a room
has walls, a floor, shading, solids seen in perspective and pictures with structure of their own.
:func:`generate_room` draws a room from a seed (3 to 8 objects and posters inside the scan range,
nobody in it); :func:`room_objects` lists a scenario's objects and posters as seen from the camera;
:func:`run_room_trial` scans the room with the real controller in :class:`~.world.SimWorld` (rendered
camera, simulated head) and scores the fixations with :func:`~overt_attention.evaluation.coverage.coverage_report`.

A fixation is where the optical axis points once the head has settled after a shift (the
simulator's camera pose), as world yaw and pitch from the camera's start position; an object's
direction and angular radius (half its largest extent) are taken from the same position. The head
moves the camera by a few centimetres, under a degree at the rooms' 2 to 4 m.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np

from ..settings.config import DEFAULT_CONFIG_PATH, load_config
from ..control.controller import AttentionController
from ..evaluation.coverage import CoverageReport, SceneObject, SceneRanges, coverage_report
from ..attention.object_attention import ObjectAttentionSettings
from ..types import Percepts
from .scenario import parse_scenario
from .scenario_spec import POSTER_IMAGES, Scenario

#: A shift is scored this long after it is decided: the head has arrived (as the scanning tests).
SETTLE_S = 0.7
CONTROL_PERIOD_S = 0.02
#: The generated rooms: a plain room, the robot at the origin facing +x, objects 2.2 to 3.6 m away.
ROOM_X_M, ROOM_Y_M, ROOM_HEIGHT_M = (-3.0, 4.0), (-3.5, 3.5), 2.8
FRONT_WALL_X_M = ROOM_X_M[1]
#: Centres drawn inside the default scan range (yaw within +-33.4 deg, pitch -17.2 to 0 deg), kept
#: a margin inside it, as the synthetic scenes' ranges.
YAW_RANGE_DEG, PITCH_RANGE_DEG = (-30.0, 30.0), (-15.0, -2.0)
OBJECT_COLOURS = ((0.85, 0.10, 0.10), (0.95, 0.80, 0.10), (0.10, 0.25, 0.90), (0.10, 0.55, 0.25),
                  (0.90, 0.15, 0.75), (0.95, 0.45, 0.05), (0.05, 0.70, 0.80), (0.50, 0.20, 0.70))


@dataclass(frozen=True)
class RoomTrialResult:
    """The settled fixations of one trial (world yaw, pitch in degrees) and their score."""

    scenario: str
    fixations_deg: Tuple[Tuple[float, float], ...]
    report: CoverageReport
    objects: Tuple[SceneObject, ...]


def _angles_deg(vector: np.ndarray) -> Tuple[float, float]:
    """World yaw (left positive) and pitch (down positive) of a direction."""
    x, y, z = (float(v) for v in vector)
    return math.degrees(math.atan2(y, x)), math.degrees(math.atan2(-z, math.hypot(x, y)))


def _poster_centre_m(scenario: Scenario, wall: str, along_m: float, height_m: float) -> np.ndarray:
    (x0, x1), (y0, y1) = scenario.room.x_range_m, scenario.room.y_range_m
    return np.array({"front": (x1, along_m, height_m), "back": (x0, along_m, height_m),
                     "left": (along_m, y1, height_m), "right": (along_m, y0, height_m)}[wall])


def room_objects(scenario: Scenario, eye_m: Sequence[float]) -> Tuple[SceneObject, ...]:
    """The scenario's objects and posters as discs seen from ``eye_m`` (world, metres)."""
    eye = np.asarray(eye_m, dtype=float)
    found: List[SceneObject] = []
    things = [(o.name, np.asarray(o.position_m, dtype=float), 0.5 * max(o.size_m), o.colour) for o in scenario.objects]
    things += [(p.name, _poster_centre_m(scenario, p.wall, *p.centre_m), 0.5 * max(p.size_m), (0.5, 0.5, 0.5))
               for p in scenario.posters]
    for name, centre, half_m, rgb in things:
        offset = centre - eye
        distance = float(np.linalg.norm(offset))
        yaw, pitch = _angles_deg(offset)
        found.append(SceneObject(name, yaw, pitch, math.degrees(math.atan2(half_m, distance)), tuple(rgb)))
    return tuple(found)


def in_scan_range(obj: SceneObject, yaw_range_deg: Tuple[float, float], pitch_range_deg: Tuple[float, float]) -> bool:
    """Whether the scan can fixate the object: its centre inside the range (the robot faces +x)."""
    return yaw_range_deg[0] <= obj.yaw_deg <= yaw_range_deg[1] and pitch_range_deg[0] <= obj.pitch_deg <= pitch_range_deg[1]


def generate_room(seed: int, *, eye_height_m: float = 1.2, n_range: Tuple[int, int] = (3, 8),
                  min_gap_deg: float = SceneRanges().min_gap_deg) -> Scenario:
    """A plain room with 3 to 8 solids and posters at directions drawn from ``seed``, nobody in it."""
    rng = np.random.default_rng(seed)
    n = int(rng.integers(n_range[0], n_range[1] + 1))
    placed: List[Tuple[float, float, float]] = []  # yaw, pitch, angular radius (deg)
    objects, posters = [], []
    for _ in range(2000):
        if len(placed) == n:
            break
        yaw, pitch = rng.uniform(*YAW_RANGE_DEG), rng.uniform(*PITCH_RANGE_DEG)
        poster = rng.random() < 0.4
        distance = FRONT_WALL_X_M / (math.cos(math.radians(yaw)) * math.cos(math.radians(pitch))) if poster \
            else rng.uniform(2.2, 3.6)
        half_m = rng.uniform(0.25, 0.45) if poster else rng.uniform(0.12, 0.3)
        radius = math.degrees(math.atan2(half_m, distance))
        if any(_gap_deg((yaw, pitch), (y, p)) - radius - r < min_gap_deg for y, p, r in placed):
            continue
        direction = np.array([math.cos(math.radians(pitch)) * math.cos(math.radians(yaw)),
                              math.cos(math.radians(pitch)) * math.sin(math.radians(yaw)), -math.sin(math.radians(pitch))])
        centre = np.array([0.0, 0.0, eye_height_m]) + distance * direction
        if poster:
            posters.append(f"  - {{name: poster{len(placed)}, image: {POSTER_IMAGES[int(rng.integers(len(POSTER_IMAGES)))]}, "
                           f"wall: front, centre_m: [{centre[1]:.3f}, {centre[2]:.3f}], "
                           f"size_m: [{2 * half_m:.3f}, {2 * half_m * 0.75:.3f}]}}")
        else:
            shape = ("box", "sphere", "cylinder")[int(rng.integers(3))]
            size = {"box": f"size_m: [{2 * half_m:.3f}, {2 * half_m:.3f}, {2 * half_m:.3f}]",
                    "sphere": f"radius_m: {half_m:.3f}", "cylinder": f"radius_m: {half_m * 0.6:.3f}, height_m: {2 * half_m:.3f}"}[shape]
            colour = OBJECT_COLOURS[int(rng.integers(len(OBJECT_COLOURS)))]
            objects.append(f"  - {{name: object{len(placed)}, shape: {shape}, {size}, "
                           f"position_m: [{centre[0]:.3f}, {centre[1]:.3f}, {centre[2]:.3f}], colour: {list(colour)}}}")
        placed.append((yaw, pitch, radius))
    text = "\n".join([
        f"name: seeded_room_{seed}", f"description: A plain room with {len(placed)} objects and posters (seed {seed}).",
        "duration_s: 60", "room:", f"  x_range_m: {list(ROOM_X_M)}", f"  y_range_m: {list(ROOM_Y_M)}",
        f"  height_m: {ROOM_HEIGHT_M}", "  floor: {texture: plain, colour: [0.55, 0.50, 0.45]}",
        "objects:" if objects else "objects: []", *objects, "posters:" if posters else "posters: []", *posters,
        "people: []",
        "robot: {x_m: 0.0, y_m: 0.0, theta_deg: 0.0, head_pitch_deg: -11.46, head_yaw_deg: 0.0}",
        "camera: {name: FrontCamera, width_px: 320, height_px: 240, rate_hz: 15, renderer: auto}",
    ])
    return parse_scenario(text, source=f"seeded room {seed}")


def _gap_deg(a: Tuple[float, float], b: Tuple[float, float]) -> float:
    def unit(yaw: float, pitch: float) -> np.ndarray:
        y, p = math.radians(yaw), math.radians(pitch)
        return np.array([math.cos(p) * math.cos(y), math.cos(p) * math.sin(y), -math.sin(p)])
    return math.degrees(math.acos(float(np.clip(unit(*a) @ unit(*b), -1.0, 1.0))))


def run_room_trial(scenario: Scenario, *, seed: int = 0, n_fixations: Optional[int] = None,
                   max_seconds: float = 40.0, overrides: Optional[Dict[str, str]] = None,
                   object_settings: Optional[ObjectAttentionSettings] = None) -> RoomTrialResult:
    """Scan ``scenario`` in the simulator until 2 N settled fixations (N: objects in the scan range).

    ``overrides`` are configuration keys (as strings) applied over the shipped defaults;
    ``object_settings`` replace the scanning mode's (for sweeps).
    """
    from .world import SimWorld

    config = load_config(DEFAULT_CONFIG_PATH, dict(overrides or {}))
    world = SimWorld(scenario, seed=seed, render_images=True)
    try:
        controller = AttentionController(config)
        eye = world.camera_pose().position_m
        scan = config.scanning
        yaw_range = tuple(math.degrees(v) for v in scan.yaw_range_rad)
        pitch_range = tuple(math.degrees(v) for v in scan.pitch_range_rad)
        objects = tuple(o for o in room_objects(scenario, eye) if in_scan_range(o, yaw_range, pitch_range))
        if not objects:
            raise ValueError(f"{scenario.name}: no object or poster inside the scan range")
        wanted = 2 * len(objects) if n_fixations is None else int(n_fixations)
        fixations = _scan(world, controller, eye, wanted, max_seconds, object_settings)
    finally:
        world.close()
    return RoomTrialResult(scenario.name, fixations, coverage_report(objects, fixations), objects)


def _scan(world, controller: AttentionController, eye: np.ndarray, wanted: int, max_seconds: float,
          object_settings: Optional[ObjectAttentionSettings]) -> Tuple[Tuple[float, float], ...]:
    """The settled optical-axis directions after each shift, up to ``wanted`` of them."""
    image = None
    controller.step(Percepts(joints=world.joint_state(), pose=world.robot_pose()), 0.0)
    if not controller.set_mode("scanning").success:
        raise RuntimeError("the controller refused scanning mode")
    fixations: List[Tuple[float, float]] = []
    pending: List[float] = []
    shifts_seen, k = 0, 0
    while len(fixations) < wanted and k * CONTROL_PERIOD_S < max_seconds:
        k += 1
        now = k * CONTROL_PERIOD_S
        world.step(now)
        for frame in world.poll_images(now):
            image = frame
        decision = controller.step(Percepts(joints=world.joint_state(), pose=world.robot_pose(), image=image), now)
        world.apply_decision(decision, now)
        mode = controller.active_mode
        if object_settings is not None and hasattr(mode, "object_settings"):
            mode.object_settings = object_settings
        shifts = getattr(mode, "shifts", ())  # scanning from the tick after the request
        while shifts_seen < len(shifts):
            pending.append(now + SETTLE_S)
            shifts_seen += 1
        while pending and pending[0] <= now:
            pending.pop(0)
            camera = world.camera_pose()
            fixations.append(_angles_deg(camera.position_m + 3.0 * camera.axis - eye))
    return tuple(fixations[:wanted])
