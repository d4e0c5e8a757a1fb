"""What social mode reports about its choice: the engaged target with the scores of the last decision.

Kept apart from the mode so the mode says only where it is in its decision; the events
(:mod:`overt_attention.events`) and the debug images read what is built here.
"""

from __future__ import annotations

import math
from typing import Dict, Optional, Sequence

import numpy as np

from ..events import ScoredTarget, TargetChoice, gaze_direction_world
from ..explain import DebugMaps
from ..social_saliency import VOICE_OWNER


def target_id(kind: str, label: str) -> str:
    """A target's id in the events: ``face LABEL`` or ``voice``."""
    return "voice" if kind == "voice" else f"face {label or '?'}"


class SocialChoice:
    """The scores of the last saliency decision, and the choice they give with the engaged target."""

    def __init__(self) -> None:
        self.scores: Dict[str, float] = {}
        self.debug_maps: Optional[DebugMaps] = None

    def scored(self, labels: Sequence[str], salience: np.ndarray, owner: np.ndarray, voice_in_view: bool,
               winner_px=None) -> None:
        """Each face's peak salience on the map (and the voice band's), from one decision."""
        self.scores = {target_id("face", label): float(salience[owner == i].max(initial=0.0))
                       for i, label in enumerate(labels)}
        if voice_in_view:
            self.scores["voice"] = float(salience[owner == VOICE_OWNER].max(initial=0.0))
        self.debug_maps = DebugMaps(saliency=salience, winner_px=winner_px)

    def choice(self, target, heading_rad: float, reason: str) -> TargetChoice:
        """The engaged ``target`` (a social Target, or None) as the events report it."""
        if target is None:
            return TargetChoice(None, reason=reason or "nobody to attend")
        tid = target_id(target.kind, target.label)
        ranked = tuple(sorted((ScoredTarget(k, v) for k, v in self.scores.items()), key=lambda c: -c.score))
        runner_up = next((c for c in ranked if c.target_id != tid), None)
        distance = target.distance_m if math.isfinite(target.distance_m) else None
        winner = ScoredTarget(tid, self.scores.get(tid, math.nan), gaze_direction_world(target.pose, heading_rad),
                              distance)
        return TargetChoice(winner, runner_up, reason, ranked)
