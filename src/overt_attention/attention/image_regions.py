"""The uniform image regions a salient blob lies on: the extent of an object whose salience is its edges.

Why: spectral residual keeps a uniform object's edges and corners and removes its inside, so a
large box is two to four corner peaks on the saliency map, each its own proto-object. Aiming at one
corner's proto-object puts the gaze on the box's corner, and its other corners win later as new
objects. The image says more: the box is a region of one colour, bounded, and the corner's salience
lies on it. Here every region of nearly uniform colour (CIELAB, each channel within ``tolerance``
of a seed pixel's value) that holds a pixel of the winner's proto-object is found by flood fill on
the image at the map's resolution; a region that is *bounded* (it does not reach the image border,
and no member lies farther than ``max_radius_deg`` from its centre) belongs to the object; a region
that is not (the wall, the floor, a box cut by the image edge) is background or not yet measurable.
The union of the bounded regions is the object's extent; where there is none (a textured object
whose colour regions are all tiny is still covered by its own proto-object), nothing changes.

Angles come from the map's viewing rays, so the bound holds in degrees for any camera model.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional

import cv2
import numpy as np


@dataclass(frozen=True)
class RegionSettings:
    """How uniform regions are grown from a proto-object.

    Attributes:
        tolerance: a pixel joins a seed's region when each CIELAB channel (L* 0-100, a*, b*) is
            within this of the seed's (> 0).
        max_radius_deg: a region with a member farther than this from its centre is background.
    """

    tolerance: float = 12.0
    max_radius_deg: float = 12.0

    def __post_init__(self) -> None:
        if not (math.isfinite(self.tolerance) and self.tolerance > 0.0):
            raise ValueError(f"`tolerance` must be > 0; got {self.tolerance!r}")
        if not (math.isfinite(self.max_radius_deg) and 0.0 < self.max_radius_deg <= 90.0):
            raise ValueError(f"`max_radius_deg` must be in (0, 90] degrees; got {self.max_radius_deg!r}")


def colour_map(pixels: np.ndarray, map_shape) -> np.ndarray:
    """The image (H, W, 3) RGB uint8, or (H, W) mono, as CIELAB float32 at the map's size (h, w, 3)."""
    h, w = int(map_shape[0]), int(map_shape[1])
    image = np.asarray(pixels)
    if image.ndim == 2:
        image = np.repeat(image[:, :, None], 3, axis=2)
    small = cv2.resize(image, (w, h), interpolation=cv2.INTER_AREA)
    return cv2.cvtColor(small.astype(np.float32) / np.float32(255.0), cv2.COLOR_RGB2LAB)


def _bounded(region: np.ndarray, rays: np.ndarray, cos_max: float) -> bool:
    if region[0, :].any() or region[-1, :].any() or region[:, 0].any() or region[:, -1].any():
        return False
    members = rays[region]
    centre = members.sum(axis=0)
    centre = centre / np.linalg.norm(centre)
    return bool((members @ centre / np.linalg.norm(members, axis=1)).min() >= cos_max)


def object_extent(colours: np.ndarray, seeds: np.ndarray, rays: np.ndarray,
                  settings: RegionSettings = RegionSettings()) -> Optional[np.ndarray]:
    """The union of the bounded uniform regions holding a pixel of ``seeds``, or None when there is none.

    Args:
        colours: (h, w, 3) CIELAB map (:func:`colour_map`).
        seeds: bool (h, w), the proto-object's pixels.
        rays: (h, w, 3) viewing rays of the map's pixels (any frame).
        settings: colour tolerance and size bound.
    """
    colours = np.ascontiguousarray(colours, dtype=np.float32)
    h, w = seeds.shape
    if colours.shape != (h, w, 3) or np.shape(rays) != (h, w, 3):
        raise ValueError(f"`colours` and `rays` must have shape {(h, w, 3)}; got {colours.shape} and {np.shape(rays)}")
    tried = np.zeros((h, w), bool)
    extent = np.zeros((h, w), bool)
    cos_max = math.cos(math.radians(settings.max_radius_deg))
    diff = (settings.tolerance,) * 3
    flags = 4 | cv2.FLOODFILL_FIXED_RANGE | cv2.FLOODFILL_MASK_ONLY | (1 << 8)
    for r, c in zip(*np.nonzero(seeds)):
        if tried[r, c]:
            continue
        fill = np.zeros((h + 2, w + 2), np.uint8)
        cv2.floodFill(colours, fill, (int(c), int(r)), (0, 0, 0), diff, diff, flags)
        region = fill[1:-1, 1:-1].astype(bool)
        tried |= region
        if _bounded(region, rays, cos_max):
            extent |= region
    return extent if extent.any() else None
