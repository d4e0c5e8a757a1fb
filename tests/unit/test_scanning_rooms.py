"""Scanning in the simulator's rooms: the coverage measure on rooms, for the default model and Itti-Koch.

Rooms are drawn from seeds (``overt_attention.sim.room_scan.generate_room``: a plain room with 3-8
solids and posters, 2.2-3.6 m away, inside the scan range, at least 6 deg apart, nobody in it) and
the shipped ``busy_room`` is scanned too, without its people (a person outranks every object, which
the scanning simulator tests check). The real controller scans in the simulator with its rendered
camera; a fixation is where the optical axis points once the head has settled. Seeds 0-17 are the
test seeds: no setting was chosen on them (the default model's combination was chosen on seeds
100-129 and the synthetic scenes' seeds 1000-1011, docs/saliency.md).

What rooms show (docs/saliency.md): the grey spectral residual misses an object whose luminance is
close to the wall's (a yellow box on beige plaster). The default, spectral residual on opponent
colour channels, sees it, but puts a large box's salience at its corners (spectral residual keeps
edges, not uniform insides); the attended object's extent is therefore taken from the image too
(``overt_attention.attention.image_regions``: the bounded uniform colour regions under the winner's
proto-object), and the gaze aims at their centre and inhibits them whole (tolerance chosen on room
seeds 100-159 and synthetic seeds 1000-1011). Seeds 0-17: covered 0.986, revisits before coverage
9.1 % (9 of 99 fixations counted), on objects 92.9 %, within the issue's bounds; one room (seed 16: a 6.7-deg box at the range's end, first seen cut by the image's edge; the
scan goes back to places seen earlier beside it, 2.6 and 6.7 deg outside its disc, and never
fixates it) holds 3 of the 9 revisits and the only object not covered.
"""

from __future__ import annotations

import dataclasses
import functools

import pytest

from overt_attention.evaluation.scan_trial import summarise

room_scan = pytest.importorskip("overt_attention.sim.room_scan", reason="the simulator needs pybullet")
sim_world = pytest.importorskip("overt_attention.sim.world", reason="the simulator needs pybullet")

ROOM_SEEDS = tuple(range(18))
ITTI_SEEDS = tuple(range(6))


@functools.lru_cache(maxsize=None)
def room_trial(seed: int):
    return room_scan.run_room_trial(room_scan.generate_room(seed), seed=seed)


@functools.lru_cache(maxsize=None)
def shipped_trial(name: str):
    from overt_attention.sim.scenario import load_scenario

    scenario = dataclasses.replace(load_scenario(name), people=())
    return room_scan.run_room_trial(scenario)


@pytest.fixture(scope="module")
def trials():
    try:
        return [room_trial(seed) for seed in ROOM_SEEDS] + [shipped_trial("busy_room")]
    except sim_world.SimModelMissingError as error:
        pytest.skip(str(error))


def test_generated_rooms_hold_what_was_drawn_inside_the_scan_range():
    for seed in ROOM_SEEDS:
        scenario = room_scan.generate_room(seed)
        objects = room_scan.room_objects(scenario, (0.05, 0.0, 1.2))
        assert 3 <= len(objects) <= 8
        assert all(room_scan.in_scan_range(o, (-33.4, 33.4), (-17.2, 0.0)) for o in objects), objects
        assert room_scan.generate_room(seed) == scenario  # the seed decides everything


def _print(trials, label):
    for t in trials:
        print(f"{label} {t.scenario}: {t.report.summary()}  objects {[o.name for o in t.objects]}")
    s = summarise(trials)
    print(f"{label}: {int(s['trials'])} rooms: covered mean {s['covered_mean']:.3f} (worst {s['covered_min']:.2f}), "
          f"revisits before coverage {100 * s['revisit_fraction']:.1f} % of fixations, "
          f"on objects {100 * s['hit_fraction']:.1f} %, 90th percentile distance {s['distance_p90_deg']:.2f} deg")
    assert all(len(t.fixations_deg) == 2 * t.report.n_objects for t in trials)
    return s


def test_the_default_model_covers_rooms_on_objects_once_before_revisiting(trials):
    # Measured on seeds 0-17 and busy_room: covered 0.987 (worst room 0.75), revisits before coverage
    # 8.8 %, on objects 93.2 % (seeds 0-17 alone: 0.986, 9.1 %, 92.9 %; before the extent from the
    # image: 0.944, 11.9 %, 83.0 %). Asserted at the bounds.
    s = _print(trials, "colourSpectralResidual")
    assert s["covered_mean"] >= 0.9
    assert s["revisit_fraction"] <= 0.10
    assert s["hit_fraction"] >= 0.90


def test_a_colour_model_covers_every_room_once_before_revisiting():
    # Seeds 0-5 with Itti-Koch: covered 1.00 in every room, revisits 0.0 %, on objects 95.3 % (before the
    # extent from the image: 1.00, 5.3 %, 87.5 %).
    try:
        trials = [room_scan.run_room_trial(room_scan.generate_room(seed), seed=seed,
                                           overrides={"saliencyModel": "ittiKoch"}) for seed in ITTI_SEEDS]
    except sim_world.SimModelMissingError as error:
        pytest.skip(str(error))
    s = _print(trials, "ittiKoch")
    assert s["covered_min"] >= 0.9
    assert s["revisit_fraction"] <= 0.10
    assert s["hit_fraction"] >= 0.90
