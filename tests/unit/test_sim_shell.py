"""The shell painter draws a textured quad as pybullet's TinyRenderer does (sim/shell.py).

Seeded random quads and camera poses, including quads that cross the near plane or lie behind the
camera: the painter's pixels must match TinyRenderer's drawing of the same quad, texture and light.
"""

from __future__ import annotations

import math

import cv2
import numpy as np
import pybullet as pb
import pytest

from overt_attention.sim.render import EMPTY_DEPTH, NEAR_M, QUAD_OBJ, CameraRenderer, frame_from_normal, quaternion_from_matrix
from overt_attention.sim.shell import ShellPainter, light_intensity, make_shell_quad

W, H = 160, 120
HFOV, VFOV = math.radians(56.3), math.radians(43.7)


def _camera_rotation(yaw: float, pitch: float) -> np.ndarray:
    forward = np.array([math.cos(pitch) * math.cos(yaw), math.cos(pitch) * math.sin(yaw), -math.sin(pitch)])
    return frame_from_normal(forward, np.array([0.0, 0.0, 1.0]))


@pytest.mark.parametrize("seed", range(6))
def test_painter_matches_tinyrenderer_on_a_random_quad(seed, tmp_path):
    rng = np.random.default_rng(seed)
    texture = rng.integers(0, 256, (int(rng.integers(8, 90)), int(rng.integers(8, 90)), 3), dtype=np.uint8)
    width_m, height_m = rng.uniform(0.5, 6.0, size=2)
    normal = rng.normal(size=3)
    up = rng.normal(size=3)
    rotation = frame_from_normal(normal, up)
    centre = rng.uniform(-1.0, 1.0, size=3)
    obj = tmp_path / "quad.obj"
    obj.write_text(QUAD_OBJ, encoding="ascii")
    png = tmp_path / "texture.png"
    cv2.imwrite(str(png), np.ascontiguousarray(texture[:, :, ::-1]))
    client = pb.connect(pb.DIRECT)
    try:
        visual = pb.createVisualShape(pb.GEOM_MESH, fileName=str(obj), meshScale=[1.0, width_m, height_m],
                                      rgbaColor=[1, 1, 1, 1], physicsClientId=client)
        body = pb.createMultiBody(0, -1, visual, basePosition=list(centre),
                                  baseOrientation=quaternion_from_matrix(rotation), physicsClientId=client)
        pb.changeVisualShape(body, -1, textureUniqueId=pb.loadTexture(str(png), physicsClientId=client),
                             physicsClientId=client)
        renderer = CameraRenderer(client, W, H, HFOV, VFOV)
        painter = ShellPainter([make_shell_quad(body, texture, centre, rotation, width_m, height_m)], W, H, HFOV, VFOV,
                               near_m=NEAR_M)
        compared = 0
        for _ in range(6):
            # From the quad's lit side, at 0.3-4 m, looking roughly at it (sometimes past or away from it).
            eye = centre + rotation[:, 0] * rng.uniform(0.3, 4.0) + rotation[:, 1:] @ rng.uniform(-2.0, 2.0, size=2)
            to_quad = centre - eye
            yaw = math.atan2(to_quad[1], to_quad[0]) + rng.uniform(-1.2, 1.2)
            pitch = -math.atan2(to_quad[2], math.hypot(to_quad[0], to_quad[1])) + rng.uniform(-0.8, 0.8)
            camera = _camera_rotation(yaw, pitch)
            reference = renderer.render(0.0, eye, camera, segmentation=True)
            drawn_ref = reference.segmentation == body
            painted = np.full((H, W, 3), 255, np.uint8)
            mask = np.full((H, W), -1, int)
            painter.paint(painted, np.ones((H, W), bool), eye, camera, mask)
            drawn = mask == body
            # The outlines may differ by up to two pixels (edge rules, near-plane clipping), nowhere else.
            kernel = np.ones((5, 5), np.uint8)
            ref = drawn_ref.astype(np.uint8)
            edge = (cv2.dilate(ref, kernel) != cv2.erode(ref, kernel))
            bad = (drawn != drawn_ref) & ~edge
            assert not bad.any(), "coverage differs away from the outline"
            assert (drawn != drawn_ref).sum() <= 0.5 * edge.sum()
            both = drawn & drawn_ref
            if both.sum() < 50:
                continue
            equal = (painted[both] == reference.frame.pixels[both]).all(axis=1)
            assert equal.mean() >= 0.97, f"only {equal.mean():.1%} of the quad's pixels equal"
            compared += 1
        assert compared >= 1
    finally:
        pb.disconnect(client)


def test_light_intensity_of_the_ceiling_and_a_wall_facing_the_light():
    # The ceiling faces down: no diffuse light, only ambient and the specular of a reflection that
    # points up (TinyRenderer's world-z specular).
    light = np.array([-50.0, 30.0, 100.0]) / np.linalg.norm([-50.0, 30.0, 100.0])
    assert light_intensity(np.array([0.0, 0.0, -1.0])) == pytest.approx(0.6 + 0.05 * light[2] ** 2)
    assert light_intensity(light) == pytest.approx(0.6 + 0.35 + 0.05 * light[2] ** 2)
    assert light_intensity(-light) == pytest.approx(0.6 + 0.05 * light[2] ** 2)  # reflected upwards


def test_empty_pixels_only_are_painted():
    painter = ShellPainter([make_shell_quad(7, np.full((4, 4, 3), 200, np.uint8), (2.0, 0.0, 0.0),
                                            frame_from_normal(np.array([-1.0, 0.0, 0.0]), np.array([0.0, 0.0, 1.0])),
                                            10.0, 10.0)], W, H, HFOV, VFOV, near_m=NEAR_M)
    image = np.zeros((H, W, 3), np.uint8)
    empty = np.ones((H, W), bool)
    empty[:, : W // 2] = False
    painter.paint(image, empty, np.zeros(3), np.eye(3))
    assert (image[:, : W // 2] == 0).all()
    assert (image[:, W // 2:] > 0).all()  # the quad fills the view
    assert EMPTY_DEPTH < 1.0
