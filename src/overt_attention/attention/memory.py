"""Attention memory for scanning: habituation and inhibition of return in world-fixed directions.

Why world-fixed: the original kept its memory in 31 × 31-pixel patches of head-joint coordinates,
so a base turn (or another mode moving the head) silently moved every inhibited place with the
robot. Here each remembered focus is a direction in the world frame — yaw measured from the world
x axis using the robot's heading, and pitch (positive down, as the head) — with an angular radius,
so it stays where it was through head and base motion.

Life of a focus (D5.3 §4.3, the issue's numbers): from the frame it is chosen, its place loses
``habituation_rate`` of salience per frame (``habituation_frames`` frames, or ``habituation_time_s``
seconds with the same total fall), then inhibition of return blocks it (salience 0) for
``ior_frames`` frames (or ``ior_time_s`` seconds), then it is forgotten. Overlapping places do not
add up: the largest penalty applies, and a blocked place is blocked.

A remembered place is a disc (:meth:`AttentionMemory.attend`) or a region: the directions of an
attended proto-object, each covering a small cone (:meth:`AttentionMemory.attend_region`), which
scanning grows as more of the object is seen (:mod:`overt_attention.attention.object_attention`).

Rendering: :meth:`AttentionMemory.render` takes the viewing rays of a saliency map (see
:func:`map_rays_world`, which builds them from the camera model, the head pose at the image's
capture time and the base heading) and returns the penalty and the blocked mask for that map.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass, field
from typing import List, Optional, Tuple

import numpy as np

from ..settings.keys.scanning import ScanningSettings
from ..perception.geometry import CameraModel, direction_from_angles, head_rotation
from ..types import HeadPose

LOGGER = logging.getLogger(__name__)

#: Entries rendered per matrix product (a temporary of map pixels x this many booleans).
_RENDER_CHUNK = 64


def _key_default(name: str):
    """The default of the scanning key whose typed field is ``name`` (the key table is the one definition)."""
    return ScanningSettings.__dataclass_fields__[name].default


@dataclass(frozen=True)
class MemoryConfig:
    """How a focus habituates and is then inhibited.

    Attributes:
        habituation_rate: salience lost per frame while habituating (≥ 0).
        habituation_frames: frames of habituation (≥ 1), used when ``habituation_time_s`` is None.
        ior_frames: frames of inhibition of return (≥ 0), used when ``ior_time_s`` is None.
        habituation_time_s: habituation in seconds; the penalty then grows as
            ``habituation_rate * habituation_frames * age_s / habituation_time_s`` (the same total
            fall as in frames, independent of the camera rate).
        ior_time_s: inhibition of return in seconds.
        patch_radius_deg: angular radius of a remembered place.
    """

    # The defaults are the scanning keys' (``habituationRate`` ... ``attentionPatchRadius``): one
    # definition; code may build a memory with other values, such as frame-counted periods.
    habituation_rate: float = _key_default("habituation_rate")
    habituation_frames: int = _key_default("habituation_frames")
    ior_frames: int = _key_default("ior_frames")
    habituation_time_s: Optional[float] = _key_default("habituation_time_s")
    ior_time_s: Optional[float] = _key_default("ior_time_s")
    patch_radius_deg: float = _key_default("patch_radius_deg")

    def __post_init__(self) -> None:
        problems = []
        if not (math.isfinite(self.habituation_rate) and self.habituation_rate >= 0.0):
            problems.append(f"`habituation_rate` must be a number >= 0; got {self.habituation_rate!r}")
        for name, low in (("habituation_frames", 1), ("ior_frames", 0)):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < low:
                problems.append(f"`{name}` must be an integer >= {low}; got {value!r}")
        for name in ("habituation_time_s", "ior_time_s"):
            value = getattr(self, name)
            if value is not None and not (math.isfinite(value) and value > 0.0):
                problems.append(f"`{name}` must be None or a time > 0 s; got {value!r}")
        if not (math.isfinite(self.patch_radius_deg) and 0.0 < self.patch_radius_deg <= 90.0):
            problems.append(f"`patch_radius_deg` must be in (0, 90] degrees; got {self.patch_radius_deg!r}")
        if problems:
            raise ValueError("invalid MemoryConfig: " + "; ".join(problems))

    @classmethod
    def from_settings(cls, scanning) -> "MemoryConfig":
        """The memory's part of the scanning settings (``habituationRate`` ... ``attentionPatchRadius``)."""
        return cls(
            habituation_rate=scanning.habituation_rate,
            habituation_frames=scanning.habituation_frames,
            ior_frames=scanning.ior_frames,
            habituation_time_s=scanning.habituation_time_s,
            ior_time_s=scanning.ior_time_s,
            patch_radius_deg=scanning.patch_radius_deg,
        )

    @property
    def total_fall(self) -> float:
        """Salience lost over the whole habituation period."""
        return self.habituation_rate * self.habituation_frames


def map_pixel_centres_px(model: CameraModel, map_shape: Tuple[int, int]) -> Tuple[np.ndarray, np.ndarray]:
    """Image coordinates (x, y), each of shape (h, w), of the centres of a map's pixels.

    Map pixel (r, c) of an (h, w) map of a W × H image covers image pixels ``[c W/w, (c+1) W/w)``
    × ``[r H/h, (r+1) H/h)``, so its centre is ``((c + 0.5) W / w, (r + 0.5) H / h)``.
    """
    h, w = map_shape
    xs = (np.arange(w) + 0.5) * (model.width_px / float(w))
    ys = (np.arange(h) + 0.5) * (model.height_px / float(h))
    return np.meshgrid(xs, ys)


def map_rays_camera(model: CameraModel, map_shape: Tuple[int, int]) -> np.ndarray:
    """Unit viewing rays in the camera frame (x forward, y left, z up) of every map pixel, shape (h, w, 3)."""
    x_px, y_px = map_pixel_centres_px(model, map_shape)
    dyaw, dpitch = model.pixel_to_angles(x_px, y_px)
    cp = np.cos(dpitch)
    return np.stack([cp * np.cos(dyaw), cp * np.sin(dyaw), -np.sin(dpitch)], axis=-1)


def base_to_world_rotation(heading_rad: float) -> np.ndarray:
    """Rotation of the base frame in the world frame (about z by the heading)."""
    c, s = math.cos(heading_rad), math.sin(heading_rad)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def map_rays_world(rays_camera: np.ndarray, head: HeadPose, heading_rad: float) -> np.ndarray:
    """Camera rays (h, w, 3) turned into world directions for the head pose and base heading at capture time.

    The camera's axes are parallel to the head frame's; its small offset from the head axes is
    ignored (remembered places are directions, i.e. far away).
    """
    rotation = base_to_world_rotation(heading_rad) @ head_rotation(head)
    return rays_camera @ rotation.T


MAX_REGION_MEMBERS = 600
"""Most directions a remembered region keeps (a 64 x 48 map's 12-degree region has about 500)."""


def _unit_rows(vectors: np.ndarray, name: str) -> np.ndarray:
    """``vectors`` as an (n, 3) float array of unit rows; raises naming ``name`` otherwise."""
    arr = np.asarray(vectors, dtype=float)
    if arr.ndim != 2 or arr.shape[1] != 3 or not np.all(np.isfinite(arr)):
        raise ValueError(f"`{name}` must be finite directions of shape (n, 3); got shape {arr.shape}")
    norms = np.linalg.norm(arr, axis=1)
    if np.any(norms < 1e-9):
        raise ValueError(f"`{name}` holds a zero vector")
    return arr / norms[:, None]


def _thin(members: np.ndarray) -> np.ndarray:
    """At most :data:`MAX_REGION_MEMBERS` rows, evenly taken (a region's cones overlap a lot)."""
    n = members.shape[0]
    if n <= MAX_REGION_MEMBERS:
        return members
    return members[np.linspace(0, n - 1, MAX_REGION_MEMBERS).round().astype(int)]


@dataclass
class _Entry:
    """A remembered place: the union of the cones of ``cos_tolerance`` around its member directions."""

    direction: np.ndarray
    members: np.ndarray
    cos_tolerance: float
    created_frame: int
    created_s: float
    blocked_frame: Optional[int] = None
    blocked_s: Optional[float] = None
    label: str = ""
    entry_id: int = 0
    ior_time_s: Optional[float] = None
    """This place's own inhibition-of-return time (seconds), instead of the configuration's."""
    _members_t32: Optional[Tuple[np.ndarray, np.ndarray]] = field(default=None, repr=False, compare=False)
    _masks: dict = field(default_factory=dict, repr=False, compare=False)

    def inside(self, rays: np.ndarray, *, shrink_deg: float = 0.0, flat32: Optional[np.ndarray] = None) -> np.ndarray:
        """Bool mask of the rays (..., 3) that fall in this place (its cones narrowed by ``shrink_deg``,
        at least to a tenth of a degree). ``flat32``: the same rays as float32 rows, when the caller
        has them (a region's test is made in float32).

        A map of rays that cannot change (a read-only (h, w, 3) array, a scanning frame's) gets the same mask back
        while the members stay the same: the head is still for most frames.
        """
        cacheable = isinstance(rays, np.ndarray) and rays.ndim == 3 and not rays.flags.writeable
        if cacheable:
            key_rays, key_members, mask = self._masks.get(shrink_deg, (None, None, None))
            if key_rays is rays and key_members is self.members:
                return mask
        mask = self._inside(rays, shrink_deg, flat32)
        if cacheable:
            mask.flags.writeable = False
            self._masks[shrink_deg] = (rays, self.members, mask)
        return mask

    def _inside(self, rays: np.ndarray, shrink_deg: float, flat32: Optional[np.ndarray]) -> np.ndarray:
        cos_tol = self.cos_tolerance
        if shrink_deg > 0.0:
            cos_tol = math.cos(max(math.acos(min(1.0, cos_tol)) - math.radians(shrink_deg), math.radians(0.1)))
        if self.members.shape[0] == 1:
            return np.asarray(rays) @ self.members[0] >= cos_tol
        if flat32 is None:
            flat32 = np.asarray(rays, dtype=np.float32).reshape(-1, 3)
        if self._members_t32 is None or self._members_t32[0] is not self.members:
            self._members_t32 = (self.members, np.ascontiguousarray(self.members.T, dtype=np.float32))
        hit = (flat32 @ self._members_t32[1]).max(axis=-1) >= np.float32(cos_tol)
        return hit.reshape(np.shape(rays)[:-1])


def _flat32(rays: np.ndarray) -> np.ndarray:
    """The rays (..., 3) as float32 rows, converted once for all entries."""
    return np.asarray(rays, dtype=np.float32).reshape(-1, 3)


class AttentionMemory:
    """Remembered foci in world directions; ages them frame by frame and renders their suppression.

    Use: once per processed image call :meth:`observe_frame` (ages every entry, forgets expired
    ones), then :meth:`render` for that image, then :meth:`attend` when a new focus is chosen.
    """

    def __init__(self, config: MemoryConfig = MemoryConfig()) -> None:
        if not isinstance(config, MemoryConfig):
            raise TypeError(f"`config` must be a MemoryConfig; got {type(config).__name__}")
        self.config = config
        self._cos_radius = math.cos(math.radians(config.patch_radius_deg))
        self._cos_view = math.cos(math.radians(1.5))  # "among the rays": within 1.5 deg of one
        self._entries: List[_Entry] = []
        self._next_id = 0
        self._frame = 0
        self._stamp_s: Optional[float] = None

    # -- state ---------------------------------------------------------------------------------
    def reset(self) -> None:
        """Forget everything (a new scan, or time went backwards)."""
        self._entries.clear()
        self._frame = 0
        self._stamp_s = None

    def __len__(self) -> int:
        return len(self._entries)

    @property
    def frame(self) -> int:
        """Frames observed since the last reset."""
        return self._frame

    def observe_frame(self, stamp_s: float) -> None:
        """Advance the memory to a new image captured at ``stamp_s``; time going backwards resets it."""
        if not math.isfinite(stamp_s):
            raise ValueError(f"`stamp_s` must be a finite time in seconds; got {stamp_s!r}")
        if self._stamp_s is not None and stamp_s < self._stamp_s:
            LOGGER.warning("attention memory: time went backwards (%.3f s -> %.3f s); memory cleared",
                           self._stamp_s, stamp_s)
            self.reset()
        self._frame += 1
        self._stamp_s = float(stamp_s)
        kept = []
        for entry in self._entries:
            self._update_phase(entry)
            if not self._expired(entry):
                kept.append(entry)
        self._entries = kept

    def attend(self, yaw_world_rad: float, pitch_rad: float, *, label: str = "") -> None:
        """Make the direction (world yaw, pitch) the current focus, from the frame last observed."""
        if self._stamp_s is None:
            raise RuntimeError("call observe_frame() for the image before attend()")
        direction = direction_from_angles(yaw_world_rad, pitch_rad)
        self._entries.append(_Entry(direction, direction[None, :], self._cos_radius, self._frame, self._stamp_s,
                                    label=label))

    def attend_region(self, members_world: np.ndarray, centre_world: np.ndarray, *, tolerance_deg: float,
                      label: str = "", ior_time_s: Optional[float] = None) -> int:
        """Make a region the current focus: the directions ``members_world`` (n, 3) of an attended
        proto-object, each covering a cone of ``tolerance_deg`` (about a map pixel, so the region has no
        holes in the next image's grid). ``ior_time_s`` gives this place its own inhibition time.
        Returns the entry's id for :meth:`extend_region`.
        """
        if self._stamp_s is None:
            raise RuntimeError("call observe_frame() for the image before attend_region()")
        members = _unit_rows(members_world, "members_world")
        if not (math.isfinite(tolerance_deg) and 0.0 < tolerance_deg <= 90.0):
            raise ValueError(f"`tolerance_deg` must be in (0, 90] degrees; got {tolerance_deg!r}")
        centre = _unit_rows(np.reshape(centre_world, (1, 3)), "centre_world")[0]
        self._next_id += 1
        self._entries.append(_Entry(centre, _thin(members), math.cos(math.radians(tolerance_deg)), self._frame,
                                    self._stamp_s, label=label, entry_id=self._next_id, ior_time_s=ior_time_s))
        return self._next_id

    def extend_region(self, entry_id: int, members_world: np.ndarray, *,
                      max_radius_deg: Optional[float] = None) -> bool:
        """Add directions to a remembered region (the object seen whole once fixated), only those
        within ``max_radius_deg`` of the direction it was attended at when given; False when the
        entry has been forgotten meanwhile."""
        entry = next((e for e in self._entries if e.entry_id == entry_id), None)
        if entry is None:
            return False
        extra = _unit_rows(members_world, "members_world")
        if max_radius_deg is not None:
            extra = extra[extra @ entry.direction >= math.cos(math.radians(max_radius_deg))]
        if extra.shape[0]:
            entry.members = _thin(np.concatenate([entry.members, extra[~entry.inside(extra)]]))
        return True

    def forget_entry(self, entry_id: int) -> bool:
        """Drop one remembered place; False when it is not remembered."""
        before = len(self._entries)
        self._entries = [e for e in self._entries if e.entry_id != entry_id]
        return len(self._entries) < before

    def covered(self, rays_world: np.ndarray, *, shrink_deg: float = 0.0) -> np.ndarray:
        """Bool mask of the rays (h, w, 3) inside any remembered place (narrowed by ``shrink_deg``,
        e.g. to leave out the margin around a remembered object)."""
        rays = np.asarray(rays_world, dtype=float)
        out = np.zeros(rays.shape[:-1], bool)
        flat32 = _flat32(rays) if self._entries else None
        for entry in self._entries:
            out |= entry.inside(rays, shrink_deg=shrink_deg, flat32=flat32)
        return out

    def entry_at(self, direction: np.ndarray) -> Optional[int]:
        """The id of the newest remembered place holding ``direction``, or None."""
        ray = np.asarray(direction, dtype=float)
        for entry in reversed(self._entries):
            if bool(entry.inside(ray)):
                return entry.entry_id
        return None

    def forget_oldest(self, rays_world: Optional[np.ndarray] = None) -> bool:
        """Drop the oldest remembered place (nothing new is left to look at: look back at the first
        thing seen): the oldest whose attended direction lies among ``rays_world`` (any shape
        (..., 3), e.g. the reachable part of the view) when one does; False when the memory is empty."""
        if not self._entries:
            return False
        index = 0
        if rays_world is not None:
            rays = np.asarray(rays_world, dtype=float).reshape(-1, 3)
            if rays.size:
                near = [float((rays @ e.direction).max()) for e in self._entries]
                index = next((k for k, c in enumerate(near) if c >= self._cos_view), 0)
        self._entries.pop(index)
        return True

    # -- phases --------------------------------------------------------------------------------
    def _update_phase(self, entry: _Entry) -> None:
        if entry.blocked_frame is not None:
            return
        cfg = self.config
        if cfg.habituation_time_s is not None:
            done = self._stamp_s - entry.created_s >= cfg.habituation_time_s
        else:
            done = self._frame - entry.created_frame > cfg.habituation_frames
        if done:
            entry.blocked_frame = self._frame
            entry.blocked_s = self._stamp_s

    def _expired(self, entry: _Entry) -> bool:
        if entry.blocked_frame is None:
            return False
        cfg = self.config
        if entry.ior_time_s is not None:
            return self._stamp_s - entry.blocked_s >= entry.ior_time_s
        if cfg.ior_time_s is not None:
            return self._stamp_s - entry.blocked_s >= cfg.ior_time_s
        return self._frame - entry.blocked_frame >= cfg.ior_frames

    def _penalty(self, entry: _Entry) -> float:
        cfg = self.config
        if cfg.habituation_time_s is not None:
            age_s = self._stamp_s - entry.created_s
            return cfg.total_fall * age_s / cfg.habituation_time_s
        return cfg.habituation_rate * (self._frame - entry.created_frame)

    # -- queries -------------------------------------------------------------------------------
    def state_of(self, yaw_world_rad: float, pitch_rad: float) -> Tuple[float, bool]:
        """(penalty, blocked) at one world direction, as :meth:`render` would give it."""
        ray = direction_from_angles(yaw_world_rad, pitch_rad).reshape(1, 1, 3)
        penalty, blocked = self.render(ray)
        return float(penalty[0, 0]), bool(blocked[0, 0])

    def contains(self, yaw_world_rad: float, pitch_rad: float) -> bool:
        """True when the direction lies inside a remembered place (habituating or blocked)."""
        direction = direction_from_angles(yaw_world_rad, pitch_rad)
        return any(bool(entry.inside(direction)) for entry in self._entries)

    def render(self, rays_world: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
        """Penalty (float32, ≥ 0) and blocked mask (bool) for viewing rays of shape (h, w, 3).

        Apply as ``where(blocked, 0, max(saliency - penalty, 0))``; :meth:`suppress` does it.
        """
        rays = np.asarray(rays_world, dtype=float)
        if rays.ndim != 3 or rays.shape[2] != 3:
            raise ValueError(f"`rays_world` must have shape (h, w, 3); got {rays.shape}")
        penalty = np.zeros(rays.shape[:2], np.float32)
        blocked = np.zeros(rays.shape[:2], bool)
        flat32 = _flat32(rays) if self._entries else None
        for entry in self._entries:
            inside = entry.inside(rays, flat32=flat32)
            if entry.blocked_frame is not None:
                blocked |= inside
            else:
                np.maximum(penalty, np.where(inside, np.float32(self._penalty(entry)), np.float32(0.0)), out=penalty)
        return penalty, blocked

    def suppress(self, saliency: np.ndarray, rays_world: np.ndarray) -> np.ndarray:
        """A new map: ``saliency`` minus the habituation penalty (floored at 0), zero where blocked."""
        penalty, blocked = self.render(rays_world)
        out = np.maximum(np.asarray(saliency, dtype=np.float32) - penalty, 0.0)
        out[blocked] = 0.0
        return out
