"""A stand-in NAOqi for the tests: a qi session on a loopback port with the robot's services.

ALMotion, ALMemory, ALVideoDevice, ALFaceDetection, ALPeoplePerception, ALGazeAnalysis,
ALSoundLocalization and ALBasicAwareness answer with the real API's names, arguments and data
layouts, driven by the simulator's world (:class:`~.standin_world.StandInWorld`), and record every
call. As on the robot, ``angleInterpolation`` and ``moveTo`` block until the motion ends (or a
newer command takes the joints over), extractors write to ALMemory only while subscribed, and
ALBasicAwareness moves the head itself while it is enabled and not paused. ``StandInWorld`` (not a
NAOqi service) gives the tests the ground truth and the recorded calls.

The session and the command are in :mod:`.standin_naoqi`.
"""

from __future__ import annotations

import collections
import json
import math
import threading
import time
from typing import Any, Deque, Dict, Tuple

from ..control.safety import PEPPER_HEAD_LIMITS
from ..types import HeadPose, HeadTrajectory, TrajectoryPoint
from . import conversions as conv
from . import require_qi
from .standin_world import StandInWorld

qi = require_qi()

#: Longest a blocking motion call waits (a stuck call must not hold a thread for ever).
MAX_BLOCK_S = 60.0
MAX_RECORDED_CALLS = 20000


class Recorder:
    """The calls every service received: (robot time, service, method, arguments)."""

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self.calls: Deque[Tuple[float, str, str, Any]] = collections.deque(maxlen=MAX_RECORDED_CALLS)

    def add(self, service: str, method: str, *args: Any) -> None:
        with self._lock:
            self.calls.append((time.time(), service, method, _plain(args)))

    def json(self, service: str) -> str:
        with self._lock:
            rows = [c for c in self.calls if not service or c[1] == service]
        return json.dumps([{"t": t, "service": s, "method": m, "args": a} for t, s, m, a in rows])


def _plain(value: Any) -> Any:
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if isinstance(value, (bytes, bytearray)):
        return f"<{len(value)} bytes>"
    return value


def _head_ramp(start_s: float, current: HeadPose, target: HeadPose, fraction: float) -> HeadTrajectory:
    """``setAngles``: a ramp to the target at ``fraction`` of the joints' top speed."""
    target = PEPPER_HEAD_LIMITS.clamp(target)
    limits = PEPPER_HEAD_LIMITS
    duration = max(abs(target.pitch_rad - current.pitch_rad) / (fraction * limits.pitch_vel_max_rad_s),
                   abs(target.yaw_rad - current.yaw_rad) / (fraction * limits.yaw_vel_max_rad_s), 0.02)
    return HeadTrajectory(start_s, (TrajectoryPoint(duration, target.pitch_rad, target.yaw_rad),))


@qi.multiThreaded()
class ALMotion:
    """Head joints, odometry and the base, as ALMotion serves them."""

    def __init__(self, world: StandInWorld, recorder: Recorder) -> None:
        self._world, self._rec = world, recorder
        self._head_task = 0
        self._base_task = 0
        self._awake = True

    @qi.nobind
    def take_head(self) -> int:
        self._head_task += 1
        return self._head_task

    @qi.bind(qi.List(qi.Float), [qi.Dynamic, qi.Bool])
    def getAngles(self, names, useSensors):  # noqa: N802
        self._rec.add("ALMotion", "getAngles", names, useSensors)
        pose = self._world.head_pose()
        names = ["HeadYaw", "HeadPitch"] if names in ("Head", ["Head"]) else ([names] if isinstance(names, str) else names)
        table = {"HeadYaw": pose.yaw_rad, "HeadPitch": pose.pitch_rad}
        if any(n not in table for n in names):
            raise RuntimeError(f"ALMotion.getAngles: the stand-in serves HeadYaw and HeadPitch only; got {names}")
        return [table[n] for n in names]

    @qi.bind(qi.Void, [qi.Dynamic, qi.Dynamic, qi.Dynamic, qi.Bool])
    def angleInterpolation(self, names, angleLists, timeLists, isAbsolute):  # noqa: N802
        self._rec.add("ALMotion", "angleInterpolation", names, angleLists, timeLists, isAbsolute)
        task = self.take_head()
        built = self._world.send_head(lambda now, pose: conv.trajectory_from_angle_interpolation(
            names, angleLists, timeLists, isAbsolute, now, pose))
        end_s = built.start_s + built.duration_s
        self._world.wait(lambda: self._head_task != task or self._world.sim_now() >= end_s, MAX_BLOCK_S)

    @qi.bind(qi.Void, [qi.List(qi.String)])
    def killTasksUsingResources(self, resourceNames):  # noqa: N802
        self._rec.add("ALMotion", "killTasksUsingResources", resourceNames)
        if any(name in ("HeadYaw", "HeadPitch", "Head") for name in resourceNames):
            self.take_head()
            self._world.stop_head()

    @qi.bind(qi.Void, [qi.Dynamic, qi.Dynamic, qi.Float])
    def setAngles(self, names, angles, fractionMaxSpeed):  # noqa: N802
        self._rec.add("ALMotion", "setAngles", names, angles, fractionMaxSpeed)
        if not 0.0 < fractionMaxSpeed <= 1.0:
            raise RuntimeError(f"ALMotion.setAngles: fractionMaxSpeed must be in (0, 1]; got {fractionMaxSpeed}")
        self.take_head()
        self._world.send_head(lambda now, pose: _head_ramp(now, pose, conv.pose_from_set_angles(names, angles, pose),
                                                           fractionMaxSpeed))

    @qi.bind(qi.List(qi.Float), [qi.Bool])
    def getRobotPosition(self, useSensors):  # noqa: N802
        self._rec.add("ALMotion", "getRobotPosition", useSensors)
        return conv.robot_position_from_pose(self._world.robot_pose())

    @qi.bind(qi.Void, [qi.Float, qi.Float, qi.Float])
    def moveTo(self, x, y, theta):  # noqa: N802
        self._rec.add("ALMotion", "moveTo", x, y, theta)
        self._base_task += 1
        task = self._base_task
        self._world.send_base(conv.base_from_call("moveTo", (x, y, theta)))
        self._world.wait(lambda: self._base_task != task or not self._world.base_moving(), MAX_BLOCK_S)

    @qi.bind(qi.Void, [qi.Float, qi.Float, qi.Float])
    def move(self, x, y, theta):
        self._rec.add("ALMotion", "move", x, y, theta)
        self._base_task += 1
        self._world.send_base(conv.base_from_call("move", (x, y, theta)))

    @qi.bind(qi.Void, [])
    def stopMove(self):  # noqa: N802
        self._rec.add("ALMotion", "stopMove")
        self._base_task += 1
        self._world.send_base(conv.base_from_call("stopMove", ()))

    @qi.bind(qi.Bool, [])
    def moveIsActive(self):  # noqa: N802
        return self._world.base_moving()

    @qi.bind(qi.Bool, [])
    def robotIsWakeUp(self):  # noqa: N802
        self._rec.add("ALMotion", "robotIsWakeUp")
        return self._awake

    @qi.bind(qi.Void, [])
    def wakeUp(self):  # noqa: N802
        self._rec.add("ALMotion", "wakeUp")
        self._awake = True


@qi.multiThreaded()
class ALMemory:
    """Keys and their time stamps (robot clock)."""

    def __init__(self, world: StandInWorld, recorder: Recorder) -> None:
        self._world, self._rec = world, recorder

    @qi.bind(qi.Dynamic, [qi.String])
    def getData(self, key):  # noqa: N802
        self._rec.add("ALMemory", "getData", key)
        return self._world.memory.get(key)

    @qi.bind(qi.List(qi.Dynamic), [qi.List(qi.String)])
    def getListData(self, keys):  # noqa: N802
        self._rec.add("ALMemory", "getListData", keys)
        return [self._world.memory.get(key) for key in keys]  # a missing key fails the call, as getData

    @qi.bind(qi.Void, [qi.String, qi.Dynamic])
    def insertData(self, key, value):  # noqa: N802
        self._rec.add("ALMemory", "insertData", key, value)
        self._world.memory.insert(key, value)

    @qi.bind(qi.List(qi.Dynamic), [qi.String])
    def getTimestamp(self, key):  # noqa: N802
        self._rec.add("ALMemory", "getTimestamp", key)
        value, stamp = self._world.memory.get_timestamped(key)
        seconds, micro = conv.stamp_to_naoqi(stamp)
        return [value, seconds, micro]

    @qi.bind(qi.List(qi.String), [])
    def getDataListName(self):  # noqa: N802
        return self._world.memory.keys()


@qi.multiThreaded()
class ALVideoDevice:
    """Camera subscriptions and images in ALImage containers."""

    def __init__(self, world: StandInWorld, recorder: Recorder) -> None:
        self._world, self._rec = world, recorder
        self._subscribers: Dict[str, Tuple[int, int, int]] = {}
        self._lock = threading.Lock()

    @qi.bind(qi.String, [qi.String, qi.Int32, qi.Int32, qi.Int32, qi.Int32])
    def subscribeCamera(self, name, cameraIndex, resolution, colorSpace, fps):  # noqa: N802
        self._rec.add("ALVideoDevice", "subscribeCamera", name, cameraIndex, resolution, colorSpace, fps)
        if cameraIndex != 0:
            raise RuntimeError(f"ALVideoDevice.subscribeCamera: the stand-in has the top camera (0) only; got {cameraIndex}")
        if resolution not in conv.RESOLUTIONS:
            raise RuntimeError(f"ALVideoDevice.subscribeCamera: unknown resolution {resolution}")
        with self._lock:
            handle, n = name, 0
            while handle in self._subscribers:  # the real device appends _N to a name in use
                n += 1
                handle = f"{name}_{n}"
            self._subscribers[handle] = (cameraIndex, resolution, colorSpace)
        return handle

    #: The ALImage container's layout; its data a raw buffer (bytes to a Python client).
    @qi.bind("(iiiiiiriffff)", [qi.String])
    def getImageRemote(self, handle):  # noqa: N802
        self._rec.add("ALVideoDevice", "getImageRemote", handle)
        with self._lock:
            if handle not in self._subscribers:
                raise RuntimeError(f"ALVideoDevice.getImageRemote: no subscriber {handle!r}")
            camera, resolution, space = self._subscribers[handle]
        width, height = conv.RESOLUTIONS[resolution]
        frame = self._world.image(width, height)
        model = type(self._world.camera_model).from_fov(
            width, height, math.degrees(self._world.camera_model.hfov_rad), math.degrees(self._world.camera_model.vfov_rad))
        return conv.image_container(frame, model, colour_space=space, camera_id=camera)

    @qi.bind(qi.Bool, [qi.String])
    def releaseImage(self, handle):  # noqa: N802
        return True

    @qi.bind(qi.Bool, [qi.String])
    def unsubscribe(self, handle):
        self._rec.add("ALVideoDevice", "unsubscribe", handle)
        with self._lock:
            return self._subscribers.pop(handle, None) is not None


def _extractor(service_name: str):
    """An ALExtractor whose memory output runs only while it has subscribers."""

    @qi.multiThreaded()
    class Extractor:
        def __init__(self, world: StandInWorld, recorder: Recorder) -> None:
            self._world, self._rec = world, recorder

        @qi.bind(qi.Void, [qi.String, qi.Int32, qi.Float])
        def subscribe(self, name, period, precision):
            self._rec.add(service_name, "subscribe", name, period, precision)
            with self._world.lock:
                self._world.subscribed[service_name].add(name)

        @qi.bind(qi.Void, [qi.String])
        def unsubscribe(self, name):
            self._rec.add(service_name, "unsubscribe", name)
            with self._world.lock:
                self._world.subscribed[service_name].discard(name)

        @qi.bind(qi.List(qi.String), [])
        def getSubscribersInfo(self):  # noqa: N802
            return sorted(self._world.subscribed[service_name])

    Extractor.__name__ = service_name
    return Extractor


@qi.multiThreaded()
class ALFaceDetection(_extractor("ALFaceDetection")):
    """Face detection; its own head tracking (which would fight for the head) starts off, as on the robot."""

    def __init__(self, world: StandInWorld, recorder: Recorder) -> None:
        super().__init__(world, recorder)
        self._tracking = False

    @qi.bind(qi.Bool, [])
    def isTrackingEnabled(self):  # noqa: N802
        self._rec.add("ALFaceDetection", "isTrackingEnabled")
        return self._tracking

    @qi.bind(qi.Void, [qi.Bool])
    def setTrackingEnabled(self, enabled):  # noqa: N802
        self._rec.add("ALFaceDetection", "setTrackingEnabled", enabled)
        self._tracking = bool(enabled)
ALPeoplePerception = _extractor("ALPeoplePerception")
ALGazeAnalysis = _extractor("ALGazeAnalysis")


@qi.multiThreaded()
class ALSoundLocalization:
    """Sound localisation: ``subscribe(name)`` starts it, ``setParameter`` tunes it."""

    def __init__(self, world: StandInWorld, recorder: Recorder) -> None:
        self._world, self._rec = world, recorder
        self.parameters: Dict[str, float] = {"Sensitivity": 0.9, "EnergyComputation": 1.0}

    @qi.bind(qi.Void, [qi.String])
    def subscribe(self, name):
        self._rec.add("ALSoundLocalization", "subscribe", name)
        with self._world.lock:
            self._world.subscribed["ALSoundLocalization"].add(name)

    @qi.bind(qi.Void, [qi.String])
    def unsubscribe(self, name):
        self._rec.add("ALSoundLocalization", "unsubscribe", name)
        with self._world.lock:
            self._world.subscribed["ALSoundLocalization"].discard(name)

    @qi.bind(qi.Void, [qi.String, qi.Float])
    def setParameter(self, name, value):  # noqa: N802
        self._rec.add("ALSoundLocalization", "setParameter", name, value)
        if name not in self.parameters:
            raise RuntimeError(f"ALSoundLocalization.setParameter: unknown parameter {name!r}")
        self.parameters[name] = float(value)
