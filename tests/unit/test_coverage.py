"""The coverage measure and the seeded scene generator."""

from __future__ import annotations

import math

import numpy as np
import pytest

from overt_attention.evaluation.coverage import (
    SceneObject,
    SceneRanges,
    coverage_report,
    faces_in_view,
    generate_scene,
    render_scene,
)
from overt_attention.perception.geometry import CameraModel
from overt_attention.types import HeadPose

CAMERA = CameraModel.from_fov(160, 120, 56.3, 43.7)


def three():
    grey = (0.9, 0.9, 0.9)
    return [SceneObject("a", -20.0, -5.0, 2.0, grey), SceneObject("b", 0.0, -5.0, 4.0, grey),
            SceneObject("c", 20.0, -5.0, 3.0, grey)]


def test_perfect_scan_covers_everything_without_revisits():
    r = coverage_report(three(), [(-20.0, -5.0), (0.0, -5.0), (20.0, -5.0), (-20.0, -5.0)])
    assert r.covered_fraction == 1.0
    assert r.fixations_to_cover == 3
    assert r.revisits_before_cover == 0 and r.counted_fixations == 3
    assert r.hit_fraction == 1.0
    assert r.distances_deg[:3] == (0.0, 0.0, 0.0)
    assert r.visited == (0, 1, 2, 0)


def test_revisits_and_misses_are_counted():
    # a, a (revisit), nothing (miss), b, b (revisit), c: covered at the sixth.
    fixes = [(-20.0, -5.0), (-19.0, -5.0), (-10.0, -5.0), (0.0, -5.0), (1.0, -6.0), (20.0, -5.0)]
    r = coverage_report(three(), fixes)
    assert r.visited == (0, 0, None, 1, 1, 2)
    assert r.revisits_before_cover == 2 and r.counted_fixations == 6
    assert r.revisit_fraction == pytest.approx(2 / 6)
    assert r.fixations_to_cover == 6 and r.covered_fraction == 1.0
    assert r.hit_fraction == pytest.approx(5 / 6)
    # The miss at yaw -10: 10 deg from a's centre (radius 2) and 10 from b's (radius 4) -> 6 deg from b's edge.
    assert r.distances_deg[2] == pytest.approx(6.0, abs=0.05)


def test_margin_is_one_degree_beyond_the_radius():
    objs = three()
    inside = coverage_report(objs, [(-20.0 + 2.9, -5.0)])
    outside = coverage_report(objs, [(-20.0 + 3.2, -5.0)])
    assert inside.visited == (0,) and outside.visited == (None,)


def test_coverage_counts_only_the_first_2n_fixations():
    fixes = [(-20.0, -5.0)] * 6 + [(0.0, -5.0), (20.0, -5.0)]
    r = coverage_report(three(), fixes)
    assert r.window == 6
    assert r.covered_fraction == pytest.approx(1 / 3)
    assert r.fixations_to_cover == 8            # reached, but late
    assert r.revisits_before_cover == 5 and r.counted_fixations == 8


def test_uncovered_scan_counts_revisits_over_the_window():
    r = coverage_report(three(), [(-20.0, -5.0)] * 10)
    assert r.fixations_to_cover is None
    assert r.counted_fixations == 6 and r.revisits_before_cover == 5


def test_bad_inputs():
    with pytest.raises(ValueError, match="objects"):
        coverage_report([], [(0.0, 0.0)])
    with pytest.raises(ValueError, match="finite"):
        coverage_report(three(), [(math.nan, 0.0)])
    with pytest.raises(ValueError, match="margin"):
        coverage_report(three(), [], margin_deg=-1.0)


@pytest.mark.parametrize("seed", range(20))
def test_generated_scenes_respect_their_ranges(seed):
    ranges = SceneRanges()
    people = seed % 3
    scene = generate_scene(seed, n_people=people)
    assert ranges.n_objects[0] <= scene.n_objects <= ranges.n_objects[1]
    assert sum(o.is_person for o in scene.objects) == people
    for i, a in enumerate(scene.objects):
        assert ranges.yaw_deg[0] <= a.yaw_deg <= ranges.yaw_deg[1]
        assert ranges.pitch_deg[0] <= a.pitch_deg <= ranges.pitch_deg[1]
        lo, hi = ranges.person_radius_deg if a.is_person else ranges.radius_deg
        assert lo <= a.radius_deg <= hi
        if not a.is_person:
            contrast = abs(float(np.mean(a.rgb)) - scene.background_rgb[0])
            assert contrast >= ranges.contrast[0] - 0.01
        for b in scene.objects[i + 1:]:
            gap = math.degrees(math.acos(min(1.0, float(a.direction @ b.direction)))) - a.radius_deg - b.radius_deg
            assert gap >= ranges.min_gap_deg - 1e-9


def test_scenes_are_seeded_and_vary():
    assert generate_scene(7) == generate_scene(7)
    sizes = {generate_scene(s).n_objects for s in range(40)}
    assert sizes == set(range(3, 9))              # every count from 3 to 8 occurs
    radii = [o.radius_deg for s in range(40) for o in generate_scene(s).objects]
    assert max(radii) - min(radii) > 3.0


def test_impossible_ranges_are_reported():
    with pytest.raises(ValueError, match="cannot place"):
        generate_scene(1, n_objects=8, ranges=SceneRanges(yaw_deg=(-2.0, 2.0), pitch_deg=(-2.0, 2.0)))
    with pytest.raises(ValueError, match="n_people"):
        generate_scene(1, n_objects=3, n_people=4)


def test_render_puts_objects_where_the_head_looks():
    scene = generate_scene(3, n_objects=4)
    target = scene.objects[0]
    head = HeadPose(pitch_rad=math.radians(target.pitch_deg), yaw_rad=math.radians(target.yaw_deg))
    image = render_scene(scene, CAMERA, head, 0.0)
    assert image.shape == (120, 160, 3) and image.dtype == np.uint8
    centre = image[60, 80].astype(float) / 255.0
    assert np.allclose(centre, target.rgb, atol=0.01)
    # The same object seen after a base turn of +30 deg with the head counter-turned: same pixels.
    turned = render_scene(scene, CAMERA, HeadPose(pitch_rad=head.pitch_rad, yaw_rad=head.yaw_rad - math.radians(30.0)),
                          math.radians(30.0))
    assert np.array_equal(image, turned)
    noisy = render_scene(scene, CAMERA, head, 0.0, rng=np.random.default_rng(0))
    assert 0 < np.abs(noisy.astype(int) - image.astype(int)).mean() < 5


def test_faces_in_view_are_the_visible_people():
    scene = generate_scene(11, n_objects=5, n_people=2)
    person = scene.objects[0]
    head = HeadPose(pitch_rad=math.radians(person.pitch_deg), yaw_rad=math.radians(person.yaw_deg))
    boxes = faces_in_view(scene, CAMERA, head, 0.0)
    names = [b.name for b in boxes]
    assert person.name in names
    box = boxes[names.index(person.name)]
    assert box.x_px == pytest.approx(80.0, abs=0.5) and box.y_px == pytest.approx(60.0, abs=0.5)
    assert box.width_px == pytest.approx(2 * math.radians(person.radius_deg) * CAMERA.fx_px)
    away = faces_in_view(scene, CAMERA, HeadPose(pitch_rad=0.0, yaw_rad=head.yaw_rad + math.pi), 0.0)
    assert all(b.name != person.name for b in away)
