"""Habituation and inhibition over the attended object, for scanning.

Why: a fixed disc around the winning point leaves the rest of a large object salient, so the next
winner lands beside the object just visited. Here the winner's proto-object
(:func:`overt_attention.attention.proto_objects.extract_proto_object`, on the map the winner was chosen
from) is remembered as a region of world directions, with the bounded uniform image regions it
lies on (:mod:`overt_attention.attention.image_regions`: a box whose salience is its corners is one object),
and the gaze aims at those regions' centre, or, without them, at the proto-object's
salience-weighted centre rather than its brightest edge. An object first seen cut by the image
edge is measured again on the first still image after the gaze arrives, when it is in view, so
it is inhibited whole. When nothing new is left in view (the best candidate is weak beside the
strongest salience in view), the scan goes to a salient place seen earlier and not yet attended
(:class:`SeenCandidates`), and when there is none, the oldest remembered place is released: the
scan looks back at what it saw first instead of at nothing.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Optional, Tuple

import cv2
import numpy as np

from ..perception.geometry import angles_from_direction
from .image_regions import RegionSettings, object_extent
from .memory import AttentionMemory
from .proto_objects import ProtoObject, ProtoObjectSettings, extract_proto_object


@dataclass(frozen=True)
class ObjectAttentionSettings:
    """How scanning treats objects.

    Attributes:
        proto: how a proto-object is cut out of the map.
        min_relative_salience: a winner weaker than this fraction of the strongest salience in
            the reachable view is "nothing new"; the oldest remembered place is then released
            (in (0, 1]; 0.25 by default, see ``docs/saliency.md``).
        regions: how an object's uniform image regions are found
            (:mod:`overt_attention.attention.image_regions`); None: the proto-object alone.
    """

    proto: ProtoObjectSettings = field(default_factory=ProtoObjectSettings)
    min_relative_salience: float = 0.25
    regions: Optional[RegionSettings] = field(default_factory=RegionSettings)

    def __post_init__(self) -> None:
        if not (math.isfinite(self.min_relative_salience) and 0.0 < self.min_relative_salience <= 1.0):
            raise ValueError(f"`min_relative_salience` must be in (0, 1]; got {self.min_relative_salience!r}")


@dataclass(frozen=True)
class AttendedObject:
    """The proto-object of a winner, where to look at it, and its memory entry (None: already remembered)."""

    proto: ProtoObject
    aim_rc: Tuple[float, float]
    aim_world: np.ndarray
    entry_id: Optional[int]


def map_pixel_pitch_deg(rays: np.ndarray) -> float:
    """Largest angle between horizontally or vertically neighbouring map rays (the grid's spacing)."""
    rays = np.asarray(rays, dtype=float)
    best = 0.0
    for a, b in ((rays[:, 1:], rays[:, :-1]), (rays[1:, :], rays[:-1, :])):
        if a.size:
            cos = float(np.clip(np.sum(a * b, axis=-1).min(), -1.0, 1.0))
            best = max(best, math.degrees(math.acos(cos)))
    return best


def _tolerance_deg(rays_world: np.ndarray, settings: ProtoObjectSettings) -> float:
    return max(map_pixel_pitch_deg(rays_world), 0.1) + settings.margin_deg


def continues_remembered(memory: AttentionMemory, boosted: np.ndarray, winner_rc: Tuple[int, int],
                         rays_world: np.ndarray, settings: ProtoObjectSettings) -> Optional[int]:
    """The id of the remembered object this winner is part of, or None; the part joins the entry.

    Two cases. (1) The winner's proto-object on the map before suppression (``boosted``) reaches
    into a remembered object (its region without the margin, which may reach a neighbour's edge)
    at a level the winner's value reaches (at most 1 / ``fraction`` times it): the object goes on
    there, e.g. the far side of a large object, whose saliency is often a ring. (2) The winner is
    no peak of ``boosted`` (no 3 x 3 maximum within a pixel) and a remembered place lies within
    ``margin_deg`` plus ``min_radius_deg``: it is on the slope of a remembered object's blur, its
    halo. A dim object beside a bright remembered one is neither: it has its own peak, and its
    proto-object climbs into the bright one.
    """
    proto = extract_proto_object(boosted, winner_rc, rays_world, settings)
    winner_value = float(boosted[winner_rc[0], winner_rc[1]])
    overlap = proto.mask & memory.covered(rays_world, shrink_deg=settings.margin_deg)
    part = None
    if overlap.any() and float(boosted[overlap].max()) * settings.fraction <= winner_value:
        part = proto.mask
        rows, cols = np.nonzero(overlap)
    else:
        peaks = boosted >= cv2.dilate(boosted, np.ones((3, 3), np.uint8))
        r, c = winner_rc
        if peaks[max(r - 1, 0):r + 2, max(c - 1, 0):c + 2].any():
            return None
        winner_ray = rays_world[r, c]
        near = rays_world @ winner_ray >= math.cos(math.radians(settings.margin_deg + settings.min_radius_deg))
        touching = near & memory.covered(rays_world)
        if not touching.any():
            return None
        part = near & ~touching
        rows, cols = np.nonzero(touching)
    entry_id = memory.entry_at(rays_world[rows[0], cols[0]])
    if entry_id is not None and part.any():
        memory.extend_region(entry_id, rays_world[part], max_radius_deg=settings.max_radius_deg)
    return entry_id


#: Most parts of remembered objects absorbed while choosing one winner.
MAX_ABSORBED_PARTS = 8


def select_winner(
    memory: AttentionMemory,
    boosted: np.ndarray,
    saliency: np.ndarray,
    rays_world: np.ndarray,
    reachable: np.ndarray,
    settings: ObjectAttentionSettings,
) -> Tuple[np.ndarray, Tuple[int, int], float, bool]:
    """Suppress remembered places, keep the reachable pixels, take the maximum; a maximum that is the
    rest of a remembered object (:func:`continues_remembered`) joins it and the choice is made again.

    Returns:
        (final map, winner (row, col), its value, whether it is something new: at least
        ``min_relative_salience`` of the strongest reachable salience of ``saliency``, the map before
        the face boost, so that a face in view does not make every object "nothing new"); the value
        is 0 when nothing is salient.
    """
    strongest = float(saliency[reachable].max()) if reachable.any() else 0.0
    for _ in range(MAX_ABSORBED_PARTS + 1):
        final = memory.suppress(boosted, rays_world)
        final[~reachable] = 0.0
        index = int(np.argmax(final))
        value = float(final.flat[index])
        winner = divmod(index, final.shape[1])
        if value <= 0.0 or continues_remembered(memory, boosted, winner, rays_world, settings.proto) is None:
            break
    return final, winner, value, value > 0.0 and value >= settings.min_relative_salience * strongest


def attend_object(
    memory: AttentionMemory,
    final_map: np.ndarray,
    winner_rc: Tuple[int, int],
    rays_world: np.ndarray,
    settings: ProtoObjectSettings,
    *,
    label: str = "",
    ior_time_s: Optional[float] = None,
    colours: Optional[np.ndarray] = None,
    regions: Optional[RegionSettings] = None,
    reachable: Optional[np.ndarray] = None,
) -> AttendedObject:
    """Extract the winner's proto-object, remember it (unless the winner already lies in a remembered
    place; ``ior_time_s`` its own inhibition time) and return where to aim.

    With ``colours`` (the image as :func:`~overt_attention.attention.image_regions.colour_map`) and ``regions``,
    the bounded uniform regions under the proto-object (:func:`~overt_attention.attention.image_regions.object_extent`)
    are the object: the aim is the centre of their part in ``reachable`` (the pixels the scan range
    lets the gaze go to; all when None) and the memory holds them whole with the proto-object.
    Without them, or when there is none, the aim is the proto-object's salience-weighted centre.
    """
    proto = extract_proto_object(final_map, winner_rc, rays_world, settings)
    extent = _extent(proto, rays_world, colours, regions)
    region = proto.mask if extent is None else proto.mask | extent
    if extent is not None and reachable is not None and (extent & reachable).any():
        target = extent & reachable
    else:
        target = proto.mask if extent is None else extent
    rows, cols = np.nonzero(target)
    w = np.maximum(np.asarray(final_map, dtype=float)[rows, cols], 0.0)
    if extent is not None or w.sum() <= 0.0:
        w = np.ones_like(w)
    aim_rc = (float((rows * w).sum() / w.sum()), float((cols * w).sum() / w.sum()))
    aim = (rays_world[target] * w[:, None]).sum(axis=0)
    aim = aim / np.linalg.norm(aim)
    members = rays_world[region]
    entry_id = None
    if not memory.contains(*angles_from_direction(rays_world[winner_rc[0], winner_rc[1]])):
        entry_id = memory.attend_region(members, aim, tolerance_deg=_tolerance_deg(rays_world, settings), label=label,
                                        ior_time_s=ior_time_s)
    return AttendedObject(proto, aim_rc, aim, entry_id)


def _extent(proto: ProtoObject, rays_world: np.ndarray, colours: Optional[np.ndarray],
            regions: Optional[RegionSettings]) -> Optional[np.ndarray]:
    """The object's bounded uniform regions under ``proto`` (each bounded in size), or None."""
    if colours is None or regions is None:
        return None
    return object_extent(colours, proto.mask, rays_world, regions)


def remember_seen(memory: AttentionMemory, direction: np.ndarray, rays_world: np.ndarray,
                  settings: ProtoObjectSettings) -> int:
    """Remember a place seen earlier that the gaze now goes back to: its direction alone, until the
    first still image after arrival measures the object (:func:`measure_on_arrival`)."""
    return memory.attend_region(np.reshape(direction, (1, 3)), direction,
                                tolerance_deg=_tolerance_deg(rays_world, settings), label="seen earlier")


def measure_on_arrival(
    memory: AttentionMemory,
    entry_id: int,
    aim_world: np.ndarray,
    saliency: np.ndarray,
    rays_world: np.ndarray,
    settings: ProtoObjectSettings,
    colours: Optional[np.ndarray] = None,
    regions: Optional[RegionSettings] = None,
) -> bool:
    """On the first still image after a shift, add the attended object's region as it is seen now
    (around the strongest pixel within ``min_radius_deg``, at least a map pixel, of the aim, with its
    uniform regions as in :func:`attend_object`) to its memory entry. False when the aim is not in
    this image or the entry is gone."""
    cosines = rays_world @ np.asarray(aim_world, dtype=float)
    near = cosines >= math.cos(math.radians(max(settings.min_radius_deg, map_pixel_pitch_deg(rays_world))))
    if not near.any():
        return False
    candidates = np.where(near, saliency, -np.inf)
    winner = divmod(int(np.argmax(candidates)), saliency.shape[1])
    proto = extract_proto_object(saliency, winner, rays_world, settings)
    extent = _extent(proto, rays_world, colours, regions)
    region = proto.mask if extent is None else proto.mask | extent
    return memory.extend_region(entry_id, rays_world[region], max_radius_deg=settings.max_radius_deg)


@dataclass
class _Pending:
    direction: np.ndarray
    salience: float
    seen_s: float


class SeenCandidates:
    """Salient places seen but not yet attended, in world directions.

    Why: the camera sees a 56-degree view of a 67-degree scan range. A dim object seen at the start
    loses to brighter ones, and once the head has turned toward those, it is out of view; a person
    would remember that something was there and look back at it before looking at anything twice.
    Each image adds the peaks of its suppressed map (3 x 3 local maxima above
    ``min_relative_salience`` of the strongest salience in view); a place is dropped when it is
    attended (it falls in the attention memory) or after ``keep_s``; in view again, it follows the
    nearest peak within ``merge_deg`` and keeps the salience it was seen with (the same object can
    score much lower in another view, beside brighter ones).
    """

    def __init__(self, *, merge_deg: float = 3.0, keep_s: float = 12.0) -> None:
        self._cos_merge = math.cos(math.radians(merge_deg))
        self.keep_s = keep_s
        self._items: list = []

    def reset(self) -> None:
        self._items.clear()

    def __len__(self) -> int:
        return len(self._items)

    def update(self, final_map: np.ndarray, saliency: np.ndarray, rays_world: np.ndarray, reachable: np.ndarray,
               memory: AttentionMemory, settings: ObjectAttentionSettings, stamp_s: float) -> None:
        """Record this image's unattended peaks (``saliency``: the map before the face boost, for the
        reference level); forget stale, attended or vanished ones."""
        strongest = float(saliency[reachable].max()) if reachable.any() else 0.0
        level = settings.min_relative_salience * strongest
        any_peak = (final_map >= cv2.dilate(final_map, np.ones((3, 3), np.uint8))) & reachable & (final_map > 0.0)
        peaks = any_peak & (final_map >= level)
        kept = self._follow_peaks(rays_world[any_peak], memory, stamp_s)
        covered = memory.covered(rays_world, shrink_deg=settings.proto.margin_deg)
        covered_rays = rays_world[covered]
        covered_rays = covered_rays / np.linalg.norm(covered_rays, axis=-1, keepdims=True)
        # A proto-object lies within max_radius_deg of its peak: one that far from every covered
        # pixel cannot overlap them (a little slack for the angles' rounding).
        cos_reach = math.cos(math.radians(settings.proto.max_radius_deg + 0.01))
        directions = np.empty((len(kept) + int(peaks.sum()), 3))
        for k, item in enumerate(kept):
            directions[k] = item.direction
        for r, c in zip(*np.nonzero(peaks)):
            direction = rays_world[r, c] / np.linalg.norm(rays_world[r, c])
            if covered_rays.shape[0] and float((covered_rays @ direction).max()) >= cos_reach and (
                    extract_proto_object(saliency, (int(r), int(c)), rays_world, settings.proto).mask & covered).any():
                continue  # part of an object already attended
            value = float(final_map[r, c])
            matches = np.nonzero(directions[:len(kept)] @ direction >= self._cos_merge)[0]
            if not matches.size:
                directions[len(kept)] = direction
                kept.append(_Pending(direction, value, stamp_s))
            elif value >= kept[matches[0]].salience:
                near = kept[matches[0]]
                near.direction, near.salience, near.seen_s = direction, value, stamp_s
                directions[matches[0]] = direction
        self._items = kept

    def _follow_peaks(self, peak_rays: np.ndarray, memory: AttentionMemory, stamp_s: float) -> list:
        """The places still pending (not stale, not attended), each moved onto the nearest peak of
        this image within ``merge_deg`` (in view again)."""
        fresh = [item for item in self._items if stamp_s - item.seen_s <= self.keep_s]
        if not fresh:
            return []
        directions = np.array([item.direction for item in fresh])
        attended = memory.covered(directions)
        if peak_rays.shape[0]:
            cosines = directions @ peak_rays.T
            nearest_k = np.argmax(cosines, axis=1)
            follows = cosines[np.arange(len(fresh)), nearest_k] >= self._cos_merge  # in view again: follow its peak
            nearest = peak_rays[nearest_k]
            nearest = nearest / np.linalg.norm(nearest, axis=-1, keepdims=True)
        else:
            follows = np.zeros(len(fresh), bool)
        kept = []
        for k, item in enumerate(fresh):
            if attended[k]:
                continue
            if follows[k]:
                item.direction = nearest[k]
            kept.append(item)
        return kept

    def best(self) -> Optional[Tuple[np.ndarray, float]]:
        """The remembered place with the highest salience it was seen with, and that salience, or None."""
        if not self._items:
            return None
        best = max(self._items, key=lambda k: k.salience)
        return best.direction.copy(), best.salience
