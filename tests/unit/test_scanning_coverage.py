"""Scanning covers a scene: every salient object once before any is looked at again.

Scenes are drawn from seeds (``overt_attention.evaluation.coverage.generate_scene``: 3-8 discs of 1.5-5 deg
radius and contrast 0.3-0.7 on a plain background, at least 6 deg apart, a person's face in every
third) and scanned with the shipped settings by ``overt_attention.evaluation.scan_trial`` (the controller, its
motion layer and a simulated head at 15 Hz). The proto-object settings were chosen on seeds
1000-1019 (``docs/saliency.md``); these seeds played no part in that choice.

Done when (issue 14): coverage >= 0.9 of N within 2N fixations, revisits before coverage <= 10 %
of the fixations, >= 90 % of fixations within an object's radius plus 1 deg.
"""

from __future__ import annotations

import functools

import pytest

from overt_attention.evaluation.coverage import Scene, SceneObject, generate_scene
from overt_attention.evaluation.scan_trial import run_scan_trial, summarise

TEST_SEEDS = tuple(range(12))


@functools.lru_cache(maxsize=None)
def trial(seed: int):
    return run_scan_trial(generate_scene(seed, n_people=1 if seed % 3 == 0 else 0))


@pytest.fixture(scope="module")
def trials():
    return [trial(seed) for seed in TEST_SEEDS]


def test_seeded_scenes_are_covered_without_revisits_and_on_objects(trials):
    for seed, t in zip(TEST_SEEDS, trials):
        print(f"seed {seed:2d}: {t.report.summary()}")
    s = summarise(trials)
    print(f"{int(s['trials'])} scenes: covered mean {s['covered_mean']:.3f} (worst {s['covered_min']:.2f}), "
          f"revisits before coverage {100 * s['revisit_fraction']:.1f} % of fixations, "
          f"on objects {100 * s['hit_fraction']:.1f} %, 90th percentile distance {s['distance_p90_deg']:.2f} deg")
    assert {t.report.n_objects for t in trials} >= {3, 8}  # the range's ends occur
    assert all(len(t.fixations_deg) == 2 * t.report.n_objects for t in trials)
    assert all(t.report.covered_fraction >= 0.9 for t in trials), [t.report.summary() for t in trials]
    assert s["revisit_fraction"] <= 0.10
    assert s["hit_fraction"] >= 0.90


def test_people_are_looked_at_first(trials):
    with_people = [(seed, t) for seed, t in zip(TEST_SEEDS, trials) if seed % 3 == 0]
    assert len(with_people) == 4
    for seed, t in with_people:
        person = next(k for k, name in enumerate(t.report.names) if name.startswith("person"))
        assert t.report.visited[0] == person, (seed, t.report.visited)


def five_discs(radius_deg: float) -> Scene:
    """The issue's scene: five well-separated salient discs across the scan range, plain background."""
    grey = (0.85, 0.85, 0.85)
    yaws = (-30.0, -15.0, 0.0, 15.0, 30.0)
    return Scene(tuple(SceneObject(f"disc{k}", yaw, -8.0, radius_deg, grey) for k, yaw in enumerate(yaws)),
                 (0.2, 0.2, 0.2))


@pytest.mark.parametrize("radius_deg", [2.0, 4.5])
def test_five_discs_are_each_visited_before_any_is_revisited(radius_deg):
    result = run_scan_trial(five_discs(radius_deg), n_fixations=10)
    visited = result.report.visited
    print(f"five discs of {radius_deg} deg: {visited}")
    assert sorted(visited[:5]) == [0, 1, 2, 3, 4]      # the outermost discs included
    assert None not in visited


def test_an_object_cut_by_the_image_edge_is_one_object_once_in_view():
    # At the start (head yaw 0, 56-deg camera) the large disc at yaw 26 reaches past the image's edge.
    grey = (0.8, 0.8, 0.8)
    scene = Scene((SceneObject("edge", 26.0, -8.0, 4.8, grey), SceneObject("left", -12.0, -6.0, 2.5, grey),
                   SceneObject("low", 5.0, -14.0, 2.0, grey)), (0.2, 0.2, 0.2))
    result = run_scan_trial(scene, n_fixations=6)
    visited = result.report.visited
    print(f"edge scene: {visited}, {result.report.summary()}")
    assert sorted(visited[:3]) == [0, 1, 2]
