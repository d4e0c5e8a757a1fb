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

Rendering: :meth:`AttentionMemory.render` takes the viewing rays of a saliency map (see
:func:`map_rays_world`, which builds them from the camera model, the head pose at the image's
capture time and the base heading) and returns the penalty and the blocked mask for that map.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass
from typing import List, Optional, Tuple

import numpy as np

from .geometry import CameraModel, direction_from_angles, head_rotation
from .types import HeadPose

LOGGER = logging.getLogger(__name__)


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

    habituation_rate: float = 0.1
    habituation_frames: int = 50
    ior_frames: int = 50
    habituation_time_s: Optional[float] = None
    ior_time_s: Optional[float] = None
    patch_radius_deg: float = 5.0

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
    def from_config(cls, config) -> "MemoryConfig":
        """Read the scanning keys (``habituationRate`` ... ``attentionPatchRadius``); 0 s means "count frames"."""
        hab_s = float(config.value("habituationTime"))
        ior_s = float(config.value("iorTime"))
        return cls(
            habituation_rate=float(config.value("habituationRate")),
            habituation_frames=int(config.value("habituationFrames")),
            ior_frames=int(config.value("iorFrames")),
            habituation_time_s=hab_s if hab_s > 0.0 else None,
            ior_time_s=ior_s if ior_s > 0.0 else None,
            patch_radius_deg=float(config.value("attentionPatchRadius")),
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


@dataclass
class _Entry:
    direction: np.ndarray
    created_frame: int
    created_s: float
    blocked_frame: Optional[int] = None
    blocked_s: Optional[float] = None
    label: str = ""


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
        self._entries: List[_Entry] = []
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
        self._entries.append(_Entry(direction, self._frame, self._stamp_s, label=label))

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
        return any(float(entry.direction @ direction) >= self._cos_radius for entry in self._entries)

    def render(self, rays_world: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
        """Penalty (float32, ≥ 0) and blocked mask (bool) for viewing rays of shape (h, w, 3).

        Apply as ``where(blocked, 0, max(saliency - penalty, 0))``; :meth:`suppress` does it.
        """
        rays = np.asarray(rays_world, dtype=float)
        if rays.ndim != 3 or rays.shape[2] != 3:
            raise ValueError(f"`rays_world` must have shape (h, w, 3); got {rays.shape}")
        penalty = np.zeros(rays.shape[:2], np.float32)
        blocked = np.zeros(rays.shape[:2], bool)
        for entry in self._entries:
            inside = rays @ entry.direction >= self._cos_radius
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
