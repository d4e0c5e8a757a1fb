"""Social mode: look at the people around, choose whom to attend, and stay with them naturally.

The four cases of D5.3 §4.5, decided on the latest fresh face message and voice direction:

1. faces and a voice: the strategy chooses (``saliency``: the voice inside the view is the most
   salient stimulus and its speaker's face wins; a voice outside the view is ignored; ``random``:
   a random face, every ``randomVoicePeriod``-th decision the voice);
2. faces only: the strategy chooses among the faces;
3. a voice only: turn toward it (and the base beyond ``realignmentThreshold``) and stay, engaging a
   face found there; ``voiceBackSearch`` (off) looks behind for a persisting voice (:mod:`.social_voice`);
4. neither: stay still; after ``neutralPoseTimeout`` return to the neutral pose.

Engagement: the chosen person is followed by ``face_label_id`` (else the nearest face in angle) at
every face message; another face may win only after ``minFixationTime`` (a voice onset ends that
wait: people turn to whoever starts to speak); a person who disappears is held for
``lostTargetTimeout``. Optional gaze aversion looks briefly away after long mutual gaze.

States: ``idle`` (no target; neutral pose after the timeout) → ``engaged`` (a face or a voice).
Status is ``SUCCESS`` while the engaged person has mutual gaze within ``engagementRadius``.
"""

from __future__ import annotations

import logging
import math
from collections import deque
from typing import Deque, Dict, List, Optional, Tuple

import numpy as np

from ..config_keys.social import SocialStrategy
from ..geometry import wrap_angle_rad
from ..social_saliency import (
    VOICE_OWNER, VOICE_WEIGHT, MapFace, proximity_weight, social_saliency_map, winner_take_all,
)
from ..resolve import Resolved, ResolvedFaces, ResolvedSound
from ..types import Decision, GazeRequest, HeadPose, ModeName, ModeStatus
from .base import CENTRE_POSE, Mode, ModeContext, ModeRequest
from .social_aversion import AversionAction, GazeAversion
from .social_choice import SocialExplanation
from .social_people import Candidate, Hypothesis, Target, TargetKind, Voice, Win, describe, mirror_yaw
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
#: How long a face seen is remembered, so a voice outside the view can be matched to that person.
PERSON_MEMORY_S = 10.0
#: Most people remembered at once (the oldest forgotten first): memory stays bounded however many pass.
PERSON_MEMORY_MAX = 64
#: Duration of the calm return to the neutral pose.
NEUTRAL_MOVE_S = 1.5


class SocialMode(SocialExplanation, Mode):
    """Faces and voices, the saliency and random strategies, engagement and optional gaze aversion."""
    reads_faces = True

    name = ModeName.SOCIAL
    #: Following a person retargets once the target moved 1 deg (the motion layer's default is 2).
    gaze_dead_zone_deg = 1.0

    def __init__(self, context: ModeContext, *, rng: Optional[np.random.Generator] = None) -> None:
        super().__init__(context)
        if rng is not None and not isinstance(rng, np.random.Generator):
            raise TypeError(f"`rng` must be a numpy.random.Generator or None; got {type(rng).__name__}")
        self._rng = rng if rng is not None else np.random.default_rng()
        self.settings = context.config.social
        self.enter(0.0, ModeRequest(ModeName.SOCIAL))

    # -- lifecycle -----------------------------------------------------------------------------
    def enter(self, now_s: float, request: ModeRequest) -> None:
        self.target: Optional[Target] = None
        self.fixation_until_s = -math.inf
        self.decisions = 0
        self.winners: Deque[Win] = deque(maxlen=max(self.settings.habituation_decisions, 1))
        self._last_random_label: Optional[str] = None
        self._last_face_stamp: Optional[float] = None
        self._last_sound_stamp: Optional[float] = None
        self._voice_onsets = VoiceOnsets()
        self._view: List[Candidate] = []
        self._memory: Dict[str, Tuple[HeadPose, float, float]] = {}  # label -> (pose, heading, seen_s)
        self._view_model = None  # the face camera model of the latest view (set on the first tick)
        self._head_yaw_at_view: Optional[float] = None
        self._last_stimulus_s = now_s
        self._neutral_sent = False
        self._heading_now_rad: Optional[float] = None
        self._averter = GazeAversion(self.settings)
        self.waiting_for = ()

    def exit(self, now_s: float) -> None:
        self.target = None

    # -- the tick ------------------------------------------------------------------------------
    def step(self, seen: Resolved, now_s: float) -> Decision:
        if seen.head_now is None:
            self.waiting_for = ("JointState",)
            return Decision(ModeStatus.DEFAULT, reason="social: waiting for the head joint states")
        self.waiting_for = ()
        self._heading_now_rad = seen.heading_now_rad  # the latest pose carried on to now_s
        if self._view_model is None:
            self._view_model = seen.face_model
        faces = self._fresh_faces(seen.faces, now_s)
        new_faces = faces is not None and faces.stamp_s != self._last_face_stamp
        if faces is None:
            self._view = []
        elif new_faces:
            self._last_face_stamp = faces.stamp_s
            self._view = self._candidates(faces, seen, now_s)
        voice, onset = self._fresh_voice(seen, now_s)
        if voice is not None and onset:
            self._voice_onsets.add(voice.stamp_s, voice.yaw_rad + (self._heading_now_rad or 0.0))
        if self._view or voice is not None:
            self._last_stimulus_s = now_s
            self._neutral_sent = False

        gaze: Optional[GazeRequest] = None
        reason = ""
        if self.target is not None:
            gaze, reason = self._follow(new_faces, voice, now_s)
        if self._decision_due(new_faces, voice, onset, now_s):
            chosen = self._decide(voice, now_s)
            if chosen is not None:
                gaze, reason = chosen
        if self.target is None and gaze is None:
            gaze, reason = self._idle(now_s)
        gaze, aversion_reason = self._aversion(gaze, now_s)
        status = self._status(now_s)
        reason = "; ".join(part for part in (reason, aversion_reason) if part)
        if status is ModeStatus.SUCCESS and reason:
            reason += "; engaged visitor (mutual gaze)"
        return Decision(status, gaze=gaze, reason=f"social: {reason}" if reason else "")

    # -- inputs --------------------------------------------------------------------------------
    def _fresh_faces(self, frame: Optional[ResolvedFaces], now_s: float) -> Optional[ResolvedFaces]:
        if frame is None or not frame.faces or now_s - frame.stamp_s > self.settings.percept_max_age_s:
            return None
        return frame

    def _fresh_voice(self, seen: Resolved, now_s: float) -> Tuple[Optional[Voice], bool]:
        """The latest voice if fresh, and whether it starts speech (after a silence longer than the age)."""
        heard = seen.sound
        if heard is None or not math.isfinite(heard.sound.azimuth_rad) or now_s - heard.stamp_s > self.settings.percept_max_age_s:
            return None, False
        onset = False
        if heard.stamp_s != self._last_sound_stamp:
            onset = self._last_sound_stamp is None or heard.stamp_s - self._last_sound_stamp > self.settings.percept_max_age_s
            self._last_sound_stamp = heard.stamp_s
        return self._voice(heard, seen), onset

    @staticmethod
    def _voice(heard: ResolvedSound, seen: Resolved) -> Optional[Voice]:
        if heard.gaze is None:
            return None
        return Voice(heard.stamp_s, seen.head_pose(heard.gaze).yaw_rad, heard.sound.azimuth_rad)

    def _candidates(self, frame: ResolvedFaces, seen: Resolved, now_s: float) -> List[Candidate]:
        self._view_model = frame.model
        self._head_yaw_at_view = None if frame.head_gaze is None else seen.head_pose(frame.head_gaze).yaw_rad
        out: List[Candidate] = []
        for person in frame.faces:
            face = person.face
            if person.gaze is None:
                continue
            pose = seen.head_pose(person.gaze)  # relative to the base now
            out.append(Candidate(face.label, pose, person.depth_m, person.depth_estimated, face.mutual_gaze,
                                 face.x_px, face.y_px, face.width_px, face.height_px, person.distance_m))
            if face.label:
                self._memory.pop(face.label, None)  # re-inserted last: the dict stays in order of sighting
                self._memory[face.label] = (pose, self._heading_now(now_s), now_s)
        self._forget_people(now_s)
        return out

    def _forget_people(self, now_s: float) -> None:
        """Drop people not seen for ``PERSON_MEMORY_S`` and the oldest beyond ``PERSON_MEMORY_MAX``."""
        stale = [label for label, (_, _, seen_s) in self._memory.items()
                 if now_s - seen_s > PERSON_MEMORY_S or seen_s > now_s]
        for label in stale:
            del self._memory[label]
        while len(self._memory) > PERSON_MEMORY_MAX:
            del self._memory[next(iter(self._memory))]

    def _heading_now(self, now_s: float) -> float:
        """The base heading at ``now_s`` (this tick's), 0 without localisation."""
        return 0.0 if self._heading_now_rad is None else self._heading_now_rad

    def _remembered_speaker(self, voice: Voice, now_s: float) -> Optional[Tuple[str, HeadPose, float]]:
        """A person seen recently (not in view now) where a voice outside the view comes from."""
        in_view = {c.label for c in self._view}
        heading = self._heading_now(now_s)
        best = None
        for label, (pose, seen_heading, seen_s) in self._memory.items():
            if label in in_view or now_s - seen_s > PERSON_MEMORY_S:
                continue
            yaw_now = wrap_angle_rad(pose.yaw_rad + seen_heading - heading)
            miss = abs(wrap_angle_rad(yaw_now - voice.yaw_rad))
            if miss <= 2.0 * self.settings.voice_face_tolerance_rad and (best is None or miss < best[2]):
                best = (label, HeadPose(pose.pitch_rad, yaw_now), miss, now_s - seen_s)
        return None if best is None else (best[0], best[1], best[3])

    # -- engagement ----------------------------------------------------------------------------
    def _match(self, target: Target) -> Optional[Candidate]:
        if target.label:
            for candidate in self._view:
                if candidate.label == target.label:
                    return candidate
        yaw = target.pose.yaw_rad
        near = [c for c in self._view if abs(c.pose.yaw_rad - yaw) <= TRACK_GATE_RAD]
        return min(near, key=lambda c: abs(c.pose.yaw_rad - yaw)) if near else None

    def _follow(self, new_faces: bool, voice: Optional[Voice], now_s: float) -> Tuple[Optional[GazeRequest], str]:
        """Keep the gaze on the engaged target; drop a face lost for longer than the grace period."""
        target = self.target
        assert target is not None
        if target.kind is TargetKind.FACE:
            if new_faces:
                found = self._match(target)
                if found is not None:
                    target.label = found.label or target.label
                    target.pose = self._predict(target, found, now_s)
                    target.depth_m = found.depth_m
                    target.distance_m = found.distance_m
                    target.mutual_gaze = found.mutual_gaze
                    if found.mutual_gaze:
                        target.last_mutual_s = now_s
                    target.last_seen_s = now_s
                    target.seen_fresh = True
                    return self._gaze(target.pose), f"following face {target.label or '?'} ({describe(found)})"
                target.seen_fresh = False
            elif not self._view:
                target.seen_fresh = False
            if now_s - target.last_seen_s > self.settings.lost_target_timeout_s:
                LOGGER.debug("social: lost face %s after %.2f s", target.label, now_s - target.last_seen_s)
                self.target = None
                self.fixation_until_s = -math.inf
                return None, f"lost face {target.label or '?'} for more than {self.settings.lost_target_timeout_s:g} s"
            return None, ""
        # A voice that won stands for its speaker: a face in view toward it is the speaker, engaged
        # at once (the minimum fixation is about moving on to another person, not about finding this
        # one). A voice searched for ends in a decision instead (_decision_due).
        if new_faces and not target.searching:
            speaker = face_toward(self._view, target.pose.yaw_rad, 2 * self.settings.voice_face_tolerance_rad)
            if speaker is not None:
                return self._engage_face(speaker, now_s, why=(
                    f"the speaker's face found toward the voice (yaw {math.degrees(target.pose.yaw_rad):.1f} deg)"))
        # A voice direction: follow new messages of it while it is the front hypothesis.
        if voice is not None and target.hypothesis is Hypothesis.FRONT and abs(wrap_angle_rad(voice.yaw_rad - target.pose.yaw_rad)) <= 2 * self.settings.voice_face_tolerance_rad \
                and voice.stamp_s != target.last_seen_s:
            target.last_seen_s, target.back_yaw_rad = voice.stamp_s, mirror_yaw(voice)
            if abs(wrap_angle_rad(voice.yaw_rad - target.pose.yaw_rad)) > self.settings.voice_face_tolerance_rad:  # else: already there
                target.pose = HeadPose(target.pose.pitch_rad, voice.yaw_rad)
                return self._gaze(target.pose), f"voice at yaw {math.degrees(voice.yaw_rad):.1f} deg"
        motion = self.context.motion
        if motion is not None and motion.active(now_s):
            self.fixation_until_s = max(self.fixation_until_s, now_s + self.settings.min_fixation_s)
        if target.searching and now_s >= self.fixation_until_s and not self._view:
            if (self.settings.voice_back_search and target.hypothesis is Hypothesis.FRONT and target.back_yaw_rad is not None
                    and self._voice_onsets.persists(target.pose.yaw_rad + (self._heading_now_rad or 0.0),
                                                    voice is not None, 2 * self.settings.voice_face_tolerance_rad, now_s)):
                gaze, duration_s = back_search_request(target.pose, target.back_yaw_rad,
                                                       self._comfort_pitch(target.pose.pitch_rad))
                target.hypothesis, target.pose = Hypothesis.BACK, gaze.pose
                self.fixation_until_s = now_s + duration_s + self.settings.min_fixation_s
                return gaze, (f"no face toward a persisting voice; looking behind (yaw "
                              f"{math.degrees(target.back_yaw_rad):.1f} deg, over {duration_s:.1f} s)")
            self.target = None
            return None, "no face found toward the voice"
        return None, ""

    def _predict(self, target: Target, found: Candidate, now_s: float) -> HeadPose:
        """Aim a little ahead of a moving person: their angular rate times the message age and a lead."""
        stamp = self._last_face_stamp if self._last_face_stamp is not None else now_s
        world_yaw = found.pose.yaw_rad + self._heading_now(now_s)
        if target.world_yaw_rad is not None and target.world_stamp_s is not None and stamp - target.world_stamp_s > 1e-3:
            rate = wrap_angle_rad(world_yaw - target.world_yaw_rad) / (stamp - target.world_stamp_s)
            rate = max(-TRACK_MAX_RATE_RAD_S, min(TRACK_MAX_RATE_RAD_S, rate))
            change = TRACK_VELOCITY_GAIN * (rate - target.yaw_rate_rad_s)
            most = TRACK_MAX_RATE_CHANGE_RAD_S2 * (stamp - target.world_stamp_s)
            target.yaw_rate_rad_s += max(-most, min(most, change))
        target.world_yaw_rad, target.world_stamp_s = world_yaw, stamp
        lead_s = (now_s - stamp) + TRACK_LEAD_S
        return HeadPose(found.pose.pitch_rad, found.pose.yaw_rad + target.yaw_rate_rad_s * lead_s)

    def _decision_due(self, new_faces: bool, voice: Optional[Voice], onset: bool, now_s: float) -> bool:
        target = self.target
        if target is None:
            return bool(self._view) or voice is not None
        if target.kind is TargetKind.VOICE and target.searching:
            return bool(self._view)  # faces found toward the voice: engage; none: _follow ends the search
        if onset and self.settings.strategy is SocialStrategy.SALIENCY:
            return True  # a voice onset ends the minimum fixation (and the hold of a lost person)
        if target.kind is TargetKind.FACE and not target.seen_fresh:
            return False  # a lost person is held for the grace period before the next choice
        return now_s >= self.fixation_until_s and (new_faces or (voice is not None and not self._view))

    def _decide(self, voice: Optional[Voice], now_s: float) -> Optional[Tuple[GazeRequest, str]]:
        if not self._view:
            if voice is None:
                return None
            return self._engage_voice(voice, now_s, searching=True, why="voice only (no face in view)")
        self.decisions += 1
        if self.settings.strategy is SocialStrategy.RANDOM:
            return self._decide_random(voice, now_s)
        return self._decide_saliency(voice, now_s)

    def _decide_random(self, voice: Optional[Voice], now_s: float) -> Tuple[GazeRequest, str]:
        if voice is not None and self.settings.random_voice_period > 0 and self.decisions % self.settings.random_voice_period == 0:
            return self._engage_voice(voice, now_s, searching=False,
                                      why=f"random: decision {self.decisions}, a glance at the voice")
        choices = list(range(len(self._view)))
        if len(choices) >= 2 and self._last_random_label is not None:
            others = [i for i in choices if self._view[i].label != self._last_random_label]
            choices = others or choices
        index = choices[int(self._rng.integers(len(choices)))] if len(choices) > 1 else choices[0]
        chosen = self._view[index]
        self._last_random_label = chosen.label if len(self._view) >= 2 else None
        return self._engage_face(chosen, now_s, why=f"random: face {chosen.label or '?'} of {len(self._view)}")

    def _habituation(self, label: str, yaw_rad: float, voice: bool) -> Tuple[float, int]:
        if self.settings.habituation_decisions == 0:
            return 1.0, 0
        count = 0
        for win in self.winners:
            if voice:
                count += win.voice and abs(wrap_angle_rad(win.yaw_rad - yaw_rad)) <= self.settings.voice_face_tolerance_rad
            elif label and win.label:
                count += win.label == label
            else:
                count += (not win.voice) and abs(wrap_angle_rad(win.yaw_rad - yaw_rad)) <= self.settings.voice_face_tolerance_rad
        return self.settings.habituation_factor ** count, count

    def _decide_saliency(self, voice: Optional[Voice], now_s: float) -> Tuple[GazeRequest, str]:
        model = self._view_model
        head_now = self._head_yaw_at_view
        map_faces = []
        factors = []
        for candidate in self._view:
            factor, _ = self._habituation(candidate.label, candidate.pose.yaw_rad, False)
            factors.append(factor)
            map_faces.append(MapFace(candidate.x_px, candidate.y_px, candidate.width_px, candidate.height_px,
                                     proximity_weight(candidate.depth_m) * factor))
        columns = None
        voice_factor = 1.0
        if voice is not None and head_now is not None:
            dyaw = voice.yaw_rad - head_now
            if abs(dyaw) < model.hfov_rad / 2.0:
                left, _ = model.angles_to_pixel(dyaw + self.settings.voice_face_tolerance_rad, 0.0)
                right, _ = model.angles_to_pixel(dyaw - self.settings.voice_face_tolerance_rad, 0.0)
                columns = (float(left), float(right))
                voice_factor, _ = self._habituation("", voice.yaw_rad, True)
        salience, owner, band = social_saliency_map((model.height_px, model.width_px), map_faces,
                                                    voice_columns_px=columns, voice_salience=VOICE_WEIGHT * voice_factor)
        win = winner_take_all(salience, owner, band)
        self.choice.scored([c.label for c in self._view], salience, owner, columns is not None, win)
        if win is None:  # cannot happen with faces in view; keep the engagement
            return self._engage_face(self._view[0], now_s, why="saliency: empty map")
        outside = "" if voice is None or columns is not None else ", voice outside the view ignored"
        if outside:
            remembered = self._remembered_speaker(voice, now_s)
            if remembered is not None:
                label, pose, age_s = remembered
                self.target = Target(TargetKind.FACE, label, pose, since_s=now_s, last_seen_s=now_s, seen_fresh=False)
                self._averter.reset_mutual()
                self.winners.append(Win(label, pose.yaw_rad, True))
                self.fixation_until_s = now_s + self.settings.min_fixation_s
                return self._gaze(pose), (
                    f"saliency: voice outside the view from face {label}, seen {age_s:.1f} s ago there: turning to them"
                    f" (yaw {math.degrees(pose.yaw_rad):.1f} deg)")
        if win.owner == VOICE_OWNER:
            return self._engage_voice(voice, now_s, searching=False,
                                      why=f"saliency: voice in view wins (salience {win.salience:.2f})")
        chosen = self._view[win.owner]
        speaker = ", speaking" if win.voice_under else ""
        self.winners.append(Win(chosen.label, chosen.pose.yaw_rad, win.voice_under))
        habituated = f", habituation x{factors[win.owner]:.2f}" if factors[win.owner] < 1.0 else ""
        return self._engage_face(chosen, now_s, why=(
            f"saliency: face {chosen.label or '?'} wins with {win.salience:.2f} of {len(self._view)} face(s){speaker}"
            f"{habituated}{outside}"))

    def _engage_face(self, chosen: Candidate, now_s: float, *, why: str) -> Tuple[GazeRequest, str]:
        same = self.target is not None and self.target.kind is TargetKind.FACE and self._match(self.target) is chosen
        if same:
            # The same person again: keep aiming ahead of them as the following does (a re-decision
            # that aimed at the raw face would pull the head back behind a walker every fixation).
            self.target.pose = self._predict(self.target, chosen, now_s)
            self.target.last_seen_s = now_s
        else:
            self.target = Target(TargetKind.FACE, chosen.label, chosen.pose, since_s=now_s, last_seen_s=now_s,
                                 depth_m=chosen.depth_m, mutual_gaze=chosen.mutual_gaze)
            self._averter.reset_mutual()
        self.target.depth_m = chosen.depth_m
        self.target.distance_m = chosen.distance_m
        self.target.mutual_gaze = chosen.mutual_gaze
        if chosen.mutual_gaze:
            self.target.last_mutual_s = now_s
        self.target.seen_fresh = True
        self.fixation_until_s = now_s + self.settings.min_fixation_s
        return self._gaze(self.target.pose), f"{why} ({describe(chosen)}){'; stays' if same else ''}"

    def _engage_voice(self, voice: Voice, now_s: float, *, searching: bool, why: str) -> Tuple[GazeRequest, str]:
        pitch = self._comfort_pitch(CENTRE_POSE.pitch_rad)
        self.target = Target(TargetKind.VOICE, "", HeadPose(pitch, voice.yaw_rad), since_s=now_s, last_seen_s=voice.stamp_s,
                             searching=searching, back_yaw_rad=mirror_yaw(voice))
        self._averter.reset_mutual()
        if self.settings.strategy is SocialStrategy.SALIENCY and not searching:
            self.winners.append(Win("", voice.yaw_rad, True))
        self.fixation_until_s = now_s + self.settings.min_fixation_s
        return self._gaze(self.target.pose), f"{why}: yaw {math.degrees(voice.yaw_rad):.1f} deg"

    # -- idle, aversion, status ----------------------------------------------------------------
    def _idle(self, now_s: float) -> Tuple[Optional[GazeRequest], str]:
        if self._neutral_sent or self.settings.neutral_pose_timeout_s <= 0.0:
            return None, ""
        if now_s - self._last_stimulus_s < self.settings.neutral_pose_timeout_s:
            return None, ""
        self._neutral_sent = True
        return (GazeRequest(CENTRE_POSE, allow_base=False, duration_s=NEUTRAL_MOVE_S),
                f"no face or voice for {self.settings.neutral_pose_timeout_s:g} s: neutral pose")

    def _aversion(self, gaze: Optional[GazeRequest], now_s: float) -> Tuple[Optional[GazeRequest], str]:
        """Optional culturally-motivated gaze aversion: after long mutual gaze, look briefly away."""
        target = self.target
        face = target is not None and target.kind is TargetKind.FACE
        step = self._averter.step(target.pose if face else None, face and target.mutual_gaze and target.seen_fresh,
                                  now_s)
        if step.action is AversionAction.HOLD:
            return None, ""  # looking away: no retargeting until the aversion ends
        if step.action is AversionAction.LOOK_BACK:
            return self._gaze(target.pose), "aversion over: back to the person"
        if step.action is AversionAction.KEEP:
            return gaze, ""
        # Never let the fixation end during the aversion (it belongs to the same engagement).
        self.fixation_until_s = max(self.fixation_until_s, step.until_s + 0.1)
        away = HeadPose(self._comfort_pitch(step.away.pitch_rad), step.away.yaw_rad)
        settings = self.settings
        return (GazeRequest(away, allow_base=False), f"gaze aversion after {settings.gaze_aversion_after_s:g} s of "
                f"mutual gaze, for {settings.gaze_aversion_duration_s:g} s")

    def _status(self, now_s: float) -> ModeStatus:
        """SUCCESS while the engaged person was seen, with mutual gaze, within ``perceptMaxAge``.

        A face message that misses the person or their mutual gaze for a moment (detectors drop
        frames and flicker at the gaze threshold) does not flip the status: the behaviour controller
        polls it and should not see 2, -1, 2.
        """
        target = self.target
        engaged = (target is not None and target.kind is TargetKind.FACE and target.last_mutual_s is not None
                   and now_s - target.last_mutual_s <= self.settings.percept_max_age_s
                   and now_s - target.last_seen_s <= self.settings.percept_max_age_s and target.distance_m <= self.settings.engagement_radius_m)
        return ModeStatus.SUCCESS if engaged else ModeStatus.DEFAULT

    # -- helpers -------------------------------------------------------------------------------
    def _comfort_pitch(self, pitch_rad: float) -> float:
        low, high = self.settings.comfort_pitch_range_rad
        return min(max(pitch_rad, low), high)

    def _gaze(self, pose: HeadPose) -> GazeRequest:
        return GazeRequest(HeadPose(self._comfort_pitch(pose.pitch_rad), pose.yaw_rad), allow_base=True)
