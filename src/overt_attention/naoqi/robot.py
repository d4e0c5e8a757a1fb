"""The robot side of the NAOqi shell: its services read into the core's types, and commands sent.

Why a reader thread: every NAOqi read is a round trip, so none happens in the control tick.
Reader threads (supervised: nothing they meet ends them) poll the head, odometry and ALMemory's
perception keys (one ``getListData`` call) at the input rate and the camera at the image rate,
convert through :mod:`.conversions` and hand each new value to the shared input store (checked
by the shared validator, the last good value kept); the tick only takes a snapshot. Commands are
sent asynchronously (``angleInterpolation`` and ``moveTo`` block on the robot until their motion
ends), so nothing the robot does can stop the loop.
"""

from __future__ import annotations

import logging
import math
import time
from dataclasses import dataclass
from typing import Callable, Dict, List, Optional, Tuple

from ..perception.geometry import CAMERAS, CameraModel
from ..runtime.inputs import InputStore
from ..runtime.loop import SupervisedThread
from ..types import Action, CameraFrame, FaceFrame, HeadPose, HeadTrajectory, SoundDirection
from . import conversions as conv

LOGGER = logging.getLogger(__name__)

SUBSCRIBER = "OvertAttention"
CLOCK_PROBE_KEY = "OvertAttention/ClockProbe"
#: A robot stamp mapped further than this from its arrival is not trusted (another clock).
MAX_STAMP_GAP_S = 2.0
HEAD_ROLES = ("joints", "pose")
CENTRE_TIMEOUT_S = 3.0


@dataclass(frozen=True)
class NaoqiSettings:
    """What the NAOqi shell needs beyond the core's configuration."""

    url: str
    listen: str = "tcp://127.0.0.1:0"
    width_px: int = 320
    height_px: int = 240
    camera_fps: int = 15
    input_rate_hz: float = 50.0
    image_rate_hz: float = 10.0
    head_command: str = "interpolation"  # interpolation (angleInterpolation) or stream (setAngles)
    stream_speed_fraction: float = 1.0
    min_sound_confidence: float = 0.3
    extractor_period_ms: int = 100

    def problems(self) -> List[str]:
        found = []
        try:
            conv.resolution_index(self.width_px, self.height_px)
        except ValueError as error:
            found.append(str(error))
        if self.head_command not in ("interpolation", "stream"):
            found.append(f"head command must be interpolation or stream; got {self.head_command!r}")
        for name in ("input_rate_hz", "image_rate_hz"):
            if not 0.5 <= getattr(self, name) <= 200.0:
                found.append(f"{name} must be in [0.5, 200]; got {getattr(self, name)}")
        if not 0.0 < self.stream_speed_fraction <= 1.0:
            found.append(f"stream speed fraction must be in (0, 1]; got {self.stream_speed_fraction}")
        return found


class ClockMap:
    """Robot-clock stamps onto the shell's clock: ``local = robot + offset_s``.

    Measured with ALMemory: a key is inserted and its insertion time read back with
    ``getTimestamp``; the insertion happened between the call's send and its answer, so the
    probe with the shortest round trip bounds the offset best (± half that round trip).
    """

    def __init__(self, clock: Callable[[], float]) -> None:
        self._clock = clock
        self.offset_s: Optional[float] = None
        self.uncertainty_s = math.inf

    def measure(self, memory, probes: int = 5) -> None:
        best: Optional[Tuple[float, float]] = None
        for n in range(probes):
            sent = self._clock()
            memory.insertData(CLOCK_PROBE_KEY, n)
            _value, seconds, micro = memory.getTimestamp(CLOCK_PROBE_KEY)
            back = self._clock()
            offset = 0.5 * (sent + back) - conv.stamp_from_naoqi([seconds, micro])
            if best is None or back - sent < best[1]:
                best = (offset, back - sent)
        assert best is not None
        self.offset_s, self.uncertainty_s = best[0], 0.5 * best[1]


#: The services the shell can do without, and what is missing then.
OPTIONAL_EXTRACTORS = {
    "ALFaceDetection": "no faces", "ALPeoplePerception": "faces without distance",
    "ALGazeAnalysis": "faces without mutual gaze", "ALSoundLocalization": "no voices",
}


def _optional_service(session, name: str, without: str):
    """The service, or None with a warning saying what is missing without it."""
    try:
        return session.service(name)
    except RuntimeError as error:
        LOGGER.warning("%s is not available (%s): %s", name, error, without)
        return None


class NaoqiRobot:
    """Reads the robot into the latest percepts and sends the core's decisions to ALMotion."""

    def __init__(self, session, settings: NaoqiSettings, *, camera: str, projection: str, inputs: InputStore,
                 latencies_s: Tuple[float, float], clock: Callable[[], float] = time.monotonic,
                 on_percept: Optional[Callable[[], None]] = None) -> None:
        """``latencies_s``: (face, sound) capture-to-message time used when a stamp cannot be trusted
        (``faceDetectionLatency``, ``soundDetectionLatency``)."""
        self.settings = settings
        self._face_latency_s, self._sound_latency_s = latencies_s
        self.inputs = inputs
        self.clock = clock
        self.model = CameraModel.for_camera(CAMERAS[camera], settings.width_px, settings.height_px, projection=projection)
        self.motion = session.service("ALMotion")
        self.memory = session.service("ALMemory")
        self.video = _optional_service(session, "ALVideoDevice", "no camera images (scanning waits for them)")
        found = {name: _optional_service(session, name, why) for name, why in OPTIONAL_EXTRACTORS.items()}
        self.extractors = {name: service for name, service in found.items() if service is not None}
        self.awareness = _optional_service(session, "ALBasicAwareness", "nothing to pause")
        self.clock_map = ClockMap(clock)
        self._stopping = False
        self.threads: List[SupervisedThread] = []
        self._raw_stamps: Dict[str, object] = {}
        self._on_percept = on_percept
        self._camera_handle: Optional[str] = None
        self._awareness_paused_by_us = False
        self._face_tracking_was_on = False
        self._stamp_warned = False
        self._stream: Optional[HeadTrajectory] = None
        self._raw_sound_stamp = math.nan
        self._fov_checked = False

    # -- start and stop ------------------------------------------------------------------------------
    def start(self) -> None:
        """Pause ALBasicAwareness, subscribe the extractors and the camera, measure the clock, read."""
        self._pause_awareness()
        s = self.settings
        for name, extractor in self.extractors.items():
            if name == "ALSoundLocalization":
                extractor.subscribe(SUBSCRIBER)
            else:
                extractor.subscribe(SUBSCRIBER, s.extractor_period_ms, 0.0)
        if self.video is not None:
            self._camera_handle = self.video.subscribeCamera(
                SUBSCRIBER, 0, conv.resolution_index(s.width_px, s.height_px), conv.RGB_COLOUR_SPACE, s.camera_fps)
        self.clock_map.measure(self.memory)
        LOGGER.info("robot clock offset %.6f s (+/- %.1f ms)", self.clock_map.offset_s, 1e3 * self.clock_map.uncertainty_s)
        if not self.motion.robotIsWakeUp():
            LOGGER.error("the robot is resting (stiffness off): it will not move until woken up (ALMotion.wakeUp)")
        readers = [("robot-inputs", self.poll_inputs, s.input_rate_hz)]
        if self.video is not None:
            readers.append(("robot-camera", self.poll_camera, s.image_rate_hz))
        for name, body, rate in readers:
            self.threads.append(SupervisedThread(name, _paced(body, 1.0 / rate), lambda: self._stopping, LOGGER))

    def _pause_awareness(self) -> None:
        """Nobody else drives the head: ALBasicAwareness paused, ALFaceDetection's own tracking off."""
        if self.awareness is not None and self.awareness.isEnabled() and not self.awareness.isAwarenessPaused():
            self.awareness.pauseAwareness()
            self._awareness_paused_by_us = True
            LOGGER.info("ALBasicAwareness paused while overt attention drives the head")
        faces = self.extractors.get("ALFaceDetection")
        if faces is not None and faces.isTrackingEnabled():
            faces.setTrackingEnabled(False)
            self._face_tracking_was_on = True
            LOGGER.info("ALFaceDetection's head tracking turned off while overt attention drives the head")

    def stop(self, centre: Optional[HeadTrajectory]) -> None:
        """Stop reading, stop the base, centre the head (waits at most a few seconds), restore awareness."""
        self._stopping = True
        for thread in self.threads:
            thread.join(2.0)
        steps: List[Tuple[str, Callable[[], object]]] = [("stop the base", self.motion.stopMove)]
        if centre is not None:
            steps.append(("centre the head", lambda: self._centre(centre)))
        steps += [(f"unsubscribe {name}", lambda e=extractor: e.unsubscribe(SUBSCRIBER)) for name, extractor in self.extractors.items()]
        if self.video is not None and self._camera_handle is not None:
            steps.append(("unsubscribe the camera", lambda: self.video.unsubscribe(self._camera_handle)))
        if self._face_tracking_was_on:
            steps.append(("turn ALFaceDetection's tracking on again",
                          lambda: self.extractors["ALFaceDetection"].setTrackingEnabled(True)))
        if self.awareness is not None and self._awareness_paused_by_us:
            steps.append(("resume ALBasicAwareness", self.awareness.resumeAwareness))
        for what, step in steps:
            try:
                step()
            except Exception as error:  # noqa: BLE001 - every step is tried, whatever failed before
                LOGGER.error("on exit, could not %s: %s", what, error)

    def _centre(self, centre: HeadTrajectory) -> None:
        """Centre with one ``angleInterpolation`` (whatever the head command), waiting for it a while."""
        args = conv.angle_interpolation_args(centre, self.clock())
        if args is not None:
            self.motion.angleInterpolation(*args, _async=True).value(int(CENTRE_TIMEOUT_S * 1000))

    # -- inputs ----------------------------------------------------------------------------------------
    def _accept(self, role: str, raw_stamp: object, convert: Callable[[], object], check) -> bool:
        """Store a new value through the shared input store; a value read again only counts as read."""
        if raw_stamp is not None and self._raw_stamps.get(role) == raw_stamp:
            self.inputs.health.input_received(role, time.monotonic())
            return False
        self._raw_stamps[role] = raw_stamp
        return self.inputs.accept(role, lambda _arrived_s: convert(), check)  # stamped by NAOqi's own times

    def poll_inputs(self) -> None:
        """One round of the head, odometry and perception keys: three calls in flight at once."""
        validator = self.inputs.validator
        sent = self.clock()
        angles = self.motion.getAngles(conv.HEAD_JOINTS, True, _async=True)
        position = self.motion.getRobotPosition(True, _async=True)
        keys = self.memory.getListData([conv.FACE_DETECTED_KEY, conv.PEOPLE_DETECTED_KEY, conv.SOUND_LOCATED_KEY],
                                       _async=True)
        joint_values = angles.value()
        stamp = 0.5 * (sent + self.clock())
        self._accept("JointStates", None, lambda: conv.joints_from_angles(joint_values, stamp), validator.joints)
        pose_values = position.value()
        stamp = 0.5 * (sent + self.clock())
        self._accept("RobotPose", None, lambda: conv.pose_from_robot_position(pose_values, stamp), validator.pose)
        try:
            values = list(keys.value())
        except RuntimeError:  # a key not written yet fails the whole list: each key alone then
            values = self._read_keys([conv.FACE_DETECTED_KEY, conv.PEOPLE_DETECTED_KEY, conv.SOUND_LOCATED_KEY])
        self._poll_perception(values)

    def _poll_perception(self, values: list) -> None:
        faces_value, people_value, sound_value = values
        arrival = self.clock()
        validator = self.inputs.validator
        new = self._accept("FaceDetection", _raw_stamp(faces_value),
                           lambda: self._faces(faces_value, people_value, arrival), validator.faces)
        new = self._accept("SoundLocalization", _raw_stamp(sound_value),
                           lambda: self._sound(sound_value, arrival), validator.sound) or new
        if new and self._on_percept is not None:
            self._on_percept()

    def _faces(self, faces_value, people_value, arrival_s: float) -> Optional[FaceFrame]:
        people = conv.people_from_people_detected(people_value)
        if people:
            gaze = self._read_keys([conv.looking_at_robot_key(p.person_id) for p in people])
            people = tuple(conv.PersonSighting(p.person_id, p.distance_m, p.pitch_rad, p.yaw_rad, bool(g))
                           for p, g in zip(people, gaze))
        faces = conv.faces_from_face_detected(faces_value, self.model, offset_s=self._offset(), people=people)
        if faces is None:
            return None
        return FaceFrame(self._trusted(faces.stamp_s, arrival_s, self._face_latency_s), faces.faces)

    def _sound(self, sound_value, arrival_s: float) -> Optional[SoundDirection]:
        sound = conv.sound_from_sound_located(sound_value, offset_s=self._offset(),
                                              min_confidence=self.settings.min_sound_confidence)
        if sound is None:
            return None
        return SoundDirection(self._trusted(sound.stamp_s, arrival_s, self._sound_latency_s),
                              sound.azimuth_rad)

    def _read_keys(self, keys: List[str]) -> list:
        """ALMemory values in one call; a key not (yet) there reads as None, not as a failed round.

        ``getListData`` refuses the whole list when one key is missing (an extractor that has not
        written yet), so then each key is read on its own.
        """
        try:
            return list(self.memory.getListData(keys))
        except RuntimeError:
            values = []
            for key in keys:
                try:
                    values.append(self.memory.getData(key))
                except RuntimeError:
                    values.append(None)
            return values

    def _offset(self) -> float:
        return self.clock_map.offset_s or 0.0

    def _trusted(self, stamp_s: float, arrival_s: float, latency_s: float) -> float:
        """The mapped capture time, or arrival minus the configured latency when the robot's clock disagrees."""
        if arrival_s - MAX_STAMP_GAP_S <= stamp_s <= arrival_s + 0.05:
            return stamp_s
        if not self._stamp_warned:
            self._stamp_warned = True
            LOGGER.warning("a robot stamp maps %.3f s from its arrival: percepts are dated by arrival minus "
                           "their latency instead", stamp_s - arrival_s)
        return arrival_s - latency_s

    def poll_camera(self) -> None:
        container = self.video.getImageRemote(self._camera_handle)
        arrival = self.clock()
        if not self._fov_checked:
            self._fov_checked = True
            self._check_field_of_view(container)
        raw = tuple(container[4:6]) if container is not None and len(container) > 6 else None

        def convert() -> CameraFrame:
            frame = conv.image_from_container(container, offset_s=self._offset())
            return CameraFrame(self._trusted(frame.stamp_s, arrival, 0.0), frame.pixels)

        self._accept("Camera", raw, convert, self.inputs.validator.image)

    def _check_field_of_view(self, container) -> None:
        """Warn once when the camera reports another field of view than the configured camera's."""
        if len(container) < 12:
            return
        hfov_deg = abs(math.degrees(float(container[8]) - float(container[10])))
        vfov_deg = abs(math.degrees(float(container[11]) - float(container[9])))
        expected = (math.degrees(self.model.hfov_rad), math.degrees(self.model.vfov_rad))
        if abs(hfov_deg - expected[0]) > 1.0 or abs(vfov_deg - expected[1]) > 1.0:
            LOGGER.warning("the camera reports a %.1f x %.1f deg field of view; the configured camera has %.1f x %.1f deg: "
                           "faces and images are converted with the configured one", hfov_deg, vfov_deg, *expected)

    def latest(self, role: str):
        return self.inputs.latest(role)

    # -- commands --------------------------------------------------------------------------------------
    def act(self, decision: Action, now_s: float) -> None:
        """Send what the tick decided: cancel, the head goal, the base command (never waits)."""
        if decision.cancel_head and decision.head is None:
            self._stream = None
            self.motion.killTasksUsingResources(conv.HEAD_JOINTS, _async=True)
        if decision.head is not None:
            self._send_head(decision.head, self.clock())
        elif self._stream is not None:
            self._stream_step(self.clock())
        if decision.base is not None:
            method, args = conv.base_call(decision.base)
            getattr(self.motion, method)(*args, _async=True)

    def _send_head(self, trajectory: HeadTrajectory, now_s: float):
        if self.settings.head_command == "stream":
            self._stream = trajectory
            return self._stream_step(now_s)
        args = conv.angle_interpolation_args(trajectory, now_s)
        if args is None:
            return None
        return self.motion.angleInterpolation(*args, _async=True)

    def _stream_step(self, now_s: float):
        """``setAngles`` towards where the trajectory will be one input period from now."""
        trajectory = self._stream
        if trajectory is None:
            return None
        t = now_s + 1.0 / self.settings.input_rate_hz - trajectory.start_s
        if t >= trajectory.duration_s:
            self._stream = None
        pose = _pose_at(trajectory, t)
        names, angles, fraction = conv.set_angles_args(pose, self.settings.stream_speed_fraction)
        return self.motion.setAngles(names, angles, fraction, _async=True)


def _raw_stamp(value) -> object:
    """A perception value's own time stamp (to tell a new value from one read again); None if it has none."""
    try:
        return tuple(value[0]) if value else None
    except TypeError:
        return None


def _paced(body: Callable[[], None], period_s: float) -> Callable[[], None]:
    """An iteration that runs ``body`` once per ``period_s`` (for a supervised reader thread)."""
    next_s = [time.monotonic()]

    def iteration() -> None:
        next_s[0] = max(next_s[0] + period_s, time.monotonic())
        try:
            body()
        finally:
            time.sleep(max(0.0, next_s[0] - time.monotonic()))

    return iteration


def _pose_at(trajectory: HeadTrajectory, t_s: float) -> HeadPose:
    """The trajectory's pose ``t_s`` after its start, linear between its points (held after the end)."""
    points = trajectory.points
    if t_s >= points[-1].time_from_start_s:
        return trajectory.final
    previous = None
    for point in points:
        if point.time_from_start_s >= t_s:
            if previous is None:
                return HeadPose(point.pitch_rad, point.yaw_rad)
            span = point.time_from_start_s - previous.time_from_start_s
            w = (t_s - previous.time_from_start_s) / span if span > 0 else 1.0
            return HeadPose(previous.pitch_rad + w * (point.pitch_rad - previous.pitch_rad),
                            previous.yaw_rad + w * (point.yaw_rad - previous.yaw_rad))
        previous = point
    return trajectory.final
