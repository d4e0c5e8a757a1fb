"""Proto-objects: the extent of the salient blob around a winner (Walther & Koch 2006).

Why: inhibiting a fixed disc around the winning point leaves the rest of a large object salient,
so the next winner lands a few degrees beside the object just visited. Walther & Koch segment the
map around the attended location instead: the connected region whose value stays above a fraction
of the winner's value is the attended proto-object, and inhibition of return covers that region.

Here the region is taken on the (already combined) saliency map, 8-connected, and its angular size
is bounded: pixels farther than ``max_radius_deg`` from the winner's viewing ray are never part of
it (so a bright wall or a sky does not become one object covering the whole view), and pixels
within ``min_radius_deg`` always are (so a one-pixel peak still inhibits a fixation-sized place).
Angles come from the map's viewing rays, so the bound holds in degrees for any camera model.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Tuple

import cv2
import numpy as np

DEFAULT_FRACTION = 0.6
"""Region threshold as a fraction of the winner's value (see ``docs/saliency.md`` for the sweep)."""


@dataclass(frozen=True)
class ProtoObjectSettings:
    """How a proto-object is cut out of a saliency map.

    Attributes:
        fraction: a pixel belongs to the region when its value is at least ``fraction`` times the
            winner's value, in (0, 1].
        max_radius_deg: no member is farther than this from the winner's ray (> 0).
        min_radius_deg: every pixel within this angle of the winner's ray is a member (>= 0,
            <= ``max_radius_deg``).
        margin_deg: how far beyond its members a remembered region reaches (the saliency map's own
            blur spreads an object's salience about this far past its edge), >= 0.
    """

    fraction: float = DEFAULT_FRACTION
    max_radius_deg: float = 12.0
    min_radius_deg: float = 2.0
    margin_deg: float = 2.5

    def __post_init__(self) -> None:
        problems = []
        if not (math.isfinite(self.fraction) and 0.0 < self.fraction <= 1.0):
            problems.append(f"`fraction` must be in (0, 1]; got {self.fraction!r}")
        if not (math.isfinite(self.max_radius_deg) and 0.0 < self.max_radius_deg <= 90.0):
            problems.append(f"`max_radius_deg` must be in (0, 90] degrees; got {self.max_radius_deg!r}")
        if not (math.isfinite(self.min_radius_deg) and 0.0 <= self.min_radius_deg):
            problems.append(f"`min_radius_deg` must be >= 0 degrees; got {self.min_radius_deg!r}")
        elif math.isfinite(self.max_radius_deg) and self.min_radius_deg > self.max_radius_deg:
            problems.append(
                f"`min_radius_deg` ({self.min_radius_deg!r}) must not exceed `max_radius_deg` ({self.max_radius_deg!r})"
            )
        if not (math.isfinite(self.margin_deg) and 0.0 <= self.margin_deg <= 10.0):
            problems.append(f"`margin_deg` must be in [0, 10] degrees; got {self.margin_deg!r}")
        if problems:
            raise ValueError("invalid ProtoObjectSettings: " + "; ".join(problems))


@dataclass(frozen=True)
class ProtoObject:
    """The attended region of one map.

    Attributes:
        mask: bool (h, w), True on the region's pixels; always contains the winner.
        winner_rc: (row, col) of the winner.
        threshold: the value a member had to reach (``fraction`` times the winner's value).
        radius_deg: largest angle between the winner's ray and a member's ray.
        bounded: True when the size bound cut off pixels that were above the threshold and
            connected to the region.
        touches_edge: True when the region reaches the map's border (the object may go on
            outside the view).
    """

    mask: np.ndarray
    winner_rc: Tuple[int, int]
    threshold: float
    radius_deg: float
    bounded: bool
    touches_edge: bool

    @property
    def n_pixels(self) -> int:
        """Number of member pixels."""
        return int(self.mask.sum())

    def directions(self, rays: np.ndarray) -> np.ndarray:
        """The members' viewing rays, shape (n, 3), taken from ``rays`` of shape (h, w, 3)."""
        return np.asarray(rays)[self.mask]


def _check_inputs(saliency: np.ndarray, winner_rc: Tuple[int, int], rays: np.ndarray) -> np.ndarray:
    sal = np.asarray(saliency, dtype=np.float32)
    if sal.ndim != 2 or min(sal.shape) < 1:
        raise ValueError(f"`saliency` must be a 2-D map; got shape {np.shape(saliency)}")
    if not np.all(np.isfinite(sal)):
        raise ValueError("`saliency` contains NaN or infinite values")
    if np.shape(rays) != sal.shape + (3,):
        raise ValueError(f"`rays` must have shape {sal.shape + (3,)} (one unit ray per map pixel); got {np.shape(rays)}")
    r, c = winner_rc
    if not (0 <= int(r) < sal.shape[0] and 0 <= int(c) < sal.shape[1]):
        raise ValueError(f"`winner_rc` {winner_rc!r} lies outside the map of shape {sal.shape}")
    return sal


#: The norms of the last read-only rays (a scanning frame's, asked for every peak): (rays, norms).
_NORMS_OF: tuple = (None, None)


def _ray_norms(rays: np.ndarray) -> np.ndarray:
    global _NORMS_OF
    known_rays, norms = _NORMS_OF
    if known_rays is rays:
        return norms
    norms = np.linalg.norm(rays, axis=2)
    if not rays.flags.writeable:
        _NORMS_OF = (rays, norms)
    return norms


def _angles_from_winner_deg(rays: np.ndarray, winner_rc: Tuple[int, int]) -> np.ndarray:
    rays = np.asarray(rays, dtype=np.float64)
    winner_ray = rays[winner_rc[0], winner_rc[1]]
    cosines = np.clip(rays @ winner_ray / (_ray_norms(rays) * np.linalg.norm(winner_ray)), -1.0, 1.0)
    return np.degrees(np.arccos(cosines))


def _component_of(mask: np.ndarray, winner_rc: Tuple[int, int]) -> np.ndarray:
    """The 8-connected component of ``mask`` that holds the winner (which must be set)."""
    _, labels = cv2.connectedComponents(mask.astype(np.uint8), connectivity=8)
    return labels == labels[winner_rc[0], winner_rc[1]]


def extract_proto_object(
    saliency: np.ndarray,
    winner_rc: Tuple[int, int],
    rays: np.ndarray,
    settings: ProtoObjectSettings = ProtoObjectSettings(),
) -> ProtoObject:
    """The connected region around ``winner_rc`` above ``settings.fraction`` of the winner's value.

    Args:
        saliency: (h, w) map, finite, non-negative values expected; not modified.
        winner_rc: (row, col) of the attended pixel (usually the map's maximum, but any pixel works:
            a non-positive winner gives the ``min_radius_deg`` disc alone).
        rays: (h, w, 3) viewing ray of every map pixel in any frame (only angles between rays are
            used), e.g. :func:`overt_attention.attention.memory.map_rays_camera`.
        settings: threshold fraction and size bounds.

    Returns:
        The :class:`ProtoObject`.

    Raises:
        ValueError: for a map that is not 2-D or not finite, rays of the wrong shape, or a winner
            outside the map.
    """
    sal = _check_inputs(saliency, winner_rc, rays)
    winner = (int(winner_rc[0]), int(winner_rc[1]))
    angle_deg = _angles_from_winner_deg(rays, winner)
    winner_value = float(sal[winner])
    threshold = settings.fraction * winner_value
    in_range = angle_deg <= settings.max_radius_deg
    core = angle_deg <= settings.min_radius_deg
    core[winner] = True
    if winner_value > 0.0:
        above = (sal >= threshold) | core
        unbounded = _component_of(above, winner)
        region = _component_of(above & in_range, winner)  # the core lies inside both
        bounded = bool(np.any(unbounded & ~region))
    else:
        region = core & in_range
        region[winner] = True
        bounded = False
    h, w = sal.shape
    edge = region[0, :].any() or region[h - 1, :].any() or region[:, 0].any() or region[:, w - 1].any()
    return ProtoObject(
        mask=region,
        winner_rc=winner,
        threshold=threshold,
        radius_deg=float(angle_deg[region].max()),
        bounded=bounded,
        touches_edge=bool(edge),
    )

