"""What social mode reports about its choice: the engaged target with the scores of the last decision.

Kept apart from the mode so the mode says only where it is in its decision; the events
(:mod:`overt_attention.explanation.events`) and the debug images read what is built here.
"""

from __future__ import annotations

import math
from typing import Dict, Optional, Sequence

import numpy as np

from ..explanation.events import ScoredTarget, TargetChoice, gaze_direction_world
from ..explanation.explain import DebugMaps
from ..attention.social_saliency import VOICE_OWNER


def target_id(kind, label: str) -> str:
    """A target's id in the events: ``face LABEL`` or ``voice`` (``kind``: a target kind or its name)."""
    return "voice" if getattr(kind, "value", kind) == "voice" else f"face {label or '?'}"


class SocialChoice:
    """The scores of the last saliency decision, and the choice they give with the engaged target."""

    def __init__(self) -> None:
        self.scores: Dict[str, float] = {}
        self.debug_maps: Optional[DebugMaps] = None

    def scored(self, labels: Sequence[str], salience: np.ndarray, owner: np.ndarray, voice_in_view: bool,
               winner=None) -> None:
        """Each face's peak salience on the map (and the voice band's), from one decision; ``winner``
        the map's winner (a :class:`~overt_attention.attention.social_saliency.MapWinner`, or None)."""
        self.scores = {target_id("face", label): float(salience[owner == i].max(initial=0.0))
                       for i, label in enumerate(labels)}
        if voice_in_view:
            self.scores["voice"] = float(salience[owner == VOICE_OWNER].max(initial=0.0))
        self.debug_maps = DebugMaps(saliency=salience, winner_px=(winner.x_px, winner.y_px) if winner else None)

    def choice(self, target, heading_rad: float, reason: str = "") -> TargetChoice:
        """The engaged ``target`` (a social Target, or None) as the events report it."""
        if target is None:
            return TargetChoice(None, reason=reason)
        tid = target_id(target.kind, target.label)
        ranked = tuple(sorted((ScoredTarget(k, v) for k, v in self.scores.items()), key=lambda c: -c.score))
        runner_up = next((c for c in ranked if c.target_id != tid), None)
        distance = target.distance_m if math.isfinite(target.distance_m) else None
        winner = ScoredTarget(tid, self.scores.get(tid, math.nan), gaze_direction_world(target.pose, heading_rad),
                              distance)
        return TargetChoice(winner, runner_up, reason, ranked)


class SocialExplanation:
    """What social mode shows the events and the debug images, read from its state when asked.

    A mixin of :class:`~overt_attention.modes.social.SocialMode`: ``self.target`` is the engaged
    target, ``self._heading_now_rad`` this tick's base heading, and the mode hands each saliency
    decision's map to ``self.choice.scored``.
    """

    @property
    def choice(self) -> SocialChoice:
        found = self.__dict__.get("_social_choice")
        if found is None:
            found = self.__dict__["_social_choice"] = SocialChoice()
        return found

    @property
    def target_choice(self) -> TargetChoice:
        heading = getattr(self, "_heading_now_rad", None)
        return self.choice.choice(getattr(self, "target", None), heading if heading is not None else 0.0)

    @property
    def debug_maps(self) -> Optional[DebugMaps]:
        return self.choice.debug_maps
