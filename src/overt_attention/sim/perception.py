"""Stand-ins for the CSSR4Africa face detector and sound localiser, fed by the simulated world.

Both produce the core's types (:class:`~overt_attention.types.FaceFrame`,
:class:`~overt_attention.types.SoundDirection`) with exactly the content the real nodes publish
(``interfaces.md``): face centroids in pixels of the camera image, depth in metres along the
optical axis (0.0 when unknown), box size in pixels, stable labels, mutual gaze; sound azimuth
relative to the head, one value per ~0.34 s of speech, never beyond ±67°. The wire carries the
sound azimuth in degrees with a configurable sign; that conversion is the ROS shell's
(``ros.conversions.sound_to_msg`` / ``sound_from_msg``).

Nothing here touches pybullet: occlusion is asked of an injected ray caster, randomness comes from
an injected ``np.random.Generator``, time is an argument.
"""

from __future__ import annotations

import heapq
import itertools
import math
from dataclasses import dataclass
from typing import Callable, Dict, Generic, List, Optional, Sequence, Tuple, TypeVar

import numpy as np

from ..perception.geometry import CameraModel
from ..types import Face, FaceFrame, SoundDirection
from .people import FACE_SIZE_M, PersonState, face_corners_m
from .scenario import FaceDetectorSettings, SoundSettings

#: Casts rays from ``starts`` (N, 3) to ``ends`` (N, 3) in the world and returns the id of the
#: first body each ray hits (-1 for none).
RayCaster = Callable[[np.ndarray, np.ndarray], Sequence[int]]

#: Fractions of the face's half width/height at which occlusion rays are cast (a 3 × 3 grid).
_RAY_GRID = tuple(itertools.product((-0.6, 0.0, 0.6), (-0.6, 0.0, 0.6)))
_RAY_OVERSHOOT_M = 0.02

T = TypeVar("T")


@dataclass(frozen=True)
class CameraPose:
    """A camera's pose in the world: position (3,) m and rotation (3, 3), columns x forward, y left, z up."""

    stamp_s: float
    position_m: np.ndarray
    rotation: np.ndarray

    def to_camera(self, points_world_m: np.ndarray) -> np.ndarray:
        """Express world points (N, 3) in the camera frame (N, 3)."""
        return (np.asarray(points_world_m, dtype=float) - self.position_m) @ self.rotation

    @property
    def axis(self) -> np.ndarray:
        return self.rotation[:, 0]


def project_camera_points(model: CameraModel, points_cam_m: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
    """Pixels (N, 2) of camera-frame points (N, 3) under the pinhole ``model``; nan behind the camera.

    Inverse (for the ray direction): :meth:`overt_attention.perception.geometry.CameraModel.pixel_to_angles`.
    Also returns the depth along the optical axis (N,) in metres.
    """
    pts = np.atleast_2d(np.asarray(points_cam_m, dtype=float))
    depth = pts[:, 0]
    cx, cy = model.centre_px
    with np.errstate(divide="ignore", invalid="ignore"):
        x = np.where(depth > 1e-9, cx - model.fx_px * pts[:, 1] / depth, np.nan)
        y = np.where(depth > 1e-9, cy - model.fy_px * pts[:, 2] / depth, np.nan)
    return np.column_stack([x, y]), depth


@dataclass(frozen=True)
class FaceView:
    """How one person's face appears to the camera (no noise, no misses): the detector's ground truth."""

    name: str
    label: str
    x_px: float
    y_px: float
    depth_m: float
    width_px: float
    height_px: float
    in_image: bool
    in_front: bool
    turned_away: bool
    visible_fraction: float
    mutual_gaze: bool
    angle_from_axis_rad: float
    detectable: bool


def view_faces(
    people: Sequence[PersonState],
    camera: CameraPose,
    model: CameraModel,
    settings: FaceDetectorSettings,
    cast_rays: RayCaster,
    face_body_ids: Dict[str, int],
) -> List[FaceView]:
    """Project every person's face into the camera and decide whether the detector can see it."""
    views: List[FaceView] = []
    if not people:
        return views
    samples: List[np.ndarray] = []
    for state in people:
        samples.append(_face_samples(state))
    starts = np.repeat(camera.position_m[None, :], sum(len(s) for s in samples), axis=0)
    ends = np.concatenate(samples)
    direction = ends - starts
    ends = ends + _RAY_OVERSHOOT_M * direction / np.linalg.norm(direction, axis=1, keepdims=True)
    hits = np.asarray(cast_rays(starts, ends))
    offset = 0
    for state, sample in zip(people, samples):
        n = len(sample)
        visible = float(np.mean(hits[offset:offset + n] == face_body_ids[state.name]))
        offset += n
        views.append(_view_one(state, camera, model, settings, visible))
    return views


def _face_samples(state: PersonState) -> np.ndarray:
    right = np.cross(state.face_up, state.gaze_dir)
    half_w, half_h = FACE_SIZE_M[0] / 2, FACE_SIZE_M[1] / 2
    return np.array([state.face_centre_m + a * half_w * right + b * half_h * state.face_up for a, b in _RAY_GRID])


def _view_one(state: PersonState, camera: CameraPose, model: CameraModel, settings: FaceDetectorSettings,
              visible_fraction: float) -> FaceView:
    centre_cam = camera.to_camera(state.face_centre_m[None, :])
    corners_cam = camera.to_camera(face_corners_m(state))
    (centre_px,), (depth,) = project_camera_points(model, centre_cam)
    corners_px, corner_depth = project_camera_points(model, corners_cam)
    in_front = bool(depth > 0.05 and np.all(corner_depth > 0.05))
    in_image = in_front and bool(model.contains(float(centre_px[0]), float(centre_px[1])))
    if in_front:
        # The detector's box: the projected face quad's bounding box, clipped to the image. Its
        # centre is what the real node reports; it differs from the projection of the 3-D face
        # centre by up to ~2.5 px at 640 x 480 for a near face far off the axis (perspective).
        x0, y0 = np.clip(corners_px.min(axis=0), 0.0, [model.width_px, model.height_px])
        x1, y1 = np.clip(corners_px.max(axis=0), 0.0, [model.width_px, model.height_px])
        width, height = float(x1 - x0), float(y1 - y0)
        box_x, box_y = float(x0 + x1) / 2.0, float(y0 + y1) / 2.0
    else:
        width = height = 0.0
        box_x = box_y = math.nan
    to_camera = camera.position_m - state.face_centre_m
    to_camera = to_camera / np.linalg.norm(to_camera)
    face_angle = math.acos(float(np.clip(np.dot(state.gaze_dir, to_camera), -1.0, 1.0)))
    turned_away = face_angle > settings.max_face_angle_rad
    mutual = face_angle <= settings.mutual_gaze_angle_rad
    axis_angle = math.acos(float(np.clip(np.dot(camera.axis, -to_camera), -1.0, 1.0)))
    detectable = in_image and not turned_away and visible_fraction >= settings.min_visible_fraction
    return FaceView(
        name=state.name, label=state.label,
        x_px=box_x, y_px=box_y,
        depth_m=float(depth), width_px=width, height_px=height, in_image=in_image, in_front=in_front,
        turned_away=turned_away, visible_fraction=visible_fraction, mutual_gaze=mutual,
        angle_from_axis_rad=axis_angle, detectable=detectable,
    )


class FaceDetectorStandIn:
    """Turns :class:`FaceView` s into the face node's messages, with misses and noise.

    ``detect`` returns ``None`` when no face is reported: like the real node, never an empty frame.
    """

    def __init__(self, settings: FaceDetectorSettings, model: CameraModel, rng: np.random.Generator) -> None:
        if not isinstance(rng, np.random.Generator):
            raise TypeError(f"`rng` must be a numpy.random.Generator; got {type(rng).__name__}")
        self.settings = settings
        self.model = model
        self._rng = rng

    def detect(self, stamp_s: float, views: Sequence[FaceView]) -> Optional[FaceFrame]:
        """The message for a camera frame captured at ``stamp_s`` (the stamp it carries)."""
        s = self.settings
        faces: List[Face] = []
        for view in views:
            if not view.detectable:
                continue
            if s.miss_rate > 0.0 and self._rng.random() < s.miss_rate:
                continue
            x, y = view.x_px, view.y_px
            if s.centroid_noise_px > 0.0:
                x += float(self._rng.normal(0.0, s.centroid_noise_px))
                y += float(self._rng.normal(0.0, s.centroid_noise_px))
            x = min(max(x, 0.0), self.model.width_px - 1e-6)
            y = min(max(y, 0.0), self.model.height_px - 1e-6)
            if s.integer_pixels:
                x, y = float(math.floor(x)), float(math.floor(y))
            depth = view.depth_m
            if s.depth_noise_m > 0.0:
                depth += float(self._rng.normal(0.0, s.depth_noise_m))
            if not s.depth_range_m[0] <= depth <= s.depth_range_m[1]:
                depth = 0.0
            faces.append(Face(label=view.label, x_px=x, y_px=y, depth_m=depth, width_px=view.width_px,
                              height_px=view.height_px, mutual_gaze=view.mutual_gaze))
        if not faces:
            return None
        return FaceFrame(stamp_s=stamp_s, faces=tuple(faces))


# ------------------------------------------------------------------------------------------------
# Sound
# ------------------------------------------------------------------------------------------------


def head_azimuth_rad(source_world_m: np.ndarray, head_position_m: np.ndarray, head_rotation: np.ndarray, *,
                     front_back_ambiguity: bool) -> float:
    """Azimuth of a source relative to the head (positive left), as a two-microphone pair hears it.

    The microphones lie along the head's y axis, so the time difference gives sin(azimuth) =
    (unit direction) · y_head. With ``front_back_ambiguity`` that is all there is (a source behind
    is heard mirrored in front: asin of it); without, the azimuth is atan2 in the head's x-y plane.
    """
    d = np.asarray(source_world_m, dtype=float) - np.asarray(head_position_m, dtype=float)
    d_head = d @ head_rotation
    norm = float(np.linalg.norm(d_head))
    if norm < 1e-9:
        return 0.0
    if front_back_ambiguity:
        return math.asin(max(-1.0, min(1.0, float(d_head[1]) / norm)))
    return math.atan2(float(d_head[1]), float(d_head[0]))


class SoundLocaliserStandIn:
    """One azimuth per buffer of speech from the dominant speaker, with noise, within the limit."""

    def __init__(self, settings: SoundSettings, rng: np.random.Generator) -> None:
        if not isinstance(rng, np.random.Generator):
            raise TypeError(f"`rng` must be a numpy.random.Generator; got {type(rng).__name__}")
        self.settings = settings
        self._rng = rng

    def hear(self, stamp_s: float, speakers: Sequence[Tuple[np.ndarray, float]], head_position_m: np.ndarray,
             head_rotation: np.ndarray) -> Optional[SoundDirection]:
        """The value for the buffer ending at ``stamp_s``; ``speakers`` are (mouth position, level).

        The loudest speaker at the head (level over distance) wins, as GCC-PHAT's peak would.
        """
        s = self.settings
        if not speakers:
            return None
        loudness = [level / max(float(np.linalg.norm(np.asarray(pos) - head_position_m)), 0.1) for pos, level in speakers]
        source = speakers[int(np.argmax(loudness))][0]
        if s.miss_rate > 0.0 and self._rng.random() < s.miss_rate:
            return None
        azimuth = head_azimuth_rad(source, head_position_m, head_rotation, front_back_ambiguity=s.front_back_ambiguity)
        if s.noise_rad > 0.0:
            azimuth += float(self._rng.normal(0.0, s.noise_rad))
        if abs(azimuth) > s.limit_rad:
            return None
        return SoundDirection(stamp_s=stamp_s, azimuth_rad=azimuth)


# ------------------------------------------------------------------------------------------------
# Delivery with latency
# ------------------------------------------------------------------------------------------------


class DeliveryQueue(Generic[T]):
    """Items waiting until their delivery time (simulation seconds), handed out in time order."""

    def __init__(self) -> None:
        self._heap: List[Tuple[float, int, T]] = []
        self._count = itertools.count()

    def push(self, due_s: float, item: T) -> None:
        heapq.heappush(self._heap, (due_s, next(self._count), item))

    def pop_due(self, now_s: float) -> List[T]:
        """Every item due at or before ``now_s``, oldest first."""
        out: List[T] = []
        while self._heap and self._heap[0][0] <= now_s + 1e-12:
            out.append(heapq.heappop(self._heap)[2])
        return out

    def __len__(self) -> int:
        return len(self._heap)
