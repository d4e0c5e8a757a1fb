"""The face-detector stand-in reports faces where the renderer draws them (issue 3: within 2 px)."""

import math

import numpy as np
import pytest

from overt_attention.sim.scenario import parse_scenario
from overt_attention.sim.world import SimWorld
from overt_attention.types import HeadTrajectory, TrajectoryPoint

SCENE = """
duration_s: 10
room: {{x_range_m: [-3, 5], y_range_m: [-3, 3]}}
posters:
  - {{name: p, image: coffee, wall: front, centre_m: [1.5, 1.5], size_m: [0.9, 0.6]}}
people:
  - {{name: a, face: astronaut, position_m: [2.0, 0.35], height_m: 1.70, looks_at_robot: always}}
  - {{name: b, face: grace_hopper, position_m: [3.0, -0.6], height_m: 1.55, facing: 170}}
  - {{name: c, face: "lfw:5", position_m: [1.4, -0.25], height_m: 1.35}}
camera: {{name: FrontCamera, width_px: {w}, height_px: {h}, rate_hz: 10}}
face_detector: {{latency_s: 0.0, integer_pixels: {integer}, max_face_angle_deg: 80}}
"""


def _world(width_px, height_px, integer):
    text = SCENE.format(w=width_px, h=height_px, integer="true" if integer else "false")
    return SimWorld(parse_scenario(text, source="render_test"), seed=1)


def _mask_centre(mask, body_id):
    rows, cols = np.nonzero(mask == body_id)
    if rows.size == 0:
        return None
    # Bounding box of the drawn pixels, in continuous coordinates (pixel c covers [c, c + 1)).
    return (cols.min() + cols.max() + 1) / 2.0, (rows.min() + rows.max() + 1) / 2.0, (cols, rows)


@pytest.mark.parametrize("width_px,height_px", [(320, 240), (640, 480)])
@pytest.mark.parametrize("integer", [False, True])
def test_centroids_agree_with_rendered_faces(width_px, height_px, integer):
    world = _world(width_px, height_px, integer)
    try:
        rng = np.random.default_rng(3)
        checked = 0
        t = 0.0
        for _ in range(4):
            yaw, pitch = rng.uniform(-0.25, 0.25), rng.uniform(-0.30, 0.05)
            world.apply_head_goal(HeadTrajectory(t, (TrajectoryPoint(0.3, pitch, yaw),)))
            t += 1.0  # a whole number of camera periods: the last step lands on a camera frame
            world.step(t)
            frames = [f for f in world.poll_faces(t) if f.stamp_s == pytest.approx(t)]
            rendered = world.render_with_mask()
            assert rendered.frame.pixels.shape == (height_px, width_px, 3)
            assert rendered.frame.pixels.dtype == np.uint8
            assert rendered.frame.stamp_s == pytest.approx(t)
            reported = {face.label: face for frame in frames for face in frame.faces}
            for name, face_id in world.face_body_ids.items():
                drawn = _mask_centre(rendered.segmentation, face_id)
                label = world.scenario.person(name).label
                if drawn is None:
                    assert label not in reported, f"{name} reported but not drawn"
                    continue
                x, y, (cols, rows) = drawn
                touches_border = cols.min() == 0 or rows.min() == 0 or cols.max() == width_px - 1 or rows.max() == height_px - 1
                if touches_border or label not in reported:
                    continue
                face = reported[label]
                assert abs(face.x_px - x) <= 2.0 and abs(face.y_px - y) <= 2.0, (name, face, (x, y))
                assert face.width_px == pytest.approx(cols.max() + 1 - cols.min(), abs=3.0)
                assert face.height_px == pytest.approx(rows.max() + 1 - rows.min(), abs=3.0)
                if integer:
                    assert face.x_px == math.floor(face.x_px)
                checked += 1
        assert checked >= 5, f"only {checked} faces compared"
    finally:
        world.close()


def test_face_turned_away_is_drawn_as_back_of_head_and_not_reported():
    world = _world(320, 240, False)
    try:
        world.step(0.0)
        rendered = world.render_with_mask()
        frames = world.poll_faces(0.0)
        labels = {face.label for frame in frames for face in frame.faces}
        # b faces 170° (away from the robot): its face quad is hidden behind its head.
        assert _mask_centre(rendered.segmentation, world.face_body_ids["b"]) is None
        assert world.scenario.person("b").label not in labels
        assert world.scenario.person("a").label in labels
    finally:
        world.close()
