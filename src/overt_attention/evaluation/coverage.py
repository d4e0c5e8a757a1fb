"""How well a scan covers a scene: seeded synthetic scenes and the coverage measure.

Why: "the scan visits every salient object" has to be a number measured on scenes nobody tuned
for. A scene here is a set of objects at fixed world directions (discs of different angular sizes
and contrasts on a plain background, optionally with people's faces); :func:`generate_scene` draws
one from a seed, :func:`render_scene` paints it into a camera image for any head pose and base
heading, and :func:`coverage_report` scores a sequence of fixations (world directions) against it:

* covered fraction: objects fixated within the first ``2 N`` fixations, over N;
* revisits before coverage: fixations on an object already visited, counted until the fixation
  that completes coverage (or over the first ``2 N`` when coverage is never reached);
* the angular distance of every fixation to the nearest object's edge (0 on the object); a
  fixation farther than ``margin_deg`` from every object is a miss (on nothing).

ROS-free and deterministic: the same seed gives the same scene and image.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field
from typing import List, Optional, Sequence, Tuple

import numpy as np

from ..perception.geometry import CameraModel, direction_from_angles
from ..attention.memory import map_rays_camera, map_rays_world
from ..types import HeadPose

SKIN_RGB = (0.85, 0.62, 0.48)
"""Colour of a person's face in a synthetic scene (a light skin tone)."""

HIT_MARGIN_DEG = 1.0
"""A fixation within an object's radius plus this angle is on the object."""


@dataclass(frozen=True)
class SceneObject:
    """A disc at a world direction.

    Attributes:
        name: a label (``object3``, ``person1``).
        yaw_deg: world yaw of its centre (left positive, from the world x axis).
        pitch_deg: pitch of its centre (down positive, as the head).
        radius_deg: angular radius.
        rgb: colour in [0, 1].
        is_person: True for a person's face (the scene's face detector reports it).
    """

    name: str
    yaw_deg: float
    pitch_deg: float
    radius_deg: float
    rgb: Tuple[float, float, float]
    is_person: bool = False

    @property
    def direction(self) -> np.ndarray:
        """Unit vector of the centre in the world frame."""
        return direction_from_angles(math.radians(self.yaw_deg), math.radians(self.pitch_deg))


@dataclass(frozen=True)
class Scene:
    """Objects on a uniform background, with the seed that drew them."""

    objects: Tuple[SceneObject, ...]
    background_rgb: Tuple[float, float, float]
    seed: int = 0
    noise_level: float = 0.01

    @property
    def n_objects(self) -> int:
        return len(self.objects)


@dataclass(frozen=True)
class SceneRanges:
    """Where and how objects are drawn (degrees, grey levels).

    Attributes:
        yaw_deg, pitch_deg: range of object centres (world yaw at base heading 0, pitch), inside
            the default scan range (yaw ±33.4°, pitch −17.2 … 0°).
        radius_deg: range of angular radii.
        min_gap_deg: smallest angle between two objects' edges.
        contrast: range of |object grey - background grey|.
        background: range of the background's grey level.
        n_objects: inclusive range of the number of objects (people included).
        person_radius_deg: range of a face's angular radius.
    """

    yaw_deg: Tuple[float, float] = (-31.0, 31.0)
    pitch_deg: Tuple[float, float] = (-16.0, -1.0)
    radius_deg: Tuple[float, float] = (1.5, 5.0)
    min_gap_deg: float = 6.0
    contrast: Tuple[float, float] = (0.3, 0.7)
    background: Tuple[float, float] = (0.1, 0.4)
    n_objects: Tuple[int, int] = (3, 8)
    person_radius_deg: Tuple[float, float] = (2.0, 3.5)


def _angle_deg(a: SceneObject, yaw_deg: float, pitch_deg: float) -> float:
    b = direction_from_angles(math.radians(yaw_deg), math.radians(pitch_deg))
    return math.degrees(math.acos(min(1.0, max(-1.0, float(a.direction @ b)))))


def _draw_colour(rng: np.random.Generator, background: float, ranges: SceneRanges) -> Tuple[float, float, float]:
    contrast = rng.uniform(*ranges.contrast)
    brighter = background + contrast <= 1.0 and (background - contrast < 0.0 or rng.random() < 0.7)
    grey = background + contrast if brighter else background - contrast
    tint = rng.uniform(-0.15, 0.15, size=3)  # a little colour, so colour channels see something too
    return tuple(float(v) for v in np.clip(grey + tint - tint.mean(), 0.0, 1.0))


def generate_scene(
    seed: int,
    *,
    n_objects: Optional[int] = None,
    n_people: int = 0,
    ranges: SceneRanges = SceneRanges(),
    max_restarts: int = 100,
) -> Scene:
    """A scene drawn from ``seed``: ``n_objects`` discs (drawn from ``ranges.n_objects`` when None),
    ``n_people`` of them faces, every pair at least ``ranges.min_gap_deg`` apart edge to edge.

    Raises:
        ValueError: for a count outside 1 .. 20, more people than objects, or ranges that cannot
            hold the objects (no placement found in ``max_restarts`` tries).
    """
    rng = np.random.default_rng(seed)
    n = int(rng.integers(ranges.n_objects[0], ranges.n_objects[1] + 1)) if n_objects is None else int(n_objects)
    if not 1 <= n <= 20:
        raise ValueError(f"`n_objects` must be in 1 .. 20; got {n}")
    if not 0 <= n_people <= n:
        raise ValueError(f"`n_people` must be in 0 .. n_objects ({n}); got {n_people}")
    background = float(rng.uniform(*ranges.background))
    for _ in range(max_restarts):
        objects = _place(rng, n, n_people, background, ranges, attempts=200)
        if objects is not None:
            return Scene(tuple(objects), (background, background, background), seed=seed)
    raise ValueError(f"cannot place {n} objects {ranges.min_gap_deg} deg apart in the given ranges (seed {seed})")


def _place(rng: np.random.Generator, n: int, n_people: int, background: float, ranges: SceneRanges,
           *, attempts: int) -> Optional[List[SceneObject]]:
    """One greedy placement of ``n`` objects, or None when it gets stuck (the caller starts again)."""
    objects: List[SceneObject] = []
    for _ in range(attempts):
        if len(objects) == n:
            break
        person = len(objects) < n_people
        radius = float(rng.uniform(*(ranges.person_radius_deg if person else ranges.radius_deg)))
        yaw = float(rng.uniform(*ranges.yaw_deg))
        pitch = float(rng.uniform(*ranges.pitch_deg))
        candidate = SceneObject("", yaw, pitch, radius, (0.0, 0.0, 0.0), person)
        if any(_angle_deg(o, yaw, pitch) < o.radius_deg + radius + ranges.min_gap_deg for o in objects):
            continue
        rgb = SKIN_RGB if person else _draw_colour(rng, background, ranges)
        name = f"person{len(objects) + 1}" if person else f"object{len(objects) + 1}"
        objects.append(SceneObject(name, candidate.yaw_deg, candidate.pitch_deg, radius, rgb, person))
    return objects if len(objects) == n else None
@functools.lru_cache(maxsize=4)
def _camera_rays(camera: CameraModel) -> np.ndarray:
    return map_rays_camera(camera, (camera.height_px, camera.width_px))


def render_scene(
    scene: Scene,
    camera: CameraModel,
    head: HeadPose,
    heading_rad: float,
    *,
    rng: Optional[np.random.Generator] = None,
) -> np.ndarray:
    """The camera image (H, W, 3) uint8 RGB of ``scene`` seen with ``head`` at base ``heading_rad``.

    ``rng`` adds sensor noise of ``scene.noise_level`` (none without it).
    """
    rays = map_rays_world(_camera_rays(camera), head, heading_rad)
    image = np.empty(rays.shape[:2] + (3,), np.float32)
    image[:] = scene.background_rgb
    for obj in scene.objects:
        inside = rays @ obj.direction >= math.cos(math.radians(obj.radius_deg))
        image[inside] = obj.rgb
    if rng is not None and scene.noise_level > 0:
        image += rng.normal(0.0, scene.noise_level, size=image.shape).astype(np.float32)
    return (np.clip(image, 0.0, 1.0) * 255.0 + 0.5).astype(np.uint8)


@dataclass(frozen=True)
class FaceBox:
    """A visible person's face in image pixels (centre and size), with the person's name."""

    name: str
    x_px: float
    y_px: float
    width_px: float
    height_px: float


def faces_in_view(scene: Scene, camera: CameraModel, head: HeadPose, heading_rad: float) -> List[FaceBox]:
    """Every person whose face centre is in the image, as the scene's ideal face detector sees it."""
    from ..perception.geometry import head_rotation
    from ..perception.geometry import angles_from_direction
    from ..attention.memory import base_to_world_rotation

    to_camera = (base_to_world_rotation(heading_rad) @ head_rotation(head)).T
    out = []
    for obj in scene.objects:
        if not obj.is_person:
            continue
        dyaw, dpitch = angles_from_direction(to_camera @ obj.direction)
        if abs(dyaw) >= math.pi / 2:
            continue
        x, y = camera.angles_to_pixel(dyaw, dpitch)
        if not camera.contains(x, y):
            continue
        size_px = 2.0 * math.radians(obj.radius_deg) * camera.fx_px
        out.append(FaceBox(obj.name, float(x), float(y), size_px, size_px))
    return out


@dataclass(frozen=True)
class CoverageReport:
    """A fixation sequence scored against a scene (see the module docstring).

    Attributes:
        n_objects: N.
        window: the fixations counted for coverage (2 N).
        visited: object index per fixation, or None for a miss.
        distances_deg: per fixation, the angle to the nearest object's edge (0 on it).
        covered_fraction: objects fixated within the first ``window`` fixations, over N.
        fixations_to_cover: 1-based index of the fixation that completes coverage, or None.
        revisits_before_cover: fixations on an already-visited object up to the one completing
            coverage (over the first ``window`` fixations when coverage is never reached).
        counted_fixations: the fixations over which revisits were counted.
        hit_fraction: fixations within an object's radius plus the margin, over all fixations.
    """

    n_objects: int
    window: int
    visited: Tuple[Optional[int], ...]
    distances_deg: Tuple[float, ...]
    covered_fraction: float
    fixations_to_cover: Optional[int]
    revisits_before_cover: int
    counted_fixations: int
    hit_fraction: float
    names: Tuple[str, ...] = field(default=())

    @property
    def revisit_fraction(self) -> float:
        """Revisits before coverage over the fixations counted (0 when there are none)."""
        return self.revisits_before_cover / self.counted_fixations if self.counted_fixations else 0.0

    def summary(self) -> str:
        """One line for logs and documents."""
        cover = "-" if self.fixations_to_cover is None else str(self.fixations_to_cover)
        return (f"N={self.n_objects} covered {self.covered_fraction:.2f} in {self.window}, "
                f"full at fixation {cover}, revisits {self.revisits_before_cover}/{self.counted_fixations}, "
                f"on objects {self.hit_fraction:.2f}")


def coverage_report(
    objects: Sequence[SceneObject],
    fixations_deg: Sequence[Tuple[float, float]],
    *,
    margin_deg: float = HIT_MARGIN_DEG,
    window_factor: int = 2,
) -> CoverageReport:
    """Score fixations, each a (world yaw, pitch) in degrees, against ``objects``.

    Raises:
        ValueError: for no objects, a negative margin, or a non-finite fixation.
    """
    if not objects:
        raise ValueError("`objects` must hold at least one object")
    if not (math.isfinite(margin_deg) and margin_deg >= 0.0):
        raise ValueError(f"`margin_deg` must be >= 0; got {margin_deg!r}")
    n = len(objects)
    window = window_factor * n
    visited: List[Optional[int]] = []
    distances: List[float] = []
    for yaw, pitch in fixations_deg:
        if not (math.isfinite(yaw) and math.isfinite(pitch)):
            raise ValueError(f"fixation ({yaw!r}, {pitch!r}) is not finite")
        edge = [max(0.0, _angle_deg(o, yaw, pitch) - o.radius_deg) for o in objects]
        k = int(np.argmin(edge))
        distances.append(edge[k])
        visited.append(k if edge[k] <= margin_deg else None)
    cover_at = None
    seen: set = set()
    for i, k in enumerate(visited):
        if k is not None:
            seen.add(k)
        if len(seen) == n:
            cover_at = i + 1
            break
    counted = cover_at if cover_at is not None else min(len(visited), window)
    revisits = 0
    seen.clear()
    for k in visited[:counted]:
        if k is not None and k in seen:
            revisits += 1
        if k is not None:
            seen.add(k)
    covered_in_window = {k for k in visited[:window] if k is not None}
    hits = sum(1 for k in visited if k is not None)
    return CoverageReport(
        n_objects=n,
        window=window,
        visited=tuple(visited),
        distances_deg=tuple(distances),
        covered_fraction=len(covered_in_window) / n,
        fixations_to_cover=cover_at,
        revisits_before_cover=revisits,
        counted_fixations=counted,
        hit_fraction=hits / len(visited) if visited else 0.0,
        names=tuple(o.name for o in objects),
    )
