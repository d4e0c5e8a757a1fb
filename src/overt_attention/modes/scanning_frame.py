"""What scanning takes from one camera image: the map's viewing rays, the reachable pixels, the face boxes.

Why apart from the mode: these are geometry, the same for every image of one pose, so they are
kept between images (:class:`FrameRays`) and are read-only, which lets the attention memory keep
its masks of them (:meth:`overt_attention.memory.AttentionMemory.render`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import List, Optional, Tuple

import numpy as np

from ..geometry import CameraModel, angles_from_direction, head_rotation
from ..memory import base_to_world_rotation, map_rays_camera
from ..resolve import FACE_WIDTH_M, FAR_TARGET_DEPTH_M, Resolved, ResolvedFace, ResolvedImage
from ..types import Face, HeadPose


@dataclass(frozen=True)
class ScanFrame:
    """What one image gives, computed once: its saliency map and the geometry at its capture time."""

    stamp_s: float
    width_px: int
    height_px: int
    head: HeadPose
    heading_rad: float
    model: CameraModel
    moving: bool
    saliency: np.ndarray
    rays_world: np.ndarray
    reachable: np.ndarray
    image: ResolvedImage


@dataclass(frozen=True)
class FaceBox:
    """A face of the current frame as it falls on the saliency map: rows r0:r1, cols c0:c1."""

    person: ResolvedFace
    stamp_s: float
    rows: Tuple[int, int]
    cols: Tuple[int, int]

    @property
    def face(self) -> Face:
        return self.person.face

    @property
    def direction_world(self) -> np.ndarray:
        """The camera ray through the face's centre at its capture (world frame)."""
        return self.person.ray_world


class FrameRays:
    """The map's world rays and reachable mask for a pose, the same read-only arrays while the pose is.

    The head is still for most images (the dwell between shifts), so the arrays, and the memory's
    masks of them, are computed once per pose.
    """

    def __init__(self) -> None:
        self._rays_camera: dict = {}
        self._latest: Optional[tuple] = None

    def of(self, model: CameraModel, map_shape: Tuple[int, int], head: HeadPose, heading_rad: float,
           offsets_rad: Tuple[float, float], ranges_rad: Tuple[Tuple[float, float], Tuple[float, float]]
           ) -> Tuple[np.ndarray, np.ndarray]:
        """(rays (h, w, 3) in the world frame, reachable (h, w) within ``ranges_rad``: the scan's
        (yaw, pitch) ranges), both read-only."""
        key = (model, tuple(map_shape), head, heading_rad, tuple(offsets_rad), ranges_rad)
        if self._latest is not None and self._latest[0] == key:
            return self._latest[1]
        rays_base = self.rays_camera(model, map_shape) @ head_rotation(head).T
        rays_world = rays_base @ base_to_world_rotation(heading_rad).T
        reachable = reachable_pixels(rays_base, offsets_rad, ranges_rad)
        rays_world.flags.writeable = False
        reachable.flags.writeable = False
        self._latest = (key, (rays_world, reachable))
        return rays_world, reachable

    def rays_camera(self, model: CameraModel, map_shape: Tuple[int, int]) -> np.ndarray:
        key = (model, tuple(map_shape))
        rays = self._rays_camera.get(key)
        if rays is None:
            rays = map_rays_camera(model, map_shape)
            self._rays_camera = {key: rays}  # one camera at a time: keep only the latest
        return rays



def reachable_pixels(rays_base: np.ndarray, offsets_rad: Tuple[float, float],
                     ranges_rad: Tuple[Tuple[float, float], Tuple[float, float]]) -> np.ndarray:
    """Map pixels whose far-target head pose (offsets applied) lies in the (yaw, pitch) ranges."""
    yaw, pitch = angles_from_direction(rays_base)
    pitch_offset, yaw_offset = offsets_rad
    yaw, pitch = yaw - yaw_offset, pitch - pitch_offset
    (y0, y1), (p0, p1) = ranges_rad
    return (yaw >= y0) & (yaw <= y1) & (pitch >= p0) & (pitch <= p1)


def face_boxes(seen: Resolved, image: ResolvedImage, map_shape: Tuple[int, int], max_age_s: float) -> List[FaceBox]:
    """The faces of the current face frame (at most ``max_age_s`` from the image), moved to where they
    fall in this image, as boxes on a map of ``map_shape``."""
    frame = seen.faces
    if frame is None or not frame.faces or abs(image.stamp_s - frame.stamp_s) > max_age_s:
        return []
    model = image.model
    to_camera_now = image.to_world.T
    h, w = map_shape
    sx, sy = w / float(image.frame.width_px), h / float(image.frame.height_px)
    boxes = []
    for person in frame.faces:
        face = person.face
        if person.ray_world is None:
            continue
        ray = to_camera_now @ person.ray_world
        if ray[0] <= 1e-6:
            continue  # behind the camera now
        x_px, y_px = model.angles_to_pixel(*angles_from_direction(ray))
        width_px, height_px = face.width_px, face.height_px
        if width_px <= 0.0:  # neither size: the box of a face at the depth every mode assumes
            depth = face.depth_m if face.depth_m > 0.0 else FAR_TARGET_DEPTH_M
            width_px = model.fx_px * FACE_WIDTH_M / depth
        if height_px <= 0.0:
            height_px = width_px
        c0 = int(math.floor((x_px - width_px / 2.0) * sx))
        c1 = int(math.ceil((x_px + width_px / 2.0) * sx))
        r0 = int(math.floor((y_px - height_px / 2.0) * sy))
        r1 = int(math.ceil((y_px + height_px / 2.0) * sy))
        c0, c1 = max(c0, 0), min(max(c1, c0 + 1), w)
        r0, r1 = max(r0, 0), min(max(r1, r0 + 1), h)
        if c0 >= c1 or r0 >= r1:
            continue  # outside this image
        boxes.append(FaceBox(person, frame.stamp_s, (r0, r1), (c0, c1)))
    return boxes
