"""Pepper's head and camera geometry: pixels to angles, world points to head angles.

Frames (REP-103: x forward, y left, z up, metres):

* **base**: on the floor under the torso, turning with the robot; the world pose of the robot
  (``RobotPose``) places it in the world frame.
* **torso**: ``TORSO_HEIGHT_M`` above the base origin.
* **head**: origin on the HeadYaw/HeadPitch axes (the two axes meet), at ``HEAD_JOINT_IN_TORSO_M``;
  rotated by yaw about z, then pitch about the new y (positive pitch looks down).
* **camera**: at ``CameraSpec.position_in_head_m`` in the head frame, axes parallel to the head
  frame, optical axis along x.

Numbers come from Pepper's URDF (``pepper_head.xacro``, ``pepper_sensors.xacro``, legs chain) and
Aldebaran's camera documentation; see ``anchors.md`` §4.3 of the project references.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Dict, Tuple

import numpy as np

from ..types import HeadPose, RobotPose

#: Height of the torso frame above the floor (Pepper's legs chain at zero pose).
TORSO_HEIGHT_M = 0.820
#: HeadYaw/HeadPitch joint position in the torso frame (URDF).
HEAD_JOINT_IN_TORSO_M = (-0.038, 0.0, 0.1699)


@dataclass(frozen=True)
class CameraSpec:
    """Mounting and field of view of one camera the node can use."""

    name: str
    position_in_head_m: Tuple[float, float, float]
    hfov_deg: float
    vfov_deg: float
    nominal_width_px: int
    nominal_height_px: int


#: The cameras the ``camera`` configuration key may name.
#:
#: * FrontCamera: Pepper's top 2-D camera (OV5640; V18 documentation: HFOV 56.3°, VFOV 43.7°),
#:   ``CameraTop`` at (0.0868, 0, 0.1631) m in the head frame.
#: * StereoCamera: the V18 head's stereo pair (96° × 60° per eye, 1280 × 720 per eye); mounted
#:   at the forehead like the top camera, whose position is used.
#: * RealSenseCamera: an Intel RealSense D435 colour stream (69.5° × 42.5°) mounted on the head;
#:   the mount position is the one the original node's location geometry assumed (93.6 mm forward,
#:   61.6 mm above the head axes). Override with the ``cameraPositionInHead`` key for another mount.
CAMERAS: Dict[str, CameraSpec] = {
    "FrontCamera": CameraSpec("FrontCamera", (0.0868, 0.0, 0.1631), 56.3, 43.7, 640, 480),
    "StereoCamera": CameraSpec("StereoCamera", (0.0868, 0.0, 0.1631), 96.0, 60.0, 1280, 720),
    "RealSenseCamera": CameraSpec("RealSenseCamera", (0.0936, 0.0, 0.0616), 69.5, 42.5, 640, 480),
}

PROJECTIONS = ("pinhole", "linear")


@dataclass(frozen=True)
class CameraModel:
    """An ideal camera: image size, field of view and the projection that maps pixels to angles.

    ``pinhole`` is the exact model of a rectified camera (focal length from the field of view);
    ``linear`` is the design's equations (1) and (2), angle proportional to the pixel offset, which
    is exact only at the centre and the edges (0.9° worst error for the top camera, 5° for the
    stereo camera).

    Angles returned are offsets of the pixel's viewing ray from the optical axis: ``dyaw_rad``
    positive to the left, ``dpitch_rad`` positive down (the head's joint conventions).
    """

    width_px: int
    height_px: int
    hfov_rad: float
    vfov_rad: float
    projection: str = "pinhole"

    @classmethod
    def from_fov(
        cls, width_px: int, height_px: int, hfov_deg: float, vfov_deg: float, *, projection: str = "pinhole"
    ) -> "CameraModel":
        """Build a camera from its image size (pixels) and field of view (degrees)."""
        if width_px <= 0 or height_px <= 0:
            raise ValueError(f"image size must be positive; got {width_px}x{height_px}")
        for name, value in (("hfov_deg", hfov_deg), ("vfov_deg", vfov_deg)):
            if not 0.0 < value < 180.0:
                raise ValueError(f"`{name}` must be in (0, 180) degrees; got {value!r}")
        if projection not in PROJECTIONS:
            raise ValueError(f"`projection` must be one of {', '.join(PROJECTIONS)}; got {projection!r}")
        return cls(int(width_px), int(height_px), math.radians(hfov_deg), math.radians(vfov_deg), projection)

    @classmethod
    def for_camera(cls, spec: CameraSpec, width_px: int, height_px: int, *, projection: str = "pinhole") -> "CameraModel":
        """The model of ``spec`` at the resolution actually received."""
        return cls.from_fov(width_px, height_px, spec.hfov_deg, spec.vfov_deg, projection=projection)

    @property
    def fx_px(self) -> float:
        """Focal length in pixels, horizontally."""
        return (self.width_px / 2.0) / math.tan(self.hfov_rad / 2.0)

    @property
    def fy_px(self) -> float:
        """Focal length in pixels, vertically."""
        return (self.height_px / 2.0) / math.tan(self.vfov_rad / 2.0)

    @property
    def centre_px(self) -> Tuple[float, float]:
        return (self.width_px / 2.0, self.height_px / 2.0)

    def pixel_to_angles(self, x_px, y_px):
        """Angles (dyaw_rad, dpitch_rad) of the ray through pixel (x, y); inverse: :meth:`angles_to_pixel`.

        Works on scalars or arrays (a scalar in plain floats: the per-face path).
        """
        cx, cy = self.centre_px
        if isinstance(x_px, float) and isinstance(y_px, float):
            if self.projection == "linear":
                return -(x_px - cx) / self.width_px * self.hfov_rad, (y_px - cy) / self.height_px * self.vfov_rad
            u, v = (x_px - cx) / self.fx_px, (y_px - cy) / self.fy_px
            return math.atan2(-u, 1.0), math.atan2(v, math.hypot(1.0, u))
        if self.projection == "linear":
            dyaw = -(np.asarray(x_px, dtype=float) - cx) / self.width_px * self.hfov_rad
            dpitch = (np.asarray(y_px, dtype=float) - cy) / self.height_px * self.vfov_rad
            return _scalar(dyaw), _scalar(dpitch)
        u = (np.asarray(x_px, dtype=float) - cx) / self.fx_px
        v = (np.asarray(y_px, dtype=float) - cy) / self.fy_px
        dyaw = np.arctan2(-u, 1.0)
        dpitch = np.arctan2(v, np.hypot(1.0, u))
        return _scalar(dyaw), _scalar(dpitch)

    def angles_to_pixel(self, dyaw_rad, dpitch_rad):
        """Pixel (x, y) seen along the ray at (dyaw, dpitch) from the axis; inverse of :meth:`pixel_to_angles`.

        Rays at or behind the image plane (|dyaw| ≥ 90°) give nan.
        """
        cx, cy = self.centre_px
        dyaw = np.asarray(dyaw_rad, dtype=float)
        dpitch = np.asarray(dpitch_rad, dtype=float)
        if self.projection == "linear":
            x = cx - dyaw / self.hfov_rad * self.width_px
            y = cy + dpitch / self.vfov_rad * self.height_px
            return _scalar(x), _scalar(y)
        with np.errstate(invalid="ignore", divide="ignore"):
            valid = np.abs(dyaw) < math.pi / 2 - 1e-9
            u = np.where(valid, -np.tan(dyaw), np.nan)
            v = np.tan(dpitch) * np.hypot(1.0, u)
        return _scalar(cx + u * self.fx_px), _scalar(cy + v * self.fy_px)

    def contains(self, x_px: float, y_px: float) -> bool:
        """True when (x, y) lies inside the image."""
        return 0.0 <= x_px < self.width_px and 0.0 <= y_px < self.height_px


def _scalar(a):
    a = np.asarray(a)
    return float(a) if a.ndim == 0 else a


# ----------------------------------------------------------------------------------------------
# Kinematics
# ----------------------------------------------------------------------------------------------


def head_rotation(pose: HeadPose) -> np.ndarray:
    """Rotation matrix of the head frame in the torso frame: yaw about z, then pitch about y."""
    cy, sy = math.cos(pose.yaw_rad), math.sin(pose.yaw_rad)
    cp, sp = math.cos(pose.pitch_rad), math.sin(pose.pitch_rad)
    rz = np.array([[cy, -sy, 0.0], [sy, cy, 0.0], [0.0, 0.0, 1.0]])
    ry = np.array([[cp, 0.0, sp], [0.0, 1.0, 0.0], [-sp, 0.0, cp]])
    return rz @ ry


def head_joint_in_base_m() -> np.ndarray:
    """Position of the head joint in the base frame (metres)."""
    x, y, z = HEAD_JOINT_IN_TORSO_M
    return np.array([x, y, z + TORSO_HEIGHT_M])


def camera_pose_in_base(pose: HeadPose, spec: CameraSpec) -> Tuple[np.ndarray, np.ndarray]:
    """Camera position (3,) and rotation (3, 3) in the base frame for head ``pose``.

    This is the forward kinematics that the inverse functions below are tested against.
    """
    rotation = head_rotation(pose)
    position = head_joint_in_base_m() + rotation @ np.asarray(spec.position_in_head_m, dtype=float)
    return position, rotation


def direction_from_angles(yaw_rad: float, pitch_rad: float) -> np.ndarray:
    """Unit vector (x forward, y left, z up) at ``yaw_rad`` (left positive) and ``pitch_rad`` (down positive).

    The one angle -> vector conversion: a ray at (dyaw, dpitch) from a camera's axis, a direction
    in the world, a head pose's axis. Inverse: :func:`angles_from_direction`.
    """
    cp = math.cos(pitch_rad)
    return np.array([cp * math.cos(yaw_rad), cp * math.sin(yaw_rad), -math.sin(pitch_rad)])


def angles_from_direction(direction: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
    """(yaw_rad, pitch_rad) of direction vectors (last axis x, y, z; any length); inverse of :func:`direction_from_angles`.

    For one vector the two are floats; for an array of shape (..., 3), arrays of shape (...).
    """
    d = np.asarray(direction, dtype=float)
    if d.ndim == 1:  # one vector: plain floats (the per-face path)
        x, y, z = (float(v) for v in d)
        return math.atan2(y, x), math.atan2(-z, math.hypot(x, y))
    return np.arctan2(d[..., 1], d[..., 0]), np.arctan2(-d[..., 2], np.hypot(d[..., 0], d[..., 1]))


def direction_to_head_angles(direction_base: np.ndarray) -> HeadPose:
    """Head angles that point the camera axis along ``direction_base`` (a far target)."""
    yaw, pitch = angles_from_direction(direction_base)
    return HeadPose(pitch_rad=pitch, yaw_rad=yaw)


def point_to_head_angles(point_base_m: np.ndarray, spec: CameraSpec) -> HeadPose:
    """Head angles that put ``point_base_m`` (base frame, metres) on the camera's optical axis.

    Exact for a camera whose position has no lateral (y) offset in the head frame: the yaw aims
    the vertical plane through the head axis at the point; in that plane the camera sits ``a``
    forward and ``b`` above the pitch axis, and the axis passes through a point at horizontal
    distance ``r`` and height ``h`` from the pitch axis when ``r sin(p) + h cos(p) = b``.
    Raises ``ValueError`` for a point so close to the head that no such pitch exists.
    """
    rel = np.asarray(point_base_m, dtype=float) - head_joint_in_base_m()
    yaw = math.atan2(rel[1], rel[0])
    r = math.hypot(rel[0], rel[1])
    h = rel[2]
    b = spec.position_in_head_m[2]
    rho = math.hypot(r, h)
    if rho <= abs(b) + 1e-9:
        raise ValueError(f"point {tuple(np.round(point_base_m, 3))} is too close to the head to look at")
    pitch = math.asin(b / rho) - math.atan2(h, r)
    return HeadPose(pitch_rad=pitch, yaw_rad=yaw)


def world_to_base(point_world_m: np.ndarray, robot: RobotPose) -> np.ndarray:
    """Express a world point (x, y, z metres) in the robot's base frame."""
    dx = float(point_world_m[0]) - robot.x_m
    dy = float(point_world_m[1]) - robot.y_m
    c, s = math.cos(robot.theta_rad), math.sin(robot.theta_rad)
    return np.array([c * dx + s * dy, -s * dx + c * dy, float(point_world_m[2])])


def base_to_world(point_base_m: np.ndarray, robot: RobotPose) -> np.ndarray:
    """Inverse of :func:`world_to_base`."""
    c, s = math.cos(robot.theta_rad), math.sin(robot.theta_rad)
    x, y, z = (float(v) for v in point_base_m)
    return np.array([robot.x_m + c * x - s * y, robot.y_m + s * x + c * y, z])


def axis_miss_angle_rad(pose: HeadPose, spec: CameraSpec, point_base_m: np.ndarray) -> float:
    """Angle between the camera's optical axis and the direction to ``point_base_m``.

    Forward kinematics only; used to check where the head really looks.
    """
    position, rotation = camera_pose_in_base(pose, spec)
    to_point = np.asarray(point_base_m, dtype=float) - position
    axis = rotation[:, 0]
    # atan2 of |cross| and dot stays accurate for tiny angles, where acos loses half the digits.
    return math.atan2(float(np.linalg.norm(np.cross(axis, to_point))), float(np.dot(axis, to_point)))


def wrap_angle_rad(angle_rad: float) -> float:
    """Wrap an angle into (−π, π]."""
    wrapped = math.fmod(angle_rad + math.pi, 2.0 * math.pi)
    if wrapped <= 0.0:
        wrapped += 2.0 * math.pi
    return wrapped - math.pi
