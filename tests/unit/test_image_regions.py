"""An object's extent from the image: the bounded uniform regions under a proto-object, and the aim at their centre."""

from __future__ import annotations

import numpy as np
import pytest

from overt_attention.perception.geometry import CameraModel
from overt_attention.attention.image_regions import RegionSettings, colour_map, object_extent
from overt_attention.attention.memory import AttentionMemory, MemoryConfig, map_rays_camera
from overt_attention.attention.object_attention import attend_object
from overt_attention.attention.proto_objects import ProtoObjectSettings

MAP_SHAPE = (48, 64)
CAMERA = CameraModel.from_fov(320, 240, 56.3, 43.7)
RAYS = map_rays_camera(CAMERA, MAP_SHAPE)
WALL, BOX = (200, 190, 170), (200, 40, 180)


def picture(box_rows, box_cols, colour=BOX, background=WALL):
    """A 320 x 240 RGB image of a plain wall with one uniform box (rows, cols in map pixels, 5 image px each)."""
    image = np.empty((240, 320, 3), np.uint8)
    image[:] = background
    image[box_rows[0] * 5:box_rows[1] * 5, box_cols[0] * 5:box_cols[1] * 5] = colour
    return image


def corner_seeds(r, c, radius_px=3):
    rows, cols = np.mgrid[:MAP_SHAPE[0], :MAP_SHAPE[1]]
    return np.hypot(rows - r, cols - c) <= radius_px


def test_a_box_seen_at_its_corner_is_the_whole_box_and_not_the_wall():
    colours = colour_map(picture((15, 30), (20, 38)), MAP_SHAPE)
    assert colours.shape == MAP_SHAPE + (3,)
    extent = object_extent(colours, corner_seeds(15, 20), RAYS)
    assert extent is not None
    rows, cols = np.nonzero(extent)
    assert (rows.min(), rows.max(), cols.min(), cols.max()) == (15, 29, 20, 37)  # the box, nothing of the wall
    assert extent.sum() == 15 * 18


def test_regions_reaching_the_border_or_too_large_are_background():
    cut = colour_map(picture((15, 30), (50, 64)), MAP_SHAPE)  # cut by the image's right edge
    assert object_extent(cut, corner_seeds(15, 50), RAYS) is None
    big = colour_map(picture((2, 46), (5, 60)), MAP_SHAPE)  # about 48 x 39 deg
    assert object_extent(big, corner_seeds(2, 5), RAYS) is None
    assert object_extent(big, corner_seeds(2, 5), RAYS, RegionSettings(max_radius_deg=40.0)) is not None


def test_the_tolerance_separates_colours_and_a_grey_image_works():
    near = colour_map(picture((15, 30), (20, 38), colour=(205, 193, 172)), MAP_SHAPE)  # within 12 of the wall
    assert object_extent(near, corner_seeds(15, 20), RAYS) is None
    assert object_extent(near, corner_seeds(15, 20), RAYS, RegionSettings(tolerance=0.5)) is not None
    grey = picture((15, 30), (20, 38), colour=(40, 40, 40), background=(200, 200, 200))[:, :, 0]
    extent = object_extent(colour_map(grey, MAP_SHAPE), corner_seeds(15, 20), RAYS)
    assert extent is not None and extent.sum() == 15 * 18


def test_the_aim_is_the_box_centre_and_the_memory_covers_the_box():
    colours = colour_map(picture((15, 30), (20, 38)), MAP_SHAPE)
    saliency = np.zeros(MAP_SHAPE, np.float32)
    for r, c in ((15, 20), (15, 37), (29, 20), (29, 37)):  # a box's spectral residual: its corners
        saliency = np.maximum(saliency, np.exp(-((np.mgrid[:48, :64][0] - r) ** 2 + (np.mgrid[:48, :64][1] - c) ** 2)
                                               / (2 * 2.5 ** 2)).astype(np.float32) * (1.0 if c == 20 else 0.8))
    settings = ProtoObjectSettings()
    plain = AttentionMemory(MemoryConfig())
    plain.observe_frame(0.0)
    corner = attend_object(plain, saliency, (15, 20), RAYS, settings)
    assert np.hypot(corner.aim_rc[0] - 15, corner.aim_rc[1] - 20) < 3.0  # the corner's own centre
    memory = AttentionMemory(MemoryConfig())
    memory.observe_frame(0.0)
    attended = attend_object(memory, saliency, (15, 20), RAYS, settings, colours=colours, regions=RegionSettings())
    assert attended.aim_rc == pytest.approx((22.0, 28.5))  # the box's centre (rows 15-29, cols 20-37)
    covered = memory.covered(RAYS)
    assert covered[15:30, 20:38].all()  # the whole box, its far corners included
    assert not covered[:, :10].any() and not covered[40:, :].any()


def test_region_settings_are_checked():
    for kwargs in ({"tolerance": 0.0}, {"tolerance": float("nan")}, {"max_radius_deg": 0.0}, {"max_radius_deg": 91.0}):
        with pytest.raises(ValueError):
            RegionSettings(**kwargs)
    with pytest.raises(ValueError):
        object_extent(np.zeros((4, 4, 3), np.float32), np.zeros(MAP_SHAPE, bool), RAYS)
