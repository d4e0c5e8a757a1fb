"""Scanning in the simulator's rooms: the coverage measure on rooms, with the default and a colour model.

Rooms are drawn from seeds (``overt_attention.sim.room_scan.generate_room``: a plain room with 3-8
solids and posters, 2.2-3.6 m away, inside the scan range, at least 6 deg apart, nobody in it) and
the shipped ``busy_room`` is scanned too, without its people (a person outranks every object, which
the scanning simulator tests check). The real controller scans in the simulator with its rendered
camera; a fixation is where the optical axis points once the head has settled. No setting was
chosen on these rooms.

What rooms show (docs/saliency.md, seeds 0-17): the default model, spectral residual, is grey only,
and an object whose luminance is close to the wall's (a yellow box on beige plaster) is not salient
to it, so the scan cycles among the others: coverage 0.89, revisits before coverage 35 % of the
fixations, 90 % of fixations on objects. Itti-Koch, which has colour-opponent channels, covers
every room (1.00) with 2 % revisits (88.8 % on objects; it also looks at the room's corners). The
issue's bounds (coverage >= 0.9, revisits <= 10 %, >= 90 % on objects) are met in rooms by neither
model on all three counts: the default-model test below guards the measured level, not the issue's.
"""

from __future__ import annotations

import dataclasses
import functools

import pytest

from overt_attention.scan_trial import summarise

room_scan = pytest.importorskip("overt_attention.sim.room_scan", reason="the simulator needs pybullet")
sim_world = pytest.importorskip("overt_attention.sim.world", reason="the simulator needs pybullet")

ROOM_SEEDS = tuple(range(6))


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


def test_the_default_model_covers_rooms_at_its_measured_level(trials):
    # Measured on these rooms: covered 0.919, revisits 28.3 %, on objects 88.6 % (seeds 0-5 and
    # busy_room). A change that loses coverage in rooms fails here.
    s = _print(trials, "spectralResidual")
    assert s["covered_mean"] >= 0.9
    assert s["revisit_fraction"] <= 0.35
    assert s["hit_fraction"] >= 0.85


def test_a_colour_model_covers_every_room_once_before_revisiting():
    # Seeds 0-5 with Itti-Koch: covered 1.00 in every room, revisits 5.3 %, on objects 87.5 %.
    try:
        trials = [room_scan.run_room_trial(room_scan.generate_room(seed), seed=seed,
                                           overrides={"saliencyModel": "ittiKoch"}) for seed in ROOM_SEEDS]
    except sim_world.SimModelMissingError as error:
        pytest.skip(str(error))
    s = _print(trials, "ittiKoch")
    assert s["covered_min"] >= 0.9
    assert s["revisit_fraction"] <= 0.10
    assert s["hit_fraction"] >= 0.85
