"""A long run of the core in-process: people coming and going for hours of simulated time.

Why: a node that runs all day must not grow with time. :class:`SoakRun` closes the
:class:`~overt_attention.control.controller.AttentionController` through the simulated head and base
(``HeadPlant``, ``BasePlant``) with a synthetic room that is cheap to step: people arrive at random,
each with a new label, stand somewhere around the robot, sometimes look at it and speak, and leave.
Faces are projected with the camera model at the head and base pose of the tick; images are a
small fixed set of textured frames (scanning needs pixels, not a photograph). The clock is the
simulated one and the tick may be coarse (a second or more), so hours pass in seconds.

:func:`retained_size` measures what the controller holds (objects and bytes reachable from it), the
figure the soak test and ``bench/bench_soak.py`` watch hour by hour.
"""

from __future__ import annotations

import gc
import math
import sys
import types
from dataclasses import dataclass
from typing import Callable, List, Optional, Tuple

import numpy as np

from ..control.controller import AttentionController
from ..perception.geometry import CAMERAS, CameraModel, wrap_angle_rad
from ..types import Action, CameraFrame, Face, FaceFrame, ModeName, Percepts, SoundDirection
from .plants import BasePlant, HeadPlant, apply_action

#: Image size of the synthetic camera (pixels): small, so that scanning's saliency stays cheap.
IMAGE_SIZE_PX: Tuple[int, int] = (160, 120)
#: Mean time between two arrivals (s), and the range of how long a person stays (s).
MEAN_ARRIVAL_GAP_S = 60.0
STAY_RANGE_S: Tuple[float, float] = (20.0, 240.0)
#: How often a mode that finishes (seeking) or aims once (location) is requested again (s).
REQUEST_PERIOD_S = 300.0
RE_REQUESTED = ("seeking", "location")
#: Height of a visitor's face above the robot's camera (m).
FACE_ABOVE_CAMERA_M = 0.5


@dataclass(frozen=True)
class Person:
    """One visitor: where they stand (world bearing, distance) and when they come and go."""

    label: str
    bearing_rad: float
    distance_m: float
    arrive_s: float
    leave_s: float
    looks: bool
    speaks: bool


class SyntheticRoom:
    """People arriving and leaving at random (seeded), each with a label never used before."""

    def __init__(self, seed: int) -> None:
        self._rng = np.random.default_rng(seed)
        self.arrivals = 0
        """How many people have arrived so far (each with a new label)."""
        self._next_arrival_s = 0.0
        self.present: List[Person] = []

    def advance(self, now_s: float) -> None:
        """Let people in up to ``now_s`` and let those whose time is over leave."""
        while self._next_arrival_s <= now_s:
            self.arrivals += 1
            rng = self._rng
            stay = float(rng.uniform(*STAY_RANGE_S))
            self.present.append(Person(
                label=f"p{self.arrivals:05d}", bearing_rad=float(rng.uniform(-math.pi, math.pi)),
                distance_m=float(rng.uniform(0.8, 4.0)), arrive_s=self._next_arrival_s,
                leave_s=self._next_arrival_s + stay, looks=bool(rng.random() < 0.5), speaks=bool(rng.random() < 0.3)))
            self._next_arrival_s += float(rng.exponential(MEAN_ARRIVAL_GAP_S))
        self.present = [p for p in self.present if p.leave_s > now_s]


def _textures(seed: int, count: int = 4) -> List[np.ndarray]:
    rng = np.random.default_rng(seed)
    width, height = IMAGE_SIZE_PX
    frames = []
    for _ in range(count):
        image = (rng.random((height, width, 3)) * 60).astype(np.uint8)
        for _ in range(3):
            r, c = int(rng.integers(10, height - 10)), int(rng.integers(10, width - 10))
            image[r - 6:r + 6, c - 6:c + 6] = rng.integers(150, 255, size=3, dtype=np.uint8)
        frames.append(image)
    return frames


class SoakRun:
    """The controller, the plants and the room, stepped tick by tick on the simulated clock."""

    def __init__(self, controller: AttentionController, mode: str, *, seed: int = 0, tick_s: float = 1.0) -> None:
        if not (math.isfinite(tick_s) and tick_s > 0.0):
            raise ValueError(f"`tick_s` must be a finite time > 0 s; got {tick_s!r}")
        self.controller = controller
        self.mode = mode
        self.tick_s = float(tick_s)
        self.room = SyntheticRoom(seed)
        substep_s = max(0.05, self.tick_s / 20.0)  # the plants' cost per tick stays the same at a coarse tick
        self.head = HeadPlant(max_substep_s=substep_s)
        self.base = BasePlant(max_substep_s=substep_s, watchdog_s=max(0.5, 2.0 * tick_s), max_commands=16)
        self.now_s = 0.0
        self.ticks = 0
        self._rng = np.random.default_rng(seed + 1)
        self._textures = _textures(seed)
        spec = CAMERAS[controller.context.config.camera]
        self._model = CameraModel.for_camera(spec, *IMAGE_SIZE_PX)
        self._faces: Optional[FaceFrame] = None
        self._sound: Optional[SoundDirection] = None
        self._next_request_s = 0.0

    def _request(self) -> None:
        if self.mode == "location":
            x, y = self._rng.uniform(-3.0, 3.0, size=2)
            location = (float(x) if abs(x) > 0.5 else 1.0, float(y), float(self._rng.uniform(0.5, 1.6)))
            assert self.controller.set_mode("location", location).success
        else:
            assert self.controller.set_mode(self.mode).success
        # Seeking ends with a result and location aims once: those are asked again; the others are
        # set once and left for the whole run, as a behaviour controller would.
        again = self.mode in RE_REQUESTED
        self._next_request_s = self.now_s + REQUEST_PERIOD_S if again else math.inf

    def _sense(self) -> Percepts:
        joints = self.head.step(self.now_s)
        pose = self.base.step(self.now_s)
        self.room.advance(self.now_s)
        faces = []
        for person in self.room.present:
            dyaw = wrap_angle_rad(person.bearing_rad - pose.theta_rad - joints.yaw_rad)
            # The face 0.5 m above the camera; the axis is raised by -pitch (pitch is positive down).
            dpitch = -joints.pitch_rad - math.atan2(FACE_ABOVE_CAMERA_M, person.distance_m)
            x, y = self._model.angles_to_pixel(dyaw, dpitch)
            if abs(dyaw) < self._model.hfov_rad / 2 and self._model.contains(float(x), float(y)):
                faces.append(Face(person.label, float(x), float(y), person.distance_m, 12.0, 12.0, person.looks))
            if person.speaks and self._rng.random() < 0.2:
                self._sound = SoundDirection(self.now_s, wrap_angle_rad(person.bearing_rad - pose.theta_rad - joints.yaw_rad))
        if faces:
            self._faces = FaceFrame(self.now_s, tuple(faces))
        image = CameraFrame(self.now_s, self._textures[self.ticks % len(self._textures)])
        return Percepts(joints=joints, pose=pose, faces=self._faces, sound=self._sound, image=image)

    def _act(self, decision: Action) -> None:
        apply_action(decision, self.head, self.base, self.now_s)

    def tick(self) -> Action:
        """One control tick: a request when due, sense, the controller's step, act; the clock moves on."""
        if self.now_s >= self._next_request_s:
            self._request()
        decision = self.controller.step(self._sense(), self.now_s)
        self._act(decision)
        self.ticks += 1
        self.now_s = self.ticks * self.tick_s
        return decision

    def run_until(self, end_s: float, *, on_tick: Optional[Callable[[Action], None]] = None) -> None:
        while self.now_s < end_s:
            decision = self.tick()
            if on_tick is not None:
                on_tick(decision)


_SHARED = (type, types.ModuleType, types.FunctionType, types.BuiltinFunctionType, types.MethodType)


def retained_size(root: object) -> Tuple[int, int]:
    """(objects, bytes) reachable from ``root``, classes, modules and functions not counted.

    The figure watched for growth: it counts what the object graph holds, independently of the
    allocator's pools. Numpy arrays count their buffers (``nbytes``).
    """
    seen = set()
    stack = [root]
    count = 0
    size = 0
    while stack:
        obj = stack.pop()
        if id(obj) in seen or isinstance(obj, _SHARED):
            continue
        seen.add(id(obj))
        count += 1
        size += int(obj.nbytes) if isinstance(obj, np.ndarray) else sys.getsizeof(obj)
        stack.extend(gc.get_referents(obj))
    return count, size


#: The modes a soak covers, in the order they are run.
SOAK_MODES: Tuple[str, ...] = tuple(name.value for name in ModeName)
