"""What a scanning shift chose, for the events: the winner and the best place outside its memory patch."""

from __future__ import annotations

import math
from typing import Optional, Sequence

import numpy as np

from ..explanation.events import ScoredTarget, TargetChoice


def scan_choice(final_map: Optional[np.ndarray], patch_radius_deg: float, label: str, salience: float,
                direction: np.ndarray, boxes: Sequence, rays_world: np.ndarray) -> TargetChoice:
    """The shift's winner, and as runner-up the most salient map cell outside the winner's patch.

    ``boxes`` are the scanning mode's face boxes (``rows``, ``cols`` and ``face``), so a runner-up
    inside a face is named after it.
    """
    patch_cos = math.cos(math.radians(patch_radius_deg))
    outside = rays_world @ np.asarray(direction, dtype=float) < patch_cos
    runner_up = None
    if final_map is not None and outside.any():
        index = int(np.argmax(np.where(outside, final_map, -np.inf)))
        row, col = divmod(index, final_map.shape[1])
        if final_map[row, col] > 0.0:
            box = next((b for b in boxes if b.rows[0] <= row < b.rows[1] and b.cols[0] <= col < b.cols[1]), None)
            name = f"face {box.face.label}" if box is not None else f"map ({col}, {row})"
            runner_up = ScoredTarget(name, float(final_map[row, col]), tuple(float(v) for v in rays_world[row, col]))
    winner = ScoredTarget(label, salience, tuple(float(v) for v in direction))
    return TargetChoice(winner, runner_up, "most salient in the scan range")
