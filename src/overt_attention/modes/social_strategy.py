"""The two ways social mode picks whom to look at (``socialAttentionMode``), behind one interface.

A strategy is asked only when a choice is due and faces are in view (a voice alone is engaged by
the mode itself, the design's case 3); it answers with a :class:`Pick`, which the engagement
(:mod:`.social_engagement`) carries out:

* :class:`SaliencyStrategy` — the social saliency map (faces weighted by nearness and habituated
  by the recent winners, a voice in view as the most salient stimulus); a voice outside the view
  turns the head to a person seen there recently, else it is ignored.
* :class:`RandomStrategy` — a random face other than the last one; every ``randomVoicePeriod``-th
  decision a glance at the voice.
"""

from __future__ import annotations

import abc
import math
from collections import deque
from dataclasses import dataclass
from typing import Deque, Optional, Sequence, Tuple

import numpy as np

from ..settings.keys.social import SocialSettings, SocialStrategy
from ..perception.geometry import CameraModel, wrap_angle_rad
from ..attention.social_saliency import VOICE_OWNER, VOICE_WEIGHT, MapFace, proximity_weight, social_saliency_map, winner_take_all
from ..types import HeadPose
from .social_choice import SocialChoice
from .social_people import Candidate, PeopleMemory, Voice, Win


@dataclass(frozen=True)
class View:
    """What a choice is made on: the faces in view, the camera model and head yaw of their message."""

    candidates: Sequence[Candidate]
    model: CameraModel
    head_yaw_rad: Optional[float]
    """The head's yaw (relative to the base now) when the faces were seen; None: unknown."""
    heading_rad: float
    """This tick's base heading (0 without localisation)."""


@dataclass(frozen=True)
class Pick:
    """A strategy's answer: one of a face of the view, the voice, or a person remembered out of view."""

    why: str
    face: Optional[Candidate] = None
    voice: Optional[Voice] = None
    remembered: Optional[Tuple[str, HeadPose]] = None


class Strategy(abc.ABC):
    """How social mode picks a face; ``reset`` on every entry of the mode."""

    #: Whether a voice onset ends the minimum fixation (and the hold of a lost person) at once.
    voice_onset_interrupts = False

    def reset(self) -> None:
        """Forget what past decisions left (the mode is entered again)."""

    @abc.abstractmethod
    def choose(self, view: View, voice: Optional[Voice], decision: int, now_s: float) -> Pick:
        """Pick among ``view.candidates`` (at least one) and ``voice``; ``decision`` counts from 1."""


class RandomStrategy(Strategy):
    """A random face, never the same one twice in a row; every ``randomVoicePeriod``-th decision the voice."""

    def __init__(self, settings: SocialSettings, rng: np.random.Generator) -> None:
        self._voice_period = settings.random_voice_period
        self._rng = rng
        self._last_label: Optional[str] = None

    def reset(self) -> None:
        self._last_label = None

    def choose(self, view: View, voice: Optional[Voice], decision: int, now_s: float) -> Pick:
        faces = view.candidates
        if voice is not None and self._voice_period > 0 and decision % self._voice_period == 0:
            return Pick(f"random: decision {decision}, a glance at the voice", voice=voice)
        choices = list(range(len(faces)))
        if len(choices) >= 2 and self._last_label is not None:
            others = [i for i in choices if faces[i].label != self._last_label]
            choices = others or choices
        index = choices[int(self._rng.integers(len(choices)))] if len(choices) > 1 else choices[0]
        chosen = faces[index]
        self._last_label = chosen.label if len(faces) >= 2 else None
        return Pick(f"random: face {chosen.label or '?'} of {len(faces)}", face=chosen)


class SaliencyStrategy(Strategy):
    """The winner of the social saliency map; the last ``habituationDecisions`` winners habituate."""

    voice_onset_interrupts = True

    def __init__(self, settings: SocialSettings, choice: SocialChoice, people: PeopleMemory) -> None:
        self.settings = settings
        self._choice = choice
        self._people = people
        self.winners: Deque[Win] = deque(maxlen=max(settings.habituation_decisions, 1))

    def reset(self) -> None:
        self.winners.clear()

    def _habituation(self, label: str, yaw_rad: float, voice: bool) -> float:
        """The salience factor of a stimulus that won ``k`` of the recent decisions: factor ** k."""
        if self.settings.habituation_decisions == 0:
            return 1.0
        tolerance_rad = self.settings.voice_face_tolerance_rad
        count = 0
        for win in self.winners:
            if voice:
                count += win.voice and abs(wrap_angle_rad(win.yaw_rad - yaw_rad)) <= tolerance_rad
            elif label and win.label:
                count += win.label == label
            else:
                count += (not win.voice) and abs(wrap_angle_rad(win.yaw_rad - yaw_rad)) <= tolerance_rad
        return self.settings.habituation_factor ** count

    def _voice_columns(self, view: View, voice: Optional[Voice]) -> Optional[Tuple[float, float]]:
        """The voice's band on the map (image columns), when the voice is inside the view."""
        if voice is None or view.head_yaw_rad is None:
            return None
        dyaw = voice.yaw_rad - view.head_yaw_rad
        if abs(dyaw) >= view.model.hfov_rad / 2.0:
            return None
        tolerance_rad = self.settings.voice_face_tolerance_rad
        left, _ = view.model.angles_to_pixel(dyaw + tolerance_rad, 0.0)
        right, _ = view.model.angles_to_pixel(dyaw - tolerance_rad, 0.0)
        return float(left), float(right)

    def choose(self, view: View, voice: Optional[Voice], decision: int, now_s: float) -> Pick:
        faces, model = view.candidates, view.model
        factors = [self._habituation(c.label, c.pose.yaw_rad, False) for c in faces]
        map_faces = [MapFace(c.x_px, c.y_px, c.width_px, c.height_px, proximity_weight(c.depth_m) * factor)
                     for c, factor in zip(faces, factors)]
        columns = self._voice_columns(view, voice)
        voice_factor = 1.0 if columns is None else self._habituation("", voice.yaw_rad, True)  # type: ignore[union-attr]
        salience, owner, band = social_saliency_map((model.height_px, model.width_px), map_faces,
                                                    voice_columns_px=columns, voice_salience=VOICE_WEIGHT * voice_factor)
        win = winner_take_all(salience, owner, band)
        self._choice.scored([c.label for c in faces], salience, owner, columns is not None, win)
        if win is None:  # cannot happen with faces in view; keep the engagement
            return Pick("saliency: empty map", face=faces[0])
        outside = "" if voice is None or columns is not None else ", voice outside the view ignored"
        if outside:
            remembered = self._people.speaker_toward(voice, {c.label for c in faces}, view.heading_rad,  # type: ignore[arg-type]
                                                     2.0 * self.settings.voice_face_tolerance_rad, now_s)
            if remembered is not None:
                label, pose, age_s = remembered
                self.winners.append(Win(label, pose.yaw_rad, True))
                return Pick(f"saliency: voice outside the view from face {label}, seen {age_s:.1f} s ago there: "
                            f"turning to them (yaw {math.degrees(pose.yaw_rad):.1f} deg)", remembered=(label, pose))
        if win.owner == VOICE_OWNER:
            self.winners.append(Win("", voice.yaw_rad, True))  # type: ignore[union-attr]
            return Pick(f"saliency: voice in view wins (salience {win.salience:.2f})", voice=voice)
        chosen = faces[win.owner]
        speaker = ", speaking" if win.voice_under else ""
        self.winners.append(Win(chosen.label, chosen.pose.yaw_rad, win.voice_under))
        habituated = f", habituation x{factors[win.owner]:.2f}" if factors[win.owner] < 1.0 else ""
        return Pick(f"saliency: face {chosen.label or '?'} wins with {win.salience:.2f} of {len(faces)} face(s)"
                    f"{speaker}{habituated}{outside}", face=chosen)


def make_strategy(settings: SocialSettings, *, rng: np.random.Generator, choice: SocialChoice,
                  people: PeopleMemory) -> Strategy:
    """The strategy ``socialAttentionMode`` names."""
    if settings.strategy is SocialStrategy.RANDOM:
        return RandomStrategy(settings, rng)
    return SaliencyStrategy(settings, choice, people)
