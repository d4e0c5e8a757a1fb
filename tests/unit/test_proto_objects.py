"""Proto-object extraction: the connected region above a fraction of the winner, bounded in degrees."""

from __future__ import annotations

import math

import numpy as np
import pytest

from overt_attention.perception.geometry import CameraModel
from overt_attention.attention.memory import map_rays_camera
from overt_attention.attention.proto_objects import ProtoObjectSettings, extract_proto_object

MAP_SHAPE = (48, 64)
CAMERA = CameraModel.from_fov(640, 480, 56.3, 43.7)
RAYS = map_rays_camera(CAMERA, MAP_SHAPE)
DEG_PER_PX = 56.3 / 64  # about 0.88 degrees per map pixel at the centre


def blob(centre_rc, radius_px, peak=1.0, shape=MAP_SHAPE):
    """A Gaussian-edged disc: flat top of value ``peak`` inside ``radius_px``, falling off outside."""
    rows, cols = np.mgrid[: shape[0], : shape[1]]
    d = np.hypot(rows - centre_rc[0], cols - centre_rc[1])
    return (peak * np.exp(-np.maximum(d - radius_px, 0.0) ** 2 / 2.0)).astype(np.float32)


def test_region_is_the_connected_blob_and_excludes_a_separate_one():
    sal = np.maximum(blob((20, 20), 5), blob((20, 45), 5, peak=0.9))
    po = extract_proto_object(sal, (20, 20), RAYS, ProtoObjectSettings(fraction=0.5, max_radius_deg=20.0))
    # The disc of radius 5 px plus the fall-off to 0.5 (about 1.2 px) is the region.
    rows, cols = np.nonzero(po.mask)
    assert po.mask[20, 20]
    assert 5 <= cols.max() - 20 <= 7 and 5 <= 20 - cols.min() <= 7
    assert not po.mask[:, 35:].any()            # the other blob, above the threshold, is not connected
    assert po.threshold == pytest.approx(0.5)
    assert not po.bounded and not po.touches_edge
    assert 5 * DEG_PER_PX * 0.9 <= po.radius_deg <= 7.5 * DEG_PER_PX * 1.1


def test_fraction_controls_the_extent():
    sal = blob((24, 32), 3)
    sizes = [extract_proto_object(sal, (24, 32), RAYS, ProtoObjectSettings(fraction=f, max_radius_deg=30.0,
                                                                            min_radius_deg=0.0)).n_pixels
             for f in (0.9, 0.5, 0.1, 0.01)]
    assert sizes == sorted(sizes) and sizes[0] < sizes[-1]


def test_size_is_bounded_in_degrees():
    sal = np.ones(MAP_SHAPE, np.float32)          # a uniform bright wall: everything is above threshold
    settings = ProtoObjectSettings(fraction=0.5, max_radius_deg=8.0, min_radius_deg=1.0)
    po = extract_proto_object(sal, (24, 32), RAYS, settings)
    assert po.bounded
    assert po.radius_deg <= 8.0
    assert po.radius_deg >= 8.0 - DEG_PER_PX * 1.5  # the bound, not a smaller cut
    # Every pixel within the bound is included; none beyond it.
    w = RAYS[24, 32]
    ang = np.degrees(np.arccos(np.clip(RAYS @ w, -1, 1)))
    assert np.array_equal(po.mask, ang <= 8.0)


def test_minimum_radius_covers_a_single_pixel_peak():
    sal = np.zeros(MAP_SHAPE, np.float32)
    sal[10, 50] = 1.0
    po = extract_proto_object(sal, (10, 50), RAYS, ProtoObjectSettings(min_radius_deg=3.0))
    w = RAYS[10, 50]
    ang = np.degrees(np.arccos(np.clip(RAYS @ w, -1, 1)))
    assert np.array_equal(po.mask, ang <= 3.0)
    assert po.n_pixels > 9


def test_region_reaching_the_border_is_flagged():
    sal = blob((24, 1), 4)
    po = extract_proto_object(sal, (24, 1), RAYS)
    assert po.touches_edge and po.mask[24, 0]


def test_zero_winner_gives_the_core_only_and_input_is_not_modified():
    sal = np.zeros(MAP_SHAPE, np.float32)
    before = sal.copy()
    po = extract_proto_object(sal, (5, 5), RAYS, ProtoObjectSettings(min_radius_deg=0.0))
    assert po.n_pixels == 1 and po.mask[5, 5]
    assert np.array_equal(sal, before)


def test_directions_are_the_members_rays():
    sal = blob((30, 40), 2)
    po = extract_proto_object(sal, (30, 40), RAYS)
    dirs = po.directions(RAYS)
    assert dirs.shape == (po.n_pixels, 3)
    assert np.allclose(np.linalg.norm(dirs, axis=1), 1.0)


def test_region_follows_a_ring_connected_to_the_winner():
    # A ring (like spectral residual's answer to a large uniform disc): the whole ring is one object.
    rows, cols = np.mgrid[: MAP_SHAPE[0], : MAP_SHAPE[1]]
    d = np.hypot(rows - 24, cols - 32)
    sal = np.exp(-((d - 8.0) ** 2) / 2.0).astype(np.float32)
    po = extract_proto_object(sal, (24, 40), RAYS, ProtoObjectSettings(fraction=0.5, max_radius_deg=30.0,
                                                                       min_radius_deg=0.0))
    assert po.mask[24, 24] and po.mask[16, 32] and po.mask[32, 32]  # opposite side of the ring
    assert not po.mask[24, 32]                                         # the dim centre is not


@pytest.mark.parametrize(
    "kwargs",
    [dict(fraction=0.0), dict(fraction=1.5), dict(fraction=math.nan), dict(max_radius_deg=0.0),
     dict(max_radius_deg=120.0), dict(min_radius_deg=-1.0), dict(min_radius_deg=5.0, max_radius_deg=4.0)],
)
def test_settings_are_checked(kwargs):
    with pytest.raises(ValueError, match="ProtoObjectSettings"):
        ProtoObjectSettings(**kwargs)


def test_bad_inputs_are_rejected_with_names():
    sal = np.zeros(MAP_SHAPE, np.float32)
    with pytest.raises(ValueError, match="winner_rc"):
        extract_proto_object(sal, (48, 0), RAYS)
    with pytest.raises(ValueError, match="rays"):
        extract_proto_object(sal, (0, 0), RAYS[:10])
    bad = sal.copy()
    bad[0, 0] = np.nan
    with pytest.raises(ValueError, match="saliency"):
        extract_proto_object(bad, (0, 0), RAYS)
    with pytest.raises(ValueError, match="saliency"):
        extract_proto_object(np.zeros(5), (0, 0), RAYS)

