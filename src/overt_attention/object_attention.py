"""Habituation and inhibition over the attended object, for scanning.

Why: a fixed disc around the winning point leaves the rest of a large object salient, so the next
winner lands beside the object just visited. Here the winner's proto-object
(:func:`overt_attention.proto_objects.extract_proto_object`, on the map the winner was chosen
from) is remembered as a region of world directions, and the gaze aims at the region's
salience-weighted centre rather than its brightest edge. An object first seen cut by the image
edge is measured again on the first still image after the gaze arrives, when it is in view, so
it is inhibited whole. When nothing new is left (the best candidate is weak beside the strongest
salience in view) the oldest remembered place is released: the scan looks back at what it saw
first instead of at nothing.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Optional, Tuple

import numpy as np

from .memory import AttentionMemory, angles_from_direction
from .proto_objects import ProtoObject, ProtoObjectSettings, extract_proto_object


@dataclass(frozen=True)
class ObjectAttentionSettings:
    """How scanning treats objects.

    Attributes:
        proto: how a proto-object is cut out of the map.
        min_relative_salience: a winner weaker than this fraction of the strongest salience in
            the reachable view is "nothing new"; the oldest remembered place is then released
            (in (0, 1]; 0.25 by default, see ``docs/saliency.md``).
    """

    proto: ProtoObjectSettings = field(default_factory=ProtoObjectSettings)
    min_relative_salience: float = 0.25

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


def select_winner(
    memory: AttentionMemory,
    boosted: np.ndarray,
    rays_world: np.ndarray,
    reachable: np.ndarray,
    settings: ObjectAttentionSettings,
) -> Tuple[np.ndarray, Tuple[int, int], float]:
    """Suppress remembered places, keep the reachable pixels, take the maximum; while it is weaker than
    ``min_relative_salience`` of the strongest reachable salience, release the oldest place and retry.

    Returns:
        (final map, winner (row, col), its value); the value is 0 when nothing is salient.
    """
    strongest = float(boosted[reachable].max()) if reachable.any() else 0.0
    while True:
        final = memory.suppress(boosted, rays_world)
        final[~reachable] = 0.0
        index = int(np.argmax(final))
        value = float(final.flat[index])
        if value >= settings.min_relative_salience * strongest or not memory.forget_oldest():
            return final, divmod(index, final.shape[1]), value


def attend_object(
    memory: AttentionMemory,
    final_map: np.ndarray,
    winner_rc: Tuple[int, int],
    rays_world: np.ndarray,
    settings: ProtoObjectSettings,
    *,
    label: str = "",
) -> AttendedObject:
    """Extract the winner's proto-object, remember it (unless the winner already lies in a remembered
    place) and return where to aim: the salience-weighted centre of the region."""
    proto = extract_proto_object(final_map, winner_rc, rays_world, settings)
    rows, cols = np.nonzero(proto.mask)
    w = np.maximum(np.asarray(final_map, dtype=float)[rows, cols], 0.0)
    if w.sum() <= 0.0:
        w = np.ones_like(w)
    aim_rc = (float((rows * w).sum() / w.sum()), float((cols * w).sum() / w.sum()))
    members = rays_world[proto.mask]
    aim = (members * w[:, None]).sum(axis=0)
    aim = aim / np.linalg.norm(aim)
    entry_id = None
    if not memory.contains(*angles_from_direction(rays_world[winner_rc[0], winner_rc[1]])):
        entry_id = memory.attend_region(members, aim, tolerance_deg=_tolerance_deg(rays_world, settings), label=label)
    return AttendedObject(proto, aim_rc, aim, entry_id)


def measure_on_arrival(
    memory: AttentionMemory,
    entry_id: int,
    aim_world: np.ndarray,
    saliency: np.ndarray,
    rays_world: np.ndarray,
    settings: ProtoObjectSettings,
) -> bool:
    """On the first still image after a shift, add the attended object's region as it is seen now
    (around the strongest pixel within ``min_radius_deg``, at least a map pixel, of the aim) to its
    memory entry. False when the aim is not in this image or the entry is gone."""
    cosines = rays_world @ np.asarray(aim_world, dtype=float)
    near = cosines >= math.cos(math.radians(max(settings.min_radius_deg, map_pixel_pitch_deg(rays_world))))
    if not near.any():
        return False
    candidates = np.where(near, saliency, -np.inf)
    winner = divmod(int(np.argmax(candidates)), saliency.shape[1])
    proto = extract_proto_object(saliency, winner, rays_world, settings)
    return memory.extend_region(entry_id, rays_world[proto.mask])
