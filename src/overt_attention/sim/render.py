"""The room in pybullet: walls, floor, objects, posters and people as bodies; the camera renderer.

Textures are made here: walls and floor procedurally (plaster, brick, stripes, ...) or from the
grey sample textures that ship with scikit-image; posters from scikit-image's sample photos; faces
from photos that ship inside installed packages (scikit-image's ``astronaut`` and ``lfw_subset``,
matplotlib's ``grace_hopper``). pybullet loads textures from files, so they are written as PNG into
a temporary folder owned by the :class:`Scene` and removed by :meth:`Scene.close`.

The walls, floor and ceiling are bodies for ray tests but are drawn by :mod:`.shell`, not by
pybullet (they covered every pixel and cost most of a frame).

Camera convention: the camera frame is REP-103 (x along the optical axis, y left, z up); the image
is rendered with an exact pinhole projection whose focal lengths come from the horizontal and
vertical fields of view, so that pixel (x, y) of the rendered image matches
:class:`overt_attention.perception.geometry.CameraModel` (``pinhole``) with the optical centre at (W/2, H/2).
"""

from __future__ import annotations

import contextlib
import functools
import logging
import math
import os
import shutil
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Dict, Iterator, List, Optional, Sequence, Tuple

import cv2
import numpy as np
import pybullet as pb

from ..types import CameraFrame
from .people import BODY_RADIUS_M, FACE_SIZE_M, HEAD_RADIUS_M, PersonState
from .scenario import ObjectSpec, PosterSpec, RoomSpec, Scenario, Surface
from .shell import ShellPainter, ShellQuad, make_shell_quad

LOGGER = logging.getLogger(__name__)

NEAR_M = 0.05
FAR_M = 30.0
WALL_THICKNESS_M = 0.05
FACE_THICKNESS_M = 0.004
#: pybullet's depth buffer where nothing was drawn holds its clear value (just below 1); anything
#: drawn within FAR_M is well below this.
EMPTY_DEPTH = 0.99999
#: Pixels per metre of the baked wall and floor textures (capped at 1024 px a side).
TEXTURE_PX_PER_M = 96


# ------------------------------------------------------------------------------------------------
# Helpers: output of pybullet's C code, rotations
# ------------------------------------------------------------------------------------------------


@contextlib.contextmanager
def quiet_stdout() -> Iterator[None]:
    """Silence what pybullet's C code writes to file descriptor 1 (banners, plugin chatter)."""
    try:
        fd = os.dup(1)
    except OSError:  # no stdout at all
        yield
        return
    try:
        with open(os.devnull, "w") as devnull:
            os.dup2(devnull.fileno(), 1)
            try:
                yield
            finally:
                os.dup2(fd, 1)
    finally:
        os.close(fd)


def quaternion_from_matrix(rotation: np.ndarray) -> Tuple[float, float, float, float]:
    """Quaternion (x, y, z, w) of a 3×3 rotation matrix (pybullet's order)."""
    m = np.asarray(rotation, dtype=float)
    trace = m[0, 0] + m[1, 1] + m[2, 2]
    if trace > 0:
        s = 2.0 * math.sqrt(trace + 1.0)
        w, x = 0.25 * s, (m[2, 1] - m[1, 2]) / s
        y, z = (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s
    elif m[0, 0] > m[1, 1] and m[0, 0] > m[2, 2]:
        s = 2.0 * math.sqrt(1.0 + m[0, 0] - m[1, 1] - m[2, 2])
        w, x = (m[2, 1] - m[1, 2]) / s, 0.25 * s
        y, z = (m[0, 1] + m[1, 0]) / s, (m[0, 2] + m[2, 0]) / s
    elif m[1, 1] > m[2, 2]:
        s = 2.0 * math.sqrt(1.0 + m[1, 1] - m[0, 0] - m[2, 2])
        w, x = (m[0, 2] - m[2, 0]) / s, (m[0, 1] + m[1, 0]) / s
        y, z = 0.25 * s, (m[1, 2] + m[2, 1]) / s
    else:
        s = 2.0 * math.sqrt(1.0 + m[2, 2] - m[0, 0] - m[1, 1])
        w, x = (m[1, 0] - m[0, 1]) / s, (m[0, 2] + m[2, 0]) / s
        y, z = (m[1, 2] + m[2, 1]) / s, 0.25 * s
    return (x, y, z, w)


def yaw_quaternion(yaw_rad: float) -> Tuple[float, float, float, float]:
    return (0.0, 0.0, math.sin(yaw_rad / 2), math.cos(yaw_rad / 2))


def frame_from_normal(normal: np.ndarray, up: np.ndarray) -> np.ndarray:
    """Rotation whose x axis is ``normal``, z axis ``up`` (made orthogonal), y = z × x."""
    x = np.asarray(normal, dtype=float) / np.linalg.norm(normal)
    z = np.asarray(up, dtype=float) - np.dot(up, x) * x
    z = z / np.linalg.norm(z)
    y = np.cross(z, x)
    return np.column_stack([x, y, z])


# ------------------------------------------------------------------------------------------------
# Images
# ------------------------------------------------------------------------------------------------


def _skimage_image(name: str) -> np.ndarray:
    import skimage.data as data  # imported lazily: only scenes with pictures need it

    loaders = {
        "coffee": data.coffee, "chelsea": data.chelsea, "rocket": data.rocket,
        "hubble_deep_field": data.hubble_deep_field, "immunohistochemistry": data.immunohistochemistry,
        "retina": data.retina, "logo": data.logo, "motorcycle": lambda: data.stereo_motorcycle()[0],
        "coins": data.coins, "brick": data.brick, "grass": data.grass, "gravel": data.gravel,
        "astronaut": data.astronaut,
    }
    return _as_rgb(np.asarray(loaders[name]()))


def _as_rgb(image: np.ndarray) -> np.ndarray:
    if image.dtype != np.uint8:
        image = np.clip(image * (255.0 if image.max() <= 1.0 else 1.0), 0, 255).astype(np.uint8)
    if image.ndim == 2:
        image = np.repeat(image[:, :, None], 3, axis=2)
    return np.ascontiguousarray(image[:, :, :3])


@functools.lru_cache(maxsize=32)
def poster_image(name: str) -> np.ndarray:
    """The picture of a poster, (H, W, 3) uint8 RGB."""
    if name == "checkerboard":
        tile = (np.indices((8, 8)).sum(axis=0) % 2).astype(np.uint8) * 255
        return _as_rgb(cv2.resize(tile, (256, 256), interpolation=cv2.INTER_NEAREST))
    if name == "colour_bars":
        bars = np.array([[255, 255, 255], [255, 255, 0], [0, 255, 255], [0, 255, 0], [255, 0, 255],
                         [255, 0, 0], [0, 0, 255], [0, 0, 0]], dtype=np.uint8)
        return np.ascontiguousarray(np.repeat(np.repeat(bars[None], 192, axis=0), 32, axis=1))
    return _skimage_image(name)


@functools.lru_cache(maxsize=None)
def _lfw_faces() -> np.ndarray:
    import skimage.data as data

    return np.asarray(data.lfw_subset())


@functools.lru_cache(maxsize=64)
def face_image(face: str) -> np.ndarray:
    """The face photo for ``face`` (see ``scenario.FACE_PHOTOS``), cropped to the face, RGB uint8."""
    if face == "astronaut":
        return _skimage_image("astronaut")[10:200, 150:300]
    if face == "grace_hopper":
        from matplotlib import cbook
        from PIL import Image

        with Image.open(cbook.get_sample_data("grace_hopper.jpg")) as img:
            return _as_rgb(np.asarray(img.convert("RGB")))[20:340, 140:380]
    if face.startswith("lfw:"):
        small = _as_rgb(_lfw_faces()[int(face[4:])])
        return cv2.resize(small, (120, 150), interpolation=cv2.INTER_CUBIC)
    raise ValueError(f"unknown face {face!r}")


@functools.lru_cache(maxsize=64)
def surface_texture(surface: Surface, width_m: float, height_m: float, *, seed: int) -> np.ndarray:
    """A texture (H, W, 3) uint8 for a wall or floor of the given size, tinted by its colour."""
    w = int(min(1024, max(16, round(width_m * TEXTURE_PX_PER_M))))
    h = int(min(1024, max(16, round(height_m * TEXTURE_PX_PER_M))))
    rng = np.random.default_rng(seed)
    yy, xx = np.mgrid[0:h, 0:w].astype(float) / TEXTURE_PX_PER_M  # metres
    kind = surface.texture
    if kind == "plain":
        shade = np.ones((h, w))
    elif kind == "plaster":
        shade = 0.92 + 0.08 * cv2.GaussianBlur(rng.random((h, w)), (0, 0), 2.0)
    elif kind == "brick":
        row = np.floor(yy / 0.075)
        offset = (row % 2) * 0.11
        mortar = (np.mod(yy, 0.075) < 0.01) | (np.mod(xx + offset, 0.22) < 0.01)
        shade = np.where(mortar, 1.25, 0.85 + 0.1 * rng.random((h, w)))
    elif kind == "stripes":
        shade = np.where(np.mod(xx, 0.30) < 0.15, 1.0, 0.80)
    elif kind == "tiles":
        grout = (np.mod(xx, 0.40) < 0.01) | (np.mod(yy, 0.40) < 0.01)
        shade = np.where(grout, 0.6, 1.0)
    elif kind == "wood":
        shade = 0.85 + 0.15 * np.sin(xx * 40.0 + 3.0 * np.sin(yy * 3.0)) * (np.mod(yy, 0.2) > 0.005)
    else:  # grass, gravel: grey samples from scikit-image, tiled
        sample = _skimage_image(kind)[:, :, 0].astype(float) / 255.0
        reps = (h // sample.shape[0] + 1, w // sample.shape[1] + 1)
        shade = 0.5 + np.tile(sample, reps)[:h, :w]
    rgb = np.clip(shade[:, :, None] * np.asarray(surface.colour)[None, None, :] * 255.0, 0, 255)
    return rgb.astype(np.uint8)


# ------------------------------------------------------------------------------------------------
# Bodies
# ------------------------------------------------------------------------------------------------


#: A unit quad in the local y-z plane facing +x, as a Wavefront OBJ. Seen from the +x side (a
#: viewer looking back along -x, whose left is +y) the texture appears unmirrored: its left column
#: at +y, its top row at +z. pybullet's in-memory meshes (``vertices=``) crash the EGL plugin, so
#: the quad is loaded from this file with ``meshScale`` giving its size.
QUAD_OBJ = """o quad
v 0 0.5 0.5
v 0 -0.5 0.5
v 0 -0.5 -0.5
v 0 0.5 -0.5
vt 0 1
vt 1 1
vt 1 0
vt 0 0
vn 1 0 0
f 1/1/1 2/2/1 3/3/1
f 1/1/1 3/3/1 4/4/1
"""


def _quad_visual(client: int, obj_path: Path, width_m: float, height_m: float) -> int:
    """A visual quad ``width_m`` × ``height_m`` in the local y-z plane facing +x (see :data:`QUAD_OBJ`)."""
    return pb.createVisualShape(
        pb.GEOM_MESH, fileName=str(obj_path), meshScale=[1.0, width_m, height_m],
        rgbaColor=[1, 1, 1, 1], physicsClientId=client,
    )


@dataclass
class PersonBodies:
    """The pybullet bodies of one person."""

    body_id: int
    head_id: int
    face_id: int


class Scene:
    """Builds the room and people of a scenario in a pybullet client and keeps their body ids."""

    def __init__(self, client: int, scenario: Scenario, *, seed: int = 0) -> None:
        self.client = client
        self._dir = Path(tempfile.mkdtemp(prefix="overt_attention_sim_"))
        self._textures: Dict[str, int] = {}
        self.static_ids: Dict[str, int] = {}
        self.people: Dict[str, PersonBodies] = {}
        self.body_owner: Dict[int, str] = {}  # body id -> person name
        self.shell: List[ShellQuad] = []  # walls, floor, ceiling: drawn by CameraRenderer (see shell.py)
        self._seed = seed
        self._quad_obj = self._dir / "quad.obj"
        self._quad_obj.write_text(QUAD_OBJ, encoding="ascii")
        try:
            self._build_room(scenario.room)
            for obj in scenario.objects:
                self.static_ids[f"object:{obj.name}"] = self._add_object(obj)
            for poster in scenario.posters:
                self.static_ids[f"poster:{poster.name}"] = self._add_poster(poster, scenario.room)
            for person in scenario.people:
                self._add_person(person.name, person.face, person.height_m, person.clothes_colour)
        except Exception:
            self.close()
            raise

    def close(self) -> None:
        shutil.rmtree(self._dir, ignore_errors=True)

    # -- textures ------------------------------------------------------------------------------
    def _texture(self, key: str, image: np.ndarray) -> int:
        if key not in self._textures:
            path = self._dir / f"{len(self._textures):03d}.png"
            cv2.imwrite(str(path), np.ascontiguousarray(image[:, :, ::-1]))
            self._textures[key] = pb.loadTexture(str(path), physicsClientId=self.client)
        return self._textures[key]

    def _textured_quad(self, key: str, image: np.ndarray, width_m: float, height_m: float,
                       position: Sequence[float], rotation: np.ndarray, *, thickness_m: float) -> int:
        visual = _quad_visual(self.client, self._quad_obj, width_m, height_m)
        body = self._quad_body(visual, width_m, height_m, position, rotation, thickness_m)
        pb.changeVisualShape(body, -1, textureUniqueId=self._texture(key, image), physicsClientId=self.client)
        return body

    def _quad_body(self, visual: int, width_m: float, height_m: float, position: Sequence[float],
                   rotation: np.ndarray, thickness_m: float) -> int:
        collision = pb.createCollisionShape(
            pb.GEOM_BOX, halfExtents=[thickness_m / 2, width_m / 2, height_m / 2],
            collisionFramePosition=[-thickness_m / 2, 0, 0], physicsClientId=self.client,
        )
        return pb.createMultiBody(
            0, collision, visual, basePosition=list(position),
            baseOrientation=quaternion_from_matrix(rotation), physicsClientId=self.client,
        )

    def _shell_quad(self, image: np.ndarray, width_m: float, height_m: float, position: Sequence[float],
                    rotation: np.ndarray) -> int:
        """A wall, the floor or the ceiling: drawn by CameraRenderer, so pybullet must not draw it.

        pybullet draws the collision shape of a body without a visual one, so the body gets a
        speck of a visual shape beyond the far plane instead (never drawn, a few vertices).
        """
        speck = pb.createVisualShape(pb.GEOM_SPHERE, radius=1e-4, visualFramePosition=[2 * FAR_M, 0.0, 0.0],
                                     physicsClientId=self.client)
        body = self._quad_body(speck, width_m, height_m, position, rotation, WALL_THICKNESS_M)
        self.shell.append(make_shell_quad(body, image, position, rotation, width_m, height_m))
        return body

    # -- room ----------------------------------------------------------------------------------
    def _build_room(self, room: RoomSpec) -> None:
        (x0, x1), (y0, y1), h = room.x_range_m, room.y_range_m, room.height_m
        cx, cy = (x0 + x1) / 2, (y0 + y1) / 2
        up = np.array([0.0, 0.0, 1.0])
        # Each wall faces into the room; its quad's +x is the inward normal.
        walls = {
            "front": ((x1, cy, h / 2), np.array([-1.0, 0.0, 0.0]), y1 - y0),
            "back": ((x0, cy, h / 2), np.array([1.0, 0.0, 0.0]), y1 - y0),
            "left": ((cx, y1, h / 2), np.array([0.0, -1.0, 0.0]), x1 - x0),
            "right": ((cx, y0, h / 2), np.array([0.0, 1.0, 0.0]), x1 - x0),
        }
        for i, (name, (position, normal, width)) in enumerate(walls.items()):
            surface = room.walls[name]
            image = surface_texture(surface, width, h, seed=self._seed + i)
            self.static_ids[f"wall:{name}"] = self._shell_quad(image, width, h, position, frame_from_normal(normal, up))
        floor_image = surface_texture(room.floor, x1 - x0, y1 - y0, seed=self._seed + 10)
        # The floor quad faces up (+z); its "up" in the picture is +x.
        self.static_ids["floor"] = self._shell_quad(
            floor_image, y1 - y0, x1 - x0, (cx, cy, 0.0), frame_from_normal(up, np.array([1.0, 0.0, 0.0])),
        )
        ceiling = Surface("plain", (0.95, 0.95, 0.95))
        self.static_ids["ceiling"] = self._shell_quad(
            surface_texture(ceiling, 1.0, 1.0, seed=0), y1 - y0, x1 - x0, (cx, cy, h),
            frame_from_normal(-up, np.array([1.0, 0.0, 0.0])),
        )

    def _add_object(self, obj: ObjectSpec) -> int:
        sx, sy, sz = obj.size_m
        rgba = [*obj.colour, 1.0]
        if obj.shape == "box":
            kwargs_v = dict(halfExtents=[sx / 2, sy / 2, sz / 2])
            kwargs_c = dict(halfExtents=[sx / 2, sy / 2, sz / 2])
            kind = pb.GEOM_BOX
        elif obj.shape == "cylinder":
            kwargs_v = dict(radius=sx / 2, length=sz)
            kwargs_c = dict(radius=sx / 2, height=sz)
            kind = pb.GEOM_CYLINDER
        else:
            kwargs_v = dict(radius=sx / 2)
            kwargs_c = dict(radius=sx / 2)
            kind = pb.GEOM_SPHERE
        visual = pb.createVisualShape(kind, rgbaColor=rgba, physicsClientId=self.client, **kwargs_v)
        collision = pb.createCollisionShape(kind, physicsClientId=self.client, **kwargs_c)
        return pb.createMultiBody(
            0, collision, visual, basePosition=list(obj.position_m), baseOrientation=yaw_quaternion(obj.yaw_rad),
            physicsClientId=self.client,
        )

    def _add_poster(self, poster: PosterSpec, room: RoomSpec) -> int:
        (x0, x1), (y0, y1) = room.x_range_m, room.y_range_m
        along, height = poster.centre_m
        gap = 0.01  # in front of the wall surface
        placements = {
            "front": ((x1 - gap, along, height), np.array([-1.0, 0.0, 0.0])),
            "back": ((x0 + gap, along, height), np.array([1.0, 0.0, 0.0])),
            "left": ((along, y1 - gap, height), np.array([0.0, -1.0, 0.0])),
            "right": ((along, y0 + gap, height), np.array([0.0, 1.0, 0.0])),
        }
        position, normal = placements[poster.wall]
        return self._textured_quad(
            f"poster:{poster.image}", poster_image(poster.image), poster.size_m[0], poster.size_m[1], position,
            frame_from_normal(normal, np.array([0.0, 0.0, 1.0])), thickness_m=0.005,
        )

    # -- people --------------------------------------------------------------------------------
    def _add_person(self, name: str, face: str, height_m: float, clothes: Sequence[float]) -> None:
        c = self.client
        body_len = height_m - 2 * HEAD_RADIUS_M - 0.06
        body_visual = pb.createVisualShape(pb.GEOM_CYLINDER, radius=BODY_RADIUS_M, length=body_len,
                                           rgbaColor=[*clothes, 1.0], physicsClientId=c)
        body_collision = pb.createCollisionShape(pb.GEOM_CYLINDER, radius=BODY_RADIUS_M, height=body_len,
                                                 physicsClientId=c)
        body = pb.createMultiBody(0, body_collision, body_visual, basePosition=[0, 0, body_len / 2],
                                  physicsClientId=c)
        head_visual = pb.createVisualShape(pb.GEOM_SPHERE, radius=HEAD_RADIUS_M, rgbaColor=[0.25, 0.17, 0.10, 1.0],
                                           physicsClientId=c)
        head_collision = pb.createCollisionShape(pb.GEOM_SPHERE, radius=HEAD_RADIUS_M, physicsClientId=c)
        head = pb.createMultiBody(0, head_collision, head_visual, physicsClientId=c)
        face_id = self._textured_quad(
            f"face:{face}", face_image(face), FACE_SIZE_M[0], FACE_SIZE_M[1], (0, 0, -10), np.eye(3),
            thickness_m=FACE_THICKNESS_M,
        )
        self.people[name] = PersonBodies(body, head, face_id)
        for body_id in (body, head, face_id):
            self.body_owner[body_id] = name

    def place_people(self, states: Sequence[PersonState]) -> None:
        """Move every person's bodies to their state."""
        c = self.client
        for state in states:
            bodies = self.people[state.name]
            x, y = state.position_m
            body_len = state.head_centre_m[2] - HEAD_RADIUS_M - 0.04
            pb.resetBasePositionAndOrientation(bodies.body_id, [x, y, body_len / 2 + 0.01],
                                               yaw_quaternion(state.heading_rad), physicsClientId=c)
            pb.resetBasePositionAndOrientation(bodies.head_id, list(state.head_centre_m), (0, 0, 0, 1),
                                               physicsClientId=c)
            pb.resetBasePositionAndOrientation(
                bodies.face_id, list(state.face_centre_m),
                quaternion_from_matrix(frame_from_normal(state.gaze_dir, state.face_up)), physicsClientId=c,
            )


# ------------------------------------------------------------------------------------------------
# Camera
# ------------------------------------------------------------------------------------------------


def projection_matrix(width_px: int, height_px: int, hfov_rad: float, vfov_rad: float) -> List[float]:
    """OpenGL projection (column-major, 16 floats) of an ideal pinhole with the given fields of view."""
    sx = 1.0 / math.tan(hfov_rad / 2)
    sy = 1.0 / math.tan(vfov_rad / 2)
    a = -(FAR_M + NEAR_M) / (FAR_M - NEAR_M)
    b = -2.0 * FAR_M * NEAR_M / (FAR_M - NEAR_M)
    m = np.array([[sx, 0, 0, 0], [0, sy, 0, 0], [0, 0, a, b], [0, 0, -1, 0]], dtype=float)
    return [float(v) for v in m.T.reshape(-1)]


def view_matrix(position_m: np.ndarray, rotation: np.ndarray) -> List[float]:
    """OpenGL view matrix (column-major) of a camera at ``position_m`` with REP-103 axes ``rotation``."""
    forward, up = rotation[:, 0], rotation[:, 2]
    eye = np.asarray(position_m, dtype=float)
    return list(pb.computeViewMatrix(eye.tolist(), (eye + forward).tolist(), up.tolist()))


@dataclass(frozen=True)
class Rendered:
    """A rendered image and its segmentation mask (pybullet body id per pixel, -1 for none)."""

    frame: CameraFrame
    segmentation: np.ndarray


class CameraRenderer:
    """Renders the camera view of a pybullet client with a fixed image size and field of view.

    pybullet's built-in software renderer (TinyRenderer) draws every body; the room's shell
    (walls, floor, ceiling, given by :meth:`set_shell`) is then painted into the pixels it left
    empty, by :class:`~overt_attention.sim.shell.ShellPainter` (the same picture at a third of the
    cost; see ``docs/simulator.md``). pybullet's EGL plugin loads
    on this kind of machine (Mesa llvmpipe, no GPU) but is not used: it crashes on in-memory meshes,
    renders moved bodies at wrong places, and is no faster in software (see ``docs/simulator.md``).
    ``renderer="auto"`` therefore means the built-in renderer.
    """

    def __init__(self, client: int, width_px: int, height_px: int, hfov_rad: float, vfov_rad: float, *,
                 renderer: str = "auto") -> None:
        if renderer not in ("auto", "tiny"):
            raise ValueError(f"`renderer` must be one of auto, tiny; got {renderer!r}")
        self.client = client
        self.width_px = int(width_px)
        self.height_px = int(height_px)
        self._projection = projection_matrix(self.width_px, self.height_px, hfov_rad, vfov_rad)
        self._fov_rad = (hfov_rad, vfov_rad)
        self._shell: Optional[ShellPainter] = None
        self.renderer = "tiny"

    def set_shell(self, quads: Sequence[ShellQuad]) -> None:
        """The walls, floor and ceiling this renderer draws itself (pybullet draws every other body)."""
        self._shell = ShellPainter(quads, self.width_px, self.height_px, *self._fov_rad, near_m=NEAR_M)

    def render(self, stamp_s: float, position_m: np.ndarray, rotation: np.ndarray, *,
               segmentation: bool = False) -> Rendered:
        """Render the view from a camera pose (world frame); the frame is stamped ``stamp_s``."""
        flags = 0 if segmentation else pb.ER_NO_SEGMENTATION_MASK
        _, _, rgba, depth, seg = pb.getCameraImage(
            self.width_px, self.height_px, view_matrix(position_m, rotation), self._projection,
            renderer=pb.ER_TINY_RENDERER, flags=flags, shadow=0, physicsClientId=self.client,
        )
        shape = (self.height_px, self.width_px)
        # OpenCV drops the alpha channel in 1/50 of the time numpy's strided copy takes.
        pixels = cv2.cvtColor(np.asarray(rgba, dtype=np.uint8).reshape(*shape, 4), cv2.COLOR_RGBA2RGB)
        mask = np.array(seg).reshape(shape) if segmentation else np.zeros((0, 0), int)
        if self._shell is not None:
            empty = np.asarray(depth).reshape(shape) >= EMPTY_DEPTH
            self._shell.paint(pixels, empty, position_m, rotation, mask if segmentation else None)
        return Rendered(CameraFrame(stamp_s=stamp_s, pixels=pixels), mask)
