"""The room's shell (walls, floor, ceiling) drawn by the camera renderer itself, not by pybullet.

Why: in pybullet's software renderer (TinyRenderer) every pixel costs a full fragment shader, and
the shell covers every pixel of every frame: it was about 70 % of a 320 × 240 frame of busy_room.
A shell quad is flat, textured and lit by one directional light, so its picture is its texture
seen through a homography, times one light intensity that never changes: the texture is shaded
once (cached), and each frame only warps the quads in view (OpenCV, nearest texel, as
TinyRenderer samples). Objects, posters, people and the robot are still drawn by pybullet; as
all of them are inside the room, they cover the shell wherever they were drawn.

The intensity is TinyRenderer's for a flat face (pybullet 3.2): ambient 0.6, plus diffuse 0.35
and specular 0.05 (exponent 2) capped at 0.4, with pybullet's default light direction for a z-up
world, (-50, 30, 100) normalised, fixed in the world.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import List, Optional, Sequence, Tuple

import cv2
import numpy as np

LIGHT_DIRECTION = np.array([-50.0, 30.0, 100.0]) / np.linalg.norm([-50.0, 30.0, 100.0])
AMBIENT, DIFFUSE, SPECULAR, SPECULAR_EXPONENT = 0.6, 0.35, 0.05, 2.0
#: Polygons are clipped to the view plus this margin (px), so projected corners stay small numbers.
CLIP_MARGIN_PX = 4.0
_SUBPIXEL_BITS = 4
#: Where TinyRenderer samples output pixel (i, j), in continuous image coordinates (pixel (i, j)
#: covers [i, i + 1) x [j, j + 1)): at (i, j + 1), its rows being flipped after drawing. Measured
#: against its images: with these offsets 98-99 % of the shell's pixels are equal.
PIXEL_OFFSET = (0.0, 1.0)
#: TinyRenderer truncates texture coordinates (texel k covers [k, k + 1)); OpenCV's nearest
#: texel rounds (texel k centred at k): half a texel between the two.
TEXEL_OFFSET = (0.5, 0.5)


def light_intensity(normal: np.ndarray) -> float:
    """TinyRenderer's intensity of a flat face with this world normal (see the module docstring)."""
    n = np.asarray(normal, dtype=float) / np.linalg.norm(normal)
    n_dot_l = float(n @ LIGHT_DIRECTION)
    reflection = 2.0 * n_dot_l * n - LIGHT_DIRECTION
    reflection /= np.linalg.norm(reflection)
    specular = max(float(reflection[2]), 0.0) ** SPECULAR_EXPONENT
    return AMBIENT + min(max(n_dot_l, 0.0) * DIFFUSE + specular * SPECULAR, 1.0 - AMBIENT)


def shade(texture: np.ndarray, intensity: float) -> np.ndarray:
    """The texture as lit: each channel times the intensity, truncated, as TinyRenderer does."""
    return (texture.astype(np.float32) * np.float32(intensity)).astype(np.uint8)


@dataclass(frozen=True)
class ShellQuad:
    """One shell quad: its body (for the segmentation mask), its lit texture and its world corners.

    ``corners_m`` (4 × 3) are the world points of the texture's top-left, top-right, bottom-right
    and bottom-left corners.
    """

    body_id: int
    texture: np.ndarray
    corners_m: np.ndarray


def make_shell_quad(body_id: int, texture: np.ndarray, centre_m: Sequence[float], rotation: np.ndarray,
                    width_m: float, height_m: float) -> ShellQuad:
    """A quad in its local y-z plane facing +x (``render.QUAD_OBJ``'s layout: texture left at +y, top at +z)."""
    local = np.array([[0.0, 0.5, 0.5], [0.0, -0.5, 0.5], [0.0, -0.5, -0.5], [0.0, 0.5, -0.5]])
    local[:, 1] *= width_m
    local[:, 2] *= height_m
    corners = np.asarray(centre_m, dtype=float) + local @ np.asarray(rotation, dtype=float).T
    return ShellQuad(body_id, shade(texture, light_intensity(rotation[:, 0])), corners)


def _copy_masked(source: np.ndarray, mask: np.ndarray, target: np.ndarray) -> None:
    """``target[mask] = source[mask]`` in place (OpenCV's masked copy: 50x numpy's ``copyto`` with
    a broadcast mask); a copy OpenCV had to make of the view is written back."""
    result = cv2.copyTo(source, mask, target)
    if result.__array_interface__["data"][0] != target.__array_interface__["data"][0]:
        target[...] = result


class ShellPainter:
    """Draws the shell quads for one image size and pinhole (focal lengths from the fields of view)."""

    def __init__(self, quads: Sequence[ShellQuad], width_px: int, height_px: int, hfov_rad: float,
                 vfov_rad: float, near_m: float) -> None:
        self.quads = list(quads)
        self.width_px, self.height_px = int(width_px), int(height_px)
        self.fx = (self.width_px / 2) / np.tan(hfov_rad / 2)
        self.fy = (self.height_px / 2) / np.tan(vfov_rad / 2)
        self.cx, self.cy = self.width_px / 2, self.height_px / 2
        self.near_m = float(near_m)
        m, w, h = CLIP_MARGIN_PX, self.width_px, self.height_px
        # Half-spaces a . X + b >= 0 in camera coordinates (x forward, y left, z up): in front of
        # the near plane, and inside the view widened by the margin (u = cx - fx y / x, v likewise).
        self._planes = np.array([
            [1.0, 0.0, 0.0, -self.near_m],
            [self.cx + m, -self.fx, 0.0, 0.0],  # u >= -m
            [w + m - self.cx, self.fx, 0.0, 0.0],  # u <= W + m
            [self.cy + m, 0.0, -self.fy, 0.0],  # v >= -m
            [h + m - self.cy, 0.0, self.fy, 0.0],  # v <= H + m
        ])
        # Output pixel (i, j) stands for the image point (i, j) + PIXEL_OFFSET.
        px, py = PIXEL_OFFSET
        self._to_pixels = np.array([[self.cx - px, -self.fx, 0.0], [self.cy - py, 0.0, -self.fy], [1.0, 0.0, 0.0]])

    def _clip(self, points: np.ndarray) -> np.ndarray:
        """Sutherland-Hodgman: the polygon (camera coordinates) inside every half-space."""
        for plane in self._planes:
            if len(points) == 0:
                break
            values = points @ plane[:3] + plane[3]
            out = []
            for i in range(len(points)):
                j = (i + 1) % len(points)
                if values[i] >= 0:
                    out.append(points[i])
                if (values[i] >= 0) != (values[j] >= 0):
                    out.append(points[i] + (points[j] - points[i]) * (values[i] / (values[i] - values[j])))
            points = np.array(out)
        return points

    def paint(self, out_rgb: np.ndarray, empty: np.ndarray, position_m: np.ndarray, rotation: np.ndarray,
              segmentation: Optional[np.ndarray] = None) -> None:
        """Draw the shell into the pixels of ``out_rgb`` marked ``empty`` (and their body ids)."""
        world_to_camera = np.asarray(rotation, dtype=float).T
        empty = np.asarray(empty, dtype=bool)
        eye = np.asarray(position_m, dtype=float)
        drawn: List[Tuple[float, ShellQuad, np.ndarray, np.ndarray]] = []
        for quad in self.quads:
            camera = (quad.corners_m - eye) @ world_to_camera.T
            polygon = self._clip(camera)
            if len(polygon) < 3:
                continue
            drawn.append((float(np.min(np.linalg.norm(camera, axis=1))), quad, camera, polygon))
        for _, quad, camera, polygon in sorted(drawn, key=lambda item: -item[0]):  # far to near
            pixels = polygon @ self._to_pixels.T
            pixels = pixels[:, :2] / pixels[:, 2:3]
            # Only the polygon's bounding box is warped and masked.
            x0, y0 = (max(0, int(np.floor(v))) for v in pixels.min(axis=0))
            x1 = min(self.width_px, int(np.ceil(pixels[:, 0].max())) + 1)
            y1 = min(self.height_px, int(np.ceil(pixels[:, 1].max())) + 1)
            if x1 <= x0 or y1 <= y0:
                continue
            mask = np.zeros((y1 - y0, x1 - x0), np.uint8)
            corners = np.round((pixels - (x0, y0)) * (1 << _SUBPIXEL_BITS)).astype(np.int32)
            cv2.fillPoly(mask, [corners], 1, lineType=cv2.LINE_8, shift=_SUBPIXEL_BITS)
            np.bitwise_and(mask, empty[y0:y1, x0:x1].view(np.uint8), out=mask)
            shift = np.array([[1.0, 0.0, -x0], [0.0, 1.0, -y0], [0.0, 0.0, 1.0]])
            warped = cv2.warpPerspective(quad.texture, shift @ self._homography(quad, camera), (x1 - x0, y1 - y0),
                                         flags=cv2.INTER_NEAREST, borderMode=cv2.BORDER_REPLICATE)
            _copy_masked(warped, mask, out_rgb[y0:y1, x0:x1])
            if segmentation is not None:
                segmentation[y0:y1, x0:x1][mask.view(bool)] = quad.body_id

    def _homography(self, quad: ShellQuad, camera: np.ndarray) -> np.ndarray:
        """Texture pixel (OpenCV's convention: texel k centred at k) -> output pixel."""
        h, w = quad.texture.shape[:2]
        top_left, top_right, bottom_left = camera[0], camera[1], camera[3]
        texel_to_camera = np.column_stack([(top_right - top_left) / w, (bottom_left - top_left) / h, top_left])
        tx, ty = TEXEL_OFFSET
        texel_to_camera = texel_to_camera @ np.array([[1.0, 0.0, tx], [0.0, 1.0, ty], [0.0, 0.0, 1.0]])
        return self._to_pixels @ texel_to_camera
