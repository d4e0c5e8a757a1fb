"""Every conversion between NAOqi's data and the core's types, as pure functions (no ``qi`` import).

Units and conventions change here and nowhere else. NAOqi already speaks radians, metres and
Pepper's joint signs (HeadYaw positive left, HeadPitch positive down), so most of the work is in
the layouts:

* ``FaceDetected`` (ALFaceDetection, in ALMemory): ``[TimeStamp, [FaceInfo..., TimeFilteredRecoInfo],
  CameraPose_InTorsoFrame, CameraPose_InRobotFrame, Camera_Id]`` with ``TimeStamp = [s, us]``,
  ``FaceInfo = [ShapeInfo, ExtraInfo]``, ``ShapeInfo = [0, alpha, beta, sizeX, sizeY]``: the face
  centre as camera angles (alpha about z, positive to the left; beta about y, positive down) and
  its angular size, all radians. The core's faces are pixels of the camera image, so the angles
  go through the camera model (and back, for the stand-in).
* ``PeoplePerception/PeopleDetected`` (ALPeoplePerception): ``[TimeStamp, [PersonData...],
  CameraPose_InTorsoFrame, CameraPose_InRobotFrame, Camera_Id]`` with ``PersonData = [Id,
  DistanceToCamera, PitchAngleInImage, YawAngleInImage]``; ALGazeAnalysis writes
  ``PeoplePerception/Person/<Id>/IsLookingAtRobot``. A person is tied to a face by their angles.
* ``ALSoundLocalization/SoundLocated``: ``[[s, us], [azimuth, elevation, confidence, energy],
  HeadPosition6D_InTorso, HeadPosition6D_InRobot]``; the azimuth is relative to the head, positive
  to the left.
* ``ALVideoDevice.getImageRemote``: ``[width, height, layers, colourSpace, s, us, data, cameraId,
  leftAngle, topAngle, rightAngle, bottomAngle]``.
* ``ALMotion.getRobotPosition(useSensors)``: ``[x, y, theta]`` in the odometry (world) frame.
* ``ALMotion.angleInterpolation(names, angleLists, timeLists, isAbsolute)`` with times in seconds
  from the call, strictly increasing and > 0; ``setAngles(names, angles, fractionMaxSpeed)``;
  ``moveTo(x, y, theta)`` (a displacement in the robot frame) and ``move(x, y, theta)`` (velocities).

Robot time stamps are seconds on the robot's clock; ``offset_s`` (local = robot + offset) maps them
onto the shell's clock.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Dict, List, Mapping, Optional, Sequence, Tuple

import numpy as np

from ..perception.geometry import CameraModel
from ..types import (
    BaseRotation, CameraFrame, Face, FaceFrame, HeadPose, HeadTrajectory, JointStateSample, RobotPose,
    SoundDirection, TrajectoryPoint,
)

#: Joint order of every head call: the same order as the ROS shell's head goals.
HEAD_JOINTS = ["HeadPitch", "HeadYaw"]

FACE_DETECTED_KEY = "FaceDetected"
PEOPLE_DETECTED_KEY = "PeoplePerception/PeopleDetected"
SOUND_LOCATED_KEY = "ALSoundLocalization/SoundLocated"


def looking_at_robot_key(person_id: int) -> str:
    """The ALMemory key ALGazeAnalysis writes for one person."""
    return f"PeoplePerception/Person/{int(person_id)}/IsLookingAtRobot"


#: ALVideoDevice resolution indices and their sizes (kQQQQVGA ... k4VGA).
RESOLUTIONS: Dict[int, Tuple[int, int]] = {
    8: (40, 30), 7: (80, 60), 0: (160, 120), 1: (320, 240), 2: (640, 480), 3: (1280, 960),
}
#: ALVideoDevice colour spaces this shell reads: kYuvColorSpace (Y only), kRGBColorSpace, kBGRColorSpace.
Y_COLOUR_SPACE, RGB_COLOUR_SPACE, BGR_COLOUR_SPACE = 0, 11, 13
_LAYERS = {Y_COLOUR_SPACE: 1, RGB_COLOUR_SPACE: 3, BGR_COLOUR_SPACE: 3}


def resolution_index(width_px: int, height_px: int) -> int:
    """The ALVideoDevice resolution index of a size; ValueError naming the sizes there are."""
    for index, size in RESOLUTIONS.items():
        if size == (int(width_px), int(height_px)):
            return index
    sizes = ", ".join(f"{w}x{h}" for w, h in sorted(RESOLUTIONS.values()))
    raise ValueError(f"ALVideoDevice has no {width_px}x{height_px} resolution; it has {sizes}")


# -- time ------------------------------------------------------------------------------------------


def stamp_from_naoqi(value: Sequence) -> float:
    """Seconds from NAOqi's ``[seconds, microseconds]``; ValueError for anything else."""
    if len(value) != 2:
        raise ValueError(f"a NAOqi time stamp is [seconds, microseconds]; got {value!r}")
    seconds, micro = float(value[0]), float(value[1])
    if not (math.isfinite(seconds) and math.isfinite(micro)):
        raise ValueError(f"non-finite time stamp {value!r}")
    return seconds + micro * 1e-6


def stamp_to_naoqi(stamp_s: float) -> List[int]:
    seconds = int(math.floor(stamp_s))
    micro = int(round((stamp_s - seconds) * 1e6))
    if micro >= 1_000_000:
        seconds, micro = seconds + 1, micro - 1_000_000
    return [seconds, micro]


# -- joints, odometry --------------------------------------------------------------------------------


def joints_from_angles(angles: Sequence[float], stamp_s: float) -> Optional[JointStateSample]:
    """The head from ``ALMotion.getAngles(HEAD_JOINTS, True)``; None when malformed or not finite."""
    if len(angles) != len(HEAD_JOINTS):
        return None
    pitch, yaw = float(angles[0]), float(angles[1])
    if not (math.isfinite(pitch) and math.isfinite(yaw)):
        return None
    return JointStateSample(stamp_s, pitch, yaw)


def angles_from_joints(sample: JointStateSample) -> List[float]:
    return [sample.pitch_rad, sample.yaw_rad]


def pose_from_robot_position(position: Sequence[float], stamp_s: float) -> Optional[RobotPose]:
    """The base pose from ``getRobotPosition``: metres and radians already, nothing to rescale."""
    if len(position) != 3 or not all(math.isfinite(float(v)) for v in position):
        return None
    return RobotPose(stamp_s, float(position[0]), float(position[1]), float(position[2]))


def robot_position_from_pose(pose: RobotPose) -> List[float]:
    return [pose.x_m, pose.y_m, pose.theta_rad]


# -- faces and people --------------------------------------------------------------------------------


@dataclass(frozen=True)
class PersonSighting:
    """One ALPeoplePerception person: where in the image (radians) and how far (metres)."""

    person_id: int
    distance_m: float
    pitch_rad: float
    yaw_rad: float
    looking_at_robot: bool = False


def people_from_people_detected(value) -> Tuple[PersonSighting, ...]:
    """People from ``PeoplePerception/PeopleDetected`` (an empty value: nobody)."""
    if not value or len(value) < 2:
        return ()
    people = []
    for entry in value[1]:
        try:
            person = PersonSighting(int(entry[0]), float(entry[1]), float(entry[2]), float(entry[3]))
        except (TypeError, ValueError, IndexError):
            continue
        if all(math.isfinite(v) for v in (person.distance_m, person.pitch_rad, person.yaw_rad)):
            people.append(person)
    return tuple(people)


def people_detected_value(people: Sequence[PersonSighting], stamp_s: float, camera_id: int = 0) -> list:
    """The inverse of :func:`people_from_people_detected` (camera poses zero: not modelled)."""
    data = [[p.person_id, p.distance_m, p.pitch_rad, p.yaw_rad] for p in people]
    return [stamp_to_naoqi(stamp_s), data, [0.0] * 6, [0.0] * 6, camera_id]


def face_angles_to_pixel(model: CameraModel, alpha_rad: float, beta_rad: float) -> Tuple[float, float]:
    """The pixel of the ray at camera angles (alpha left, beta down), in the core's pixel convention.

    NAOqi's ray is yawed by alpha, then pitched by beta (``Transform_from3DRotation(0, beta, alpha)``):
    the same parametrisation as the core's ``(dyaw, dpitch)`` from the optical axis.
    """
    x_px, y_px = model.angles_to_pixel(alpha_rad, beta_rad)
    return float(x_px), float(y_px)


def pixel_to_face_angles(model: CameraModel, x_px: float, y_px: float) -> Tuple[float, float]:
    dyaw, dpitch = model.pixel_to_angles(x_px, y_px)
    return float(dyaw), float(dpitch)


def _size_px(size_rad: float, focal_px: float) -> float:
    return 2.0 * focal_px * math.tan(size_rad / 2.0) if 0.0 < size_rad < math.pi else 0.0


def _size_rad(size_px: float, focal_px: float) -> float:
    return 2.0 * math.atan(size_px / (2.0 * focal_px)) if size_px > 0.0 else 0.0


def match_person(alpha_rad: float, beta_rad: float, people: Sequence[PersonSighting],
                 tolerance_rad: float) -> Optional[PersonSighting]:
    """The person seen nearest the face's direction, within ``tolerance_rad``; None otherwise."""
    best, best_gap = None, tolerance_rad
    for person in people:
        gap = math.hypot(person.yaw_rad - alpha_rad, person.pitch_rad - beta_rad)
        if gap <= best_gap:
            best, best_gap = person, gap
    return best


def faces_from_face_detected(value, model: CameraModel, *, offset_s: float = 0.0,
                             people: Sequence[PersonSighting] = (), match_tolerance_rad: float = math.radians(6.0),
                             ) -> Optional[FaceFrame]:
    """The core's faces from ``FaceDetected``; None for the empty value (no face) or a malformed one.

    Depth comes from the person matched by direction (their distance to the camera, projected on
    the optical axis), mutual gaze from their ``IsLookingAtRobot``; without a match both are unknown.
    """
    if not value or len(value) < 2 or not value[1]:
        return None
    try:
        stamp_s = stamp_from_naoqi(value[0]) + offset_s
    except (TypeError, ValueError):
        return None
    faces = []
    for info in value[1][:-1]:  # the last entry is Time_Filtered_Reco_Info
        face = _face_from_info(info, model, people, match_tolerance_rad)
        if face is not None:
            faces.append(face)
    return FaceFrame(stamp_s, tuple(faces)) if faces else None


def _face_from_info(info, model: CameraModel, people: Sequence[PersonSighting], tolerance_rad: float) -> Optional[Face]:
    try:
        shape, extra = info[0], info[1]
        alpha, beta, size_x, size_y = (float(v) for v in shape[1:5])
        face_id = int(extra[0]) if extra else -1
    except (TypeError, ValueError, IndexError):
        return None
    if not all(math.isfinite(v) for v in (alpha, beta, size_x, size_y)) or abs(alpha) >= math.pi / 2:
        return None
    x_px, y_px = face_angles_to_pixel(model, alpha, beta)
    person = match_person(alpha, beta, people, tolerance_rad)
    depth = 0.0
    if person is not None and person.distance_m > 0.0:
        depth = person.distance_m * math.cos(alpha) * math.cos(beta)
    return Face(label=str(face_id), x_px=x_px, y_px=y_px, depth_m=depth,
                width_px=_size_px(size_x, model.fx_px), height_px=_size_px(size_y, model.fy_px),
                mutual_gaze=bool(person.looking_at_robot) if person is not None else False)


def face_detected_value(frame: FaceFrame, model: CameraModel, *, offset_s: float = 0.0, camera_id: int = 0) -> list:
    """The inverse of :func:`faces_from_face_detected`: what ALFaceDetection writes for these faces."""
    infos: list = []
    for face in frame.faces:
        alpha, beta = pixel_to_face_angles(model, face.x_px, face.y_px)
        shape = [0, alpha, beta, _size_rad(face.width_px, model.fx_px), _size_rad(face.height_px, model.fy_px)]
        infos.append([shape, [_face_id(face.label), 0.0, "", [0.0] * 7, [0.0] * 7, [0.0] * 7, [0.0] * 7,
                              [0.0] * 8, [0.0] * 8]])
    infos.append([])  # Time_Filtered_Reco_Info: nothing recognised
    return [stamp_to_naoqi(frame.stamp_s - offset_s), infos, [0.0] * 6, [0.0] * 6, camera_id]


def _face_id(label: str) -> int:
    try:
        return int(label)
    except ValueError:
        return sum(ord(c) for c in label)


def person_sightings(frame: FaceFrame, model: CameraModel, first_id: int = 1) -> Tuple[PersonSighting, ...]:
    """ALPeoplePerception's view of the faces of a frame (the stand-in's people, ids its own)."""
    people = []
    for index, face in enumerate(frame.faces):
        alpha, beta = pixel_to_face_angles(model, face.x_px, face.y_px)
        distance = face.depth_m / (math.cos(alpha) * math.cos(beta)) if face.depth_m > 0.0 else 0.0
        people.append(PersonSighting(first_id + index, distance, beta, alpha, face.mutual_gaze))
    return tuple(people)


# -- sound -------------------------------------------------------------------------------------------


def sound_from_sound_located(value, *, offset_s: float = 0.0, min_confidence: float = 0.0) -> Optional[SoundDirection]:
    """The voice's direction from ``SoundLocated``; None when empty, malformed or below ``min_confidence``."""
    try:
        stamp_s = stamp_from_naoqi(value[0]) + offset_s
        azimuth, _elevation, confidence = (float(v) for v in value[1][:3])
    except (TypeError, ValueError, IndexError):
        return None
    if not math.isfinite(azimuth) or not math.isfinite(confidence) or confidence < min_confidence:
        return None
    return SoundDirection(stamp_s, math.atan2(math.sin(azimuth), math.cos(azimuth)))


def sound_located_value(direction: SoundDirection, *, confidence: float, energy: float = 0.0,
                        head: Optional[HeadPose] = None, offset_s: float = 0.0) -> list:
    """The inverse of :func:`sound_from_sound_located` (elevation 0; head pose as wx, wy, wz angles)."""
    head_6d = [0.0, 0.0, 0.0, 0.0, head.pitch_rad, head.yaw_rad] if head is not None else [0.0] * 6
    return [stamp_to_naoqi(direction.stamp_s - offset_s), [direction.azimuth_rad, 0.0, float(confidence), float(energy)],
            head_6d, list(head_6d)]


# -- images ------------------------------------------------------------------------------------------


def image_from_container(container, *, offset_s: float = 0.0) -> CameraFrame:
    """An RGB (or grey) frame from ``getImageRemote``'s container; ValueError when it cannot be read."""
    if container is None or len(container) < 7:
        raise ValueError("getImageRemote returned no image (is the camera subscribed?)")
    width, height, layers, space = (int(v) for v in container[:4])
    if space not in _LAYERS or layers != _LAYERS[space]:
        raise ValueError(f"colour space {space} with {layers} layers is not read; subscribe with 11 (RGB), 13 (BGR) or 0 (Y)")
    data = np.frombuffer(bytes(container[6]), dtype=np.uint8)
    if data.size != width * height * layers:
        raise ValueError(f"a {width}x{height}x{layers} image has {data.size} bytes")
    pixels = data.reshape(height, width, layers) if layers == 3 else data.reshape(height, width)
    if space == BGR_COLOUR_SPACE:
        pixels = pixels[:, :, ::-1]
    stamp_s = float(container[4]) + float(container[5]) * 1e-6 + offset_s
    return CameraFrame(stamp_s, np.ascontiguousarray(pixels))


def image_container(frame: CameraFrame, model: CameraModel, *, colour_space: int = RGB_COLOUR_SPACE,
                    camera_id: int = 0, offset_s: float = 0.0) -> list:
    """The inverse of :func:`image_from_container` (the four angles are the field of view's edges)."""
    pixels = frame.pixels
    if colour_space == BGR_COLOUR_SPACE:
        pixels = pixels[:, :, ::-1]
    elif colour_space == Y_COLOUR_SPACE and pixels.ndim == 3:
        pixels = pixels.mean(axis=2).astype(np.uint8)
    elif colour_space not in _LAYERS:
        raise ValueError(f"colour space {colour_space} is not produced; use 11 (RGB), 13 (BGR) or 0 (Y)")
    seconds, micro = stamp_to_naoqi(frame.stamp_s - offset_s)
    half_h, half_v = model.hfov_rad / 2.0, model.vfov_rad / 2.0
    return [frame.width_px, frame.height_px, _LAYERS[colour_space], colour_space, seconds, micro,
            np.ascontiguousarray(pixels, dtype=np.uint8).tobytes(), camera_id, half_h, -half_v, -half_h, half_v]


# -- head and base commands -----------------------------------------------------------------------------


def angle_interpolation_args(trajectory: HeadTrajectory, now_s: float) -> Optional[Tuple[List[str], List[List[float]], List[List[float]], bool]]:
    """``angleInterpolation`` arguments that follow ``trajectory`` from ``now_s`` on (absolute angles).

    The call's times count from its arrival, so points already past are dropped and the rest
    shifted; None when the trajectory has ended by ``now_s``.
    """
    elapsed = now_s - trajectory.start_s
    points = [p for p in trajectory.points if p.time_from_start_s - elapsed > 1e-3]
    if not points:
        return None
    times = [p.time_from_start_s - elapsed for p in points]
    return (list(HEAD_JOINTS), [[p.pitch_rad for p in points], [p.yaw_rad for p in points]], [times, list(times)], True)


def _joint_names(names) -> List[str]:
    """Joint names as ALMotion takes them: one name, a list, or the chain ``Head`` (HeadYaw, HeadPitch)."""
    names = [names] if isinstance(names, str) else list(names)
    return ["HeadYaw", "HeadPitch"] if names == ["Head"] else names


def trajectory_from_angle_interpolation(names: Sequence[str], angles: Sequence, times: Sequence, is_absolute: bool,
                                        start_s: float, current: HeadPose) -> HeadTrajectory:
    """What an ``angleInterpolation`` call asks of the head, as a trajectory starting at ``start_s``.

    Accepts a chain name ``"Head"`` (HeadYaw, HeadPitch) or joint names in any order, a single
    value or a list per joint, relative angles; joints not named hold where they are. ValueError
    for what ALMotion would refuse (unknown names, lengths that differ, times not increasing).
    """
    names = _joint_names(names)
    if not names or any(n not in HEAD_JOINTS for n in names) or len(set(names)) != len(names):
        raise ValueError(f"head joint names must be HeadYaw and/or HeadPitch; got {list(names)}")
    if len(names) == 1 and not isinstance(angles[0], (list, tuple)):
        angles, times = [angles], [times]
    if len(angles) != len(names) or len(times) != len(names):
        raise ValueError("angleLists and timeLists need one entry per joint")
    per_joint = {}
    for name, joint_angles, joint_times in zip(names, angles, times):
        joint_angles = list(joint_angles) if isinstance(joint_angles, (list, tuple)) else [joint_angles]
        joint_times = [float(t) for t in (joint_times if isinstance(joint_times, (list, tuple)) else [joint_times])]
        if len(joint_angles) != len(joint_times) or not joint_times:
            raise ValueError(f"{name}: {len(joint_angles)} angles for {len(joint_times)} times")
        if joint_times[0] <= 0.0 or any(b <= a for a, b in zip(joint_times, joint_times[1:])):
            raise ValueError(f"{name}: times must be > 0 and strictly increasing; got {joint_times}")
        base = 0.0 if is_absolute else (current.pitch_rad if name == "HeadPitch" else current.yaw_rad)
        per_joint[name] = (joint_times, [base + float(a) for a in joint_angles])
    return _merge_joint_keys(per_joint, start_s, current)


def _merge_joint_keys(per_joint: Mapping[str, Tuple[List[float], List[float]]], start_s: float,
                      current: HeadPose) -> HeadTrajectory:
    """One trajectory over the union of the joints' key times (each joint linear between its keys)."""
    all_times = sorted({t for times, _ in per_joint.values() for t in times})
    values = {}
    for name, fallback in (("HeadPitch", current.pitch_rad), ("HeadYaw", current.yaw_rad)):
        if name in per_joint:
            times, angles = per_joint[name]
            values[name] = np.interp(all_times, [0.0] + times, [fallback] + angles)
        else:
            values[name] = np.full(len(all_times), fallback)
    points = tuple(TrajectoryPoint(float(t), float(p), float(y))
                   for t, p, y in zip(all_times, values["HeadPitch"], values["HeadYaw"]))
    return HeadTrajectory(start_s, points)


def set_angles_args(pose: HeadPose, fraction_max_speed: float) -> Tuple[List[str], List[float], float]:
    """``setAngles`` arguments for one streamed set point."""
    if not 0.0 < fraction_max_speed <= 1.0:
        raise ValueError(f"fractionMaxSpeed must be in (0, 1]; got {fraction_max_speed!r}")
    return list(HEAD_JOINTS), [pose.pitch_rad, pose.yaw_rad], float(fraction_max_speed)


def pose_from_set_angles(names: Sequence[str], angles: Sequence[float], current: HeadPose) -> HeadPose:
    """The head target of a ``setAngles`` call (joints not named keep their current angle)."""
    names = _joint_names(names)
    if isinstance(angles, (int, float)):
        angles = [angles]
    if len(names) != len(angles) or any(n not in HEAD_JOINTS for n in names):
        raise ValueError(f"setAngles needs one angle per head joint; got {list(names)} and {list(angles)}")
    target = {"HeadPitch": current.pitch_rad, "HeadYaw": current.yaw_rad}
    target.update({n: float(a) for n, a in zip(names, angles)})
    return HeadPose(target["HeadPitch"], target["HeadYaw"])


#: The ALMotion calls of the base: (method, arguments).
BaseCall = Tuple[str, Tuple[float, ...]]


def base_call(command: BaseRotation) -> BaseCall:
    """``moveTo(0, 0, angle)`` for a displacement, ``move(0, 0, rate)`` for a velocity, ``stopMove()``."""
    if command.stop:
        return ("stopMove", ())
    if command.angle_rad is not None:
        return ("moveTo", (0.0, 0.0, float(command.angle_rad)))
    if command.angular_vel_rad_s is not None:
        return ("move", (0.0, 0.0, float(command.angular_vel_rad_s)))
    raise ValueError(f"a base command needs an angle, a rate or stop; got {command}")


def base_from_call(method: str, args: Sequence[float]) -> BaseRotation:
    """The inverse of :func:`base_call`, for the stand-in; ValueError for a translation it cannot do."""
    if method in ("stopMove", "killMove"):
        return BaseRotation(stop=True)
    if method not in ("moveTo", "move") or len(args) != 3:
        raise ValueError(f"not a base call: {method}{tuple(args)}")
    x, y, theta = (float(v) for v in args)
    if x != 0.0 or y != 0.0:
        raise ValueError(f"the base only rotates in place here; {method} asked for x={x}, y={y}")
    if method == "moveTo":
        return BaseRotation(angle_rad=theta)
    return BaseRotation(stop=True) if theta == 0.0 else BaseRotation(angular_vel_rad_s=theta)
