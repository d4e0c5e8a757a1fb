"""Engagement for social mode: whom the head attends, how it follows them, and how long it stays.

The engaged target is a person's face (followed by ``face_label_id``, else by the nearest face in
angle, aimed a little ahead while they move) or a voice direction (its speaker's face engaged as
soon as one is in view toward it). Another choice may replace it only after ``minFixationTime``; a
face that disappears is held for ``lostTargetTimeout``. The strategies (:mod:`.social_strategy`)
choose; this part carries the choice out and follows it until it ends.
"""

from __future__ import annotations

import logging
import math
from typing import Callable, List, Optional, Tuple

from ..settings.keys.social import SocialSettings
from ..perception.geometry import wrap_angle_rad
from ..types import GazeRequest, HeadPose
from .base import CENTRE_POSE
from .social_people import Candidate, Hypothesis, Target, TargetKind, Voice, describe, mirror_yaw
from .social_voice import VoiceOnsets, back_search_request, face_toward

LOGGER = logging.getLogger(__name__)

#: A face without a usable label is the engaged person when it is this close in yaw to them.
TRACK_GATE_RAD = math.radians(12.0)
#: How far ahead of the latest face message a moving person is aimed at: the message's age plus
#: about half a gaze shift (a retargeted minimum-jerk shift trails a steadily moving target by that).
TRACK_LEAD_S = 0.25
#: Smoothing of the engaged person's angular velocity (weight of the newest estimate).
TRACK_VELOCITY_GAIN = 0.5
#: Fastest angular motion of a person the prediction believes (rad/s).
TRACK_MAX_RATE_RAD_S = math.radians(60.0)
#: Fastest change of a person's angular rate the prediction believes (rad/s²): a walker starting,
#: stopping or turning at 2 m changes by well under this, while a face box that jumps when a
#: person turns their head (profile to frontal) would otherwise read as a burst of speed.
TRACK_MAX_RATE_CHANGE_RAD_S2 = math.radians(90.0)

Step = Tuple[Optional[GazeRequest], str]
"""A gaze request (or None: send nothing) and the reason for the decision line."""


def comfort_pitch(settings: SocialSettings, pitch_rad: float) -> float:
    """The pitch brought into ``comfortPitchRange``."""
    low, high = settings.comfort_pitch_range_rad
    return min(max(pitch_rad, low), high)


def gaze_at(settings: SocialSettings, pose: HeadPose) -> GazeRequest:
    """A gaze request toward ``pose`` at a comfortable pitch, base turns allowed."""
    return GazeRequest(HeadPose(comfort_pitch(settings, pose.pitch_rad), pose.yaw_rad), allow_base=True)


class Engagement:
    """The engaged target, the end of its minimum fixation, and the faces in view it is matched in.

    The mode sets ``view``, ``face_stamp_s`` and ``heading_rad`` every tick before asking anything;
    ``on_new_target`` runs whenever another person or voice becomes the target (the gaze aversion
    counts mutual gaze from zero then).
    """

    def __init__(self, settings: SocialSettings, on_new_target: Callable[[], None]) -> None:
        self.settings = settings
        self._on_new_target = on_new_target
        self.reset()

    def reset(self) -> None:
        self.target: Optional[Target] = None
        self.fixation_until_s = -math.inf
        self.view: List[Candidate] = []
        """The faces of the latest fresh face message, as gaze targets."""
        self.face_stamp_s: Optional[float] = None
        """The stamp of the latest face message (the prediction aims ahead from it)."""
        self.heading_rad = 0.0
        """This tick's base heading (0 without localisation)."""

    def _new_target(self, target: Target) -> None:
        self.target = target
        self._on_new_target()

    # -- following -----------------------------------------------------------------------------
    def match(self, target: Target) -> Optional[Candidate]:
        """The face in view that is ``target``: by label, else the nearest in yaw within the gate."""
        if target.label:
            for candidate in self.view:
                if candidate.label == target.label:
                    return candidate
        yaw = target.pose.yaw_rad
        near = [c for c in self.view if abs(c.pose.yaw_rad - yaw) <= TRACK_GATE_RAD]
        return min(near, key=lambda c: abs(c.pose.yaw_rad - yaw)) if near else None

    def follow(self, new_faces: bool, voice: Optional[Voice], now_s: float, *, motion_active: bool,
               onsets: VoiceOnsets) -> Step:
        """Keep the gaze on the engaged target; end it when it is lost (the target must be set)."""
        target = self.target
        assert target is not None
        if target.kind is TargetKind.FACE:
            return self._follow_face(target, new_faces, now_s)
        return self._follow_voice(target, new_faces, voice, now_s, motion_active, onsets)

    def _follow_face(self, target: Target, new_faces: bool, now_s: float) -> Step:
        """Follow the person in each new face message; drop them after the lost-target hold."""
        if new_faces:
            found = self.match(target)
            if found is not None:
                target.label = found.label or target.label
                target.pose = self.predict(target, found, now_s)
                target.saw(found, now_s)
                return self._gaze(target.pose), f"following face {target.label or '?'} ({describe(found)})"
            target.seen_fresh = False
        elif not self.view:
            target.seen_fresh = False
        hold_s = self.settings.lost_target_timeout_s
        if now_s - target.last_seen_s > hold_s:
            LOGGER.debug("social: lost face %s after %.2f s", target.label, now_s - target.last_seen_s)
            self.target = None
            self.fixation_until_s = -math.inf
            return None, f"lost face {target.label or '?'} for more than {hold_s:g} s"
        return None, ""

    def _follow_voice(self, target: Target, new_faces: bool, voice: Optional[Voice], now_s: float,
                      motion_active: bool, onsets: VoiceOnsets) -> Step:
        """A voice target: engage its speaker's face, follow its new messages, or end the search."""
        band_rad = 2 * self.settings.voice_face_tolerance_rad
        # A voice that won stands for its speaker: a face in view toward it is the speaker, engaged
        # at once (the minimum fixation is about moving on to another person, not about finding this
        # one). A voice searched for ends in a decision instead (the mode's decision_due).
        if new_faces and not target.searching:
            speaker = face_toward(self.view, target.pose.yaw_rad, band_rad)
            if speaker is not None:
                return self.engage_face(speaker, now_s, why=(
                    f"the speaker's face found toward the voice (yaw {math.degrees(target.pose.yaw_rad):.1f} deg)"))
        # A voice direction: follow new messages of it while it is the front hypothesis.
        if voice is not None and target.hypothesis is Hypothesis.FRONT \
                and abs(wrap_angle_rad(voice.yaw_rad - target.pose.yaw_rad)) <= band_rad \
                and voice.stamp_s != target.last_seen_s:
            target.last_seen_s, target.back_yaw_rad = voice.stamp_s, mirror_yaw(voice)
            if abs(wrap_angle_rad(voice.yaw_rad - target.pose.yaw_rad)) > self.settings.voice_face_tolerance_rad:
                target.pose = HeadPose(target.pose.pitch_rad, voice.yaw_rad)
                return self._gaze(target.pose), f"voice at yaw {math.degrees(voice.yaw_rad):.1f} deg"
        if motion_active:
            self.fixation_until_s = max(self.fixation_until_s, now_s + self.settings.min_fixation_s)
        if target.searching and now_s >= self.fixation_until_s and not self.view:
            if (self.settings.voice_back_search and target.hypothesis is Hypothesis.FRONT
                    and target.back_yaw_rad is not None
                    and onsets.persists(target.pose.yaw_rad + self.heading_rad, voice is not None, band_rad, now_s)):
                return self._look_behind(target, now_s)
            self.target = None
            return None, "no face found toward the voice"
        return None, ""

    def _look_behind(self, target: Target, now_s: float) -> Step:
        """No face toward a persisting voice: look where it would come from behind (``voiceBackSearch``)."""
        assert target.back_yaw_rad is not None
        gaze, duration_s = back_search_request(target.pose, target.back_yaw_rad,
                                               comfort_pitch(self.settings, target.pose.pitch_rad))
        target.hypothesis, target.pose = Hypothesis.BACK, gaze.pose
        self.fixation_until_s = now_s + duration_s + self.settings.min_fixation_s
        return gaze, (f"no face toward a persisting voice; looking behind (yaw "
                      f"{math.degrees(target.back_yaw_rad):.1f} deg, over {duration_s:.1f} s)")

    def predict(self, target: Target, found: Candidate, now_s: float) -> HeadPose:
        """Aim a little ahead of a moving person: their angular rate times the message age and a lead."""
        stamp = self.face_stamp_s if self.face_stamp_s is not None else now_s
        world_yaw = found.pose.yaw_rad + self.heading_rad
        if target.world_yaw_rad is not None and target.world_stamp_s is not None and stamp - target.world_stamp_s > 1e-3:
            rate = wrap_angle_rad(world_yaw - target.world_yaw_rad) / (stamp - target.world_stamp_s)
            rate = max(-TRACK_MAX_RATE_RAD_S, min(TRACK_MAX_RATE_RAD_S, rate))
            change = TRACK_VELOCITY_GAIN * (rate - target.yaw_rate_rad_s)
            most = TRACK_MAX_RATE_CHANGE_RAD_S2 * (stamp - target.world_stamp_s)
            target.yaw_rate_rad_s += max(-most, min(most, change))
        target.world_yaw_rad, target.world_stamp_s = world_yaw, stamp
        lead_s = (now_s - stamp) + TRACK_LEAD_S
        return HeadPose(found.pose.pitch_rad, found.pose.yaw_rad + target.yaw_rate_rad_s * lead_s)

    # -- engaging a choice ---------------------------------------------------------------------
    def engage_face(self, chosen: Candidate, now_s: float, *, why: str) -> Step:
        """Engage a face of the view (the same person again: keep following them)."""
        same = self.target is not None and self.target.kind is TargetKind.FACE and self.match(self.target) is chosen
        if same:
            # The same person again: keep aiming ahead of them as the following does (a re-decision
            # that aimed at the raw face would pull the head back behind a walker every fixation).
            self.target.pose = self.predict(self.target, chosen, now_s)
        else:
            self._new_target(Target(TargetKind.FACE, chosen.label, chosen.pose, since_s=now_s, last_seen_s=now_s,
                                    depth_m=chosen.depth_m, mutual_gaze=chosen.mutual_gaze))
        target = self.target
        assert target is not None
        target.saw(chosen, now_s)
        self.fixation_until_s = now_s + self.settings.min_fixation_s
        return self._gaze(target.pose), f"{why} ({describe(chosen)}){'; stays' if same else ''}"

    def engage_voice(self, voice: Voice, now_s: float, *, searching: bool, why: str) -> Step:
        """Engage a voice direction; ``searching``: no face was in view (the design's case 3)."""
        pitch = comfort_pitch(self.settings, CENTRE_POSE.pitch_rad)
        self._new_target(Target(TargetKind.VOICE, "", HeadPose(pitch, voice.yaw_rad), since_s=now_s,
                                last_seen_s=voice.stamp_s, searching=searching, back_yaw_rad=mirror_yaw(voice)))
        self.fixation_until_s = now_s + self.settings.min_fixation_s
        return gaze_at(self.settings, HeadPose(pitch, voice.yaw_rad)), f"{why}: yaw {math.degrees(voice.yaw_rad):.1f} deg"

    def engage_remembered(self, label: str, pose: HeadPose, now_s: float, *, why: str) -> Step:
        """Engage a person seen earlier out of view (where a voice outside the view comes from)."""
        self._new_target(Target(TargetKind.FACE, label, pose, since_s=now_s, last_seen_s=now_s, seen_fresh=False))
        self.fixation_until_s = now_s + self.settings.min_fixation_s
        return self._gaze(pose), why

    def _gaze(self, pose: HeadPose) -> GazeRequest:
        return gaze_at(self.settings, pose)
