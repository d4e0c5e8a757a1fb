"""The simulated world behind the stand-in NAOqi: real time, the robot's clock, ALMemory's contents.

Why: the stand-in's services must behave like a robot's, so one driver thread advances the
simulator's world in real time and writes what the robot's extractors would write to ALMemory
(``FaceDetected``, ``PeoplePerception/...``, ``ALSoundLocalization/SoundLocated``) with stamps on
the robot's clock (wall-clock seconds, as NAOqi's). Everything here is plain Python: the qi
services in :mod:`.standin_services` only call it.
"""

from __future__ import annotations

import dataclasses
import json
import logging
import math
import threading
import time
from typing import Any, Callable, Dict, List, Optional, Set, Tuple

import cv2
import numpy as np

from ..perception.geometry import CameraModel
from ..types import BaseRotation, CameraFrame, FaceFrame, HeadPose, HeadTrajectory, SoundDirection
from . import conversions as conv

LOGGER = logging.getLogger(__name__)

#: The driver's step: the world's state is at most this old when a service reads it.
STEP_S = 0.01
#: ALPeoplePerception's ids start here (they are not the face ids: only directions tie them).
FIRST_PERSON_ID = 16001
#: A voice heard by the stand-in's localiser is reported with this confidence.
VOICE_CONFIDENCE = 0.6
#: FaceDetected is set to [] once this many camera periods pass without a face.
FACE_LOST_PERIODS = 2.5


class Memory:
    """ALMemory's store: values with the robot-clock time of their insertion."""

    def __init__(self, clock: Callable[[], float]) -> None:
        self._clock = clock
        self._lock = threading.Lock()
        self._data: Dict[str, Tuple[Any, float]] = {}

    def insert(self, key: str, value: Any) -> None:
        with self._lock:
            self._data[key] = (value, self._clock())

    def get(self, key: str) -> Any:
        """The value; KeyError as ALMemory raises for a key never inserted."""
        with self._lock:
            if key not in self._data:
                raise KeyError(f"ALMemory::getData: key {key!r} does not exist")
            return self._data[key][0]

    def get_timestamped(self, key: str) -> Tuple[Any, float]:
        with self._lock:
            if key not in self._data:
                raise KeyError(f"ALMemory::getTimestamp: key {key!r} does not exist")
            return self._data[key]

    def keys(self) -> List[str]:
        with self._lock:
            return sorted(self._data)


class StandInWorld:
    """A :class:`~overt_attention.sim.world.SimWorld` run in real time from a thread, with ALMemory fed."""

    def __init__(self, world, *, start: bool = True) -> None:
        self.world = world
        self.lock = threading.RLock()
        self.moved = threading.Condition(self.lock)
        self.memory = Memory(time.time)
        self.camera_model: CameraModel = world.camera_model
        self.subscribed: Dict[str, Set[str]] = {"ALFaceDetection": set(), "ALPeoplePerception": set(),
                                                "ALGazeAnalysis": set(), "ALSoundLocalization": set()}
        self._wall0: Optional[float] = None
        self._stop = threading.Event()
        self._person_ids: Dict[str, int] = {}
        self._last_face_s = -math.inf
        self._faces_shown = False
        self._image_cache: Optional[Tuple[int, CameraFrame]] = None
        self._tick_hooks: List[Callable[[float], None]] = []
        self.errors: List[str] = []
        # No perception key exists before its extractor first writes it (a reader must cope).
        self._thread = threading.Thread(target=self._run, name="standin-world", daemon=True)
        self._thread.start()
        if start:
            self.start()

    # -- time ------------------------------------------------------------------------------------
    def start(self) -> None:
        """Start the scenario's clock now (before this the world stands at t = 0)."""
        with self.lock:
            if self._wall0 is None:
                self._wall0 = time.time()

    @property
    def started(self) -> bool:
        return self._wall0 is not None

    def sim_now(self) -> float:
        """The world's time: wall seconds since :meth:`start` (0 before it)."""
        return 0.0 if self._wall0 is None else max(0.0, time.time() - self._wall0)

    def robot_time(self, sim_s: float) -> float:
        """The robot-clock (wall) time of a simulation time."""
        wall0 = self._wall0 if self._wall0 is not None else time.time()
        return wall0 + sim_s

    def add_tick_hook(self, hook: Callable[[float], None]) -> None:
        """Call ``hook(sim_s)`` under the lock after every step (the awareness stand-in's behaviour)."""
        self._tick_hooks.append(hook)

    def _run(self) -> None:
        while not self._stop.wait(STEP_S):
            try:
                with self.lock:
                    self._step()
            except Exception as error:  # a dead driver would freeze the robot: report and go on
                LOGGER.exception("stand-in world step failed")
                self.errors.append(repr(error))

    def _step(self) -> None:
        if self._wall0 is None:
            return
        now = self.sim_now()
        self.world.step(now)
        self._deliver_faces(self.world.poll_faces(now), now)
        for direction in self.world.poll_sound(now):
            self._deliver_sound(direction)
        for hook in self._tick_hooks:
            hook(now)
        self.moved.notify_all()

    def close(self) -> None:
        self._stop.set()
        self._thread.join(timeout=2.0)
        with self.lock:
            self.world.close()

    # -- what the extractors write -----------------------------------------------------------------
    def _active(self, extractor: str) -> bool:
        return bool(self.subscribed[extractor])

    def _deliver_faces(self, frames: List[FaceFrame], now_s: float) -> None:
        for frame in frames:
            self._last_face_s = now_s
            self._write_faces(frame)
        period = self.world.camera_period_s
        if self._faces_shown and now_s - self._last_face_s > FACE_LOST_PERIODS * period:
            self._faces_shown = False
            if self._active("ALFaceDetection"):
                self.memory.insert(conv.FACE_DETECTED_KEY, [])
            if self._active("ALPeoplePerception"):
                self.memory.insert(conv.PEOPLE_DETECTED_KEY, [])
                self.memory.insert("PeoplePerception/VisiblePeopleList", [])

    def _write_faces(self, frame: FaceFrame) -> None:
        stamp = self.robot_time(frame.stamp_s)
        on_robot_clock = FaceFrame(stamp, frame.faces)
        self._faces_shown = True
        if self._active("ALFaceDetection"):
            self.memory.insert(conv.FACE_DETECTED_KEY, conv.face_detected_value(on_robot_clock, self.camera_model))
        if not self._active("ALPeoplePerception"):
            return
        ids = [self._person_id(face.label) for face in frame.faces]
        people = [dataclasses.replace(p, person_id=i)
                  for p, i in zip(conv.person_sightings(on_robot_clock, self.camera_model), ids)]
        self.memory.insert(conv.PEOPLE_DETECTED_KEY, conv.people_detected_value(people, stamp))
        self.memory.insert("PeoplePerception/VisiblePeopleList", ids)
        for person in people:
            self.memory.insert(f"PeoplePerception/Person/{person.person_id}/Distance", person.distance_m)
            if self._active("ALGazeAnalysis"):
                self.memory.insert(conv.looking_at_robot_key(person.person_id), 1 if person.looking_at_robot else 0)

    def _person_id(self, label: str) -> int:
        return self._person_ids.setdefault(label, FIRST_PERSON_ID + len(self._person_ids))

    def _deliver_sound(self, direction: SoundDirection) -> None:
        if not self._active("ALSoundLocalization"):
            return
        head = self.world.joint_state().pose
        on_robot_clock = SoundDirection(self.robot_time(direction.stamp_s), direction.azimuth_rad)
        self.memory.insert(conv.SOUND_LOCATED_KEY,
                           conv.sound_located_value(on_robot_clock, confidence=VOICE_CONFIDENCE, head=head))

    # -- the camera ------------------------------------------------------------------------------
    def image(self, width_px: int, height_px: int) -> CameraFrame:
        """The latest camera frame (rendered once per camera period), at the asked size, robot-clock stamp."""
        with self.lock:
            now = self.sim_now()
            self.world.step(now)
            index = int(now / self.world.camera_period_s)
            if self._image_cache is None or self._image_cache[0] != index:
                self._image_cache = (index, self.world.render())
            frame = self._image_cache[1]
        pixels = frame.pixels
        if (frame.width_px, frame.height_px) != (width_px, height_px):
            pixels = cv2.resize(pixels, (width_px, height_px), interpolation=cv2.INTER_AREA)
        return CameraFrame(self.robot_time(frame.stamp_s), np.ascontiguousarray(pixels))

    # -- motion ------------------------------------------------------------------------------------
    def head_pose(self) -> HeadPose:
        """The head now (at most one driver step old): read without the lock, as a sensor is."""
        return self.world.joint_state().pose

    def robot_pose(self):
        return self.world.robot_pose()

    def send_head(self, build: Callable[[float, HeadPose], HeadTrajectory]) -> HeadTrajectory:
        """Start a head trajectory built from (now, current pose) at once; returns it (times absolute)."""
        with self.lock:
            now = self.sim_now()
            self.world.step(now)
            trajectory = build(now, self.world.joint_state().pose)
            self.world.apply_head_goal(trajectory)
            self.moved.notify_all()
            return trajectory

    def stop_head(self) -> None:
        with self.lock:
            self.world.cancel_head(self.sim_now())
            self.moved.notify_all()

    def send_base(self, command: BaseRotation) -> None:
        with self.lock:
            self.world.apply_base_command(command, self.sim_now())
            self.moved.notify_all()

    def base_moving(self) -> bool:
        with self.lock:
            return self.world.base.is_moving()

    def wait(self, until: Callable[[], bool], timeout_s: float) -> bool:
        """Block the calling service thread until ``until()`` (checked after every step) or the timeout."""
        deadline = time.monotonic() + timeout_s
        with self.lock:
            while not until():
                left = deadline - time.monotonic()
                if left <= 0.0 or self._stop.is_set():
                    return False
                self.moved.wait(min(left, 0.1))
        return True

    # -- ground truth for the tests ---------------------------------------------------------------------
    def ground_truth_json(self) -> str:
        """The world's ground truth now (SI units, radians), as JSON."""
        with self.lock:
            truth = self.world.ground_truth(self.sim_now())
            data = dataclasses.asdict(truth)
            data["base_heading_unwrapped_rad"] = self.world.base.heading_unwrapped_rad
            data["base_commands"] = len(self.world.base.commands)
        data["started"] = self.started
        data["errors"] = list(self.errors)
        return json.dumps(data, default=_json_default)


def _json_default(value: Any) -> Any:
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    raise TypeError(f"not JSON serialisable: {type(value).__name__}")
