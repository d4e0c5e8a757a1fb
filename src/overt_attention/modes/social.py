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

The parts: :mod:`.social_engagement` (the engaged target, following, minimum fixation and the
lost-target hold), :mod:`.social_strategy` (the two strategies behind one interface),
:mod:`.social_aversion` (gaze aversion), :mod:`.social_voice` (the back search of case 3),
:mod:`.social_people` (the records, and the people seen recently). This module feeds them each
tick's fresh percepts and decides when a choice is due.

States (:class:`SocialState`): ``idle`` (no target; neutral pose after the timeout), ``face``
(following a person), ``holding`` (the person not seen, held for the lost-target timeout),
``voice`` (toward a voice), ``averted`` (looking away). Status is ``SUCCESS`` while the engaged
person has mutual gaze within ``engagementRadius``.
"""

from __future__ import annotations

import enum
import math
from typing import List, Optional, Tuple

import numpy as np

from ..perception.resolve import Resolved, ResolvedFaces, ResolvedSound
from ..types import Decision, GazeRequest, HeadPose, ModeName, ModeStatus
from .base import CENTRE_POSE, Mode, ModeContext, ModeRequest
from .social_aversion import AversionAction, AversionPhase, GazeAversion
from .social_choice import SocialExplanation
from .social_engagement import Engagement, Step, comfort_pitch, gaze_at
from .social_people import Candidate, PeopleMemory, Target, TargetKind, Voice
from .social_strategy import Pick, View, make_strategy
from .social_voice import VoiceOnsets

#: Duration of the calm return to the neutral pose.
NEUTRAL_MOVE_S = 1.5


class SocialState(str, enum.Enum):
    """Where social mode is (the value is the name used in logs and tests)."""

    IDLE = "idle"
    """No target: stay still; the neutral pose after ``neutralPoseTimeout``."""
    FACE = "face"
    """Following the engaged person."""
    HOLDING = "holding"
    """The engaged person is not in the latest faces: the head waits where they were."""
    VOICE = "voice"
    """Toward a voice; its speaker's face is engaged when one is seen there."""
    AVERTED = "averted"
    """Looking briefly away from the engaged person (gaze aversion)."""


class SocialMode(SocialExplanation, Mode):
    """Faces and voices, the saliency and random strategies, engagement and optional gaze aversion."""
    reads_faces = True
    #: Between face and voice messages only the mode's timeouts (fixation, aversion, the neutral
    #: pose, a lost person) need the clock: a tenth of a second is enough for them.
    quiet_rate_hz = 10.0

    name = ModeName.SOCIAL
    #: Following a person retargets once the target moved 1 deg (the motion layer's default is 2).
    gaze_dead_zone_deg = 1.0

    def __init__(self, context: ModeContext, *, rng: Optional[np.random.Generator] = None) -> None:
        super().__init__(context)
        if rng is not None and not isinstance(rng, np.random.Generator):
            raise TypeError(f"`rng` must be a numpy.random.Generator or None; got {type(rng).__name__}")
        self.settings = context.config.social
        self._people = PeopleMemory()
        self.strategy = make_strategy(self.settings, rng=rng if rng is not None else np.random.default_rng(),
                                      choice=self.choice, people=self._people)
        self.engagement = Engagement(self.settings, on_new_target=lambda: self._averter.reset_mutual())
        self.enter(0.0, ModeRequest(ModeName.SOCIAL))

    # -- lifecycle -----------------------------------------------------------------------------
    def enter(self, now_s: float, request: ModeRequest) -> None:
        self.engagement.reset()
        self.strategy.reset()
        self._people.clear()
        self._averter = GazeAversion(self.settings)
        self.decisions = 0
        self._last_sound_stamp: Optional[float] = None
        self._voice_onsets = VoiceOnsets()
        self._view_model = None  # the face camera model of the latest view (set on the first tick)
        self._head_yaw_at_view: Optional[float] = None
        self._last_stimulus_s = now_s
        self._neutral_sent = False
        self._heading_now_rad: Optional[float] = None
        self.waiting_for = ()

    def exit(self, now_s: float) -> None:
        self.engagement.target = None

    @property
    def target(self) -> Optional[Target]:
        """The engaged person or voice (None: idle)."""
        return self.engagement.target

    @property
    def state(self) -> SocialState:
        """Where the mode is, read from its parts (the engaged target and the aversion's phase)."""
        target = self.engagement.target
        if target is None:
            return SocialState.IDLE
        if self._averter.phase is AversionPhase.AVERTED:
            return SocialState.AVERTED
        if target.kind is TargetKind.VOICE:
            return SocialState.VOICE
        return SocialState.FACE if target.seen_fresh else SocialState.HOLDING

    # -- the tick ------------------------------------------------------------------------------
    def step(self, seen: Resolved, now_s: float) -> Decision:
        if seen.head_now is None:
            self.waiting_for = ("JointState",)
            return Decision(ModeStatus.DEFAULT, reason="social: waiting for the head joint states")
        self.waiting_for = ()
        new_faces, voice, onset = self._sense(seen, now_s)
        engagement = self.engagement
        gaze: Optional[GazeRequest] = None
        reason = ""
        if engagement.target is not None:
            motion = self.context.motion
            gaze, reason = engagement.follow(new_faces, voice, now_s, onsets=self._voice_onsets,
                                             motion_active=motion is not None and motion.active(now_s))
        if self._decision_due(new_faces, voice, onset, now_s):
            chosen = self._decide(voice, now_s)
            if chosen is not None:
                gaze, reason = chosen
        if engagement.target is None and gaze is None:
            gaze, reason = self._idle(now_s)
        gaze, aversion_reason = self._aversion(gaze, now_s)
        status = self._status(now_s)
        reason = "; ".join(part for part in (reason, aversion_reason) if part)
        if status is ModeStatus.SUCCESS and reason:
            reason += "; engaged visitor (mutual gaze)"
        return Decision(status, gaze=gaze, reason=f"social: {reason}" if reason else "")

    # -- inputs --------------------------------------------------------------------------------
    def _sense(self, seen: Resolved, now_s: float) -> Tuple[bool, Optional[Voice], bool]:
        """This tick's fresh percepts into the parts: whether a new face message came, the voice, an onset."""
        self._heading_now_rad = seen.heading_now_rad  # the latest pose carried on to now_s
        engagement = self.engagement
        engagement.heading_rad = 0.0 if seen.heading_now_rad is None else seen.heading_now_rad
        if self._view_model is None:
            self._view_model = seen.face_model
        faces = self._fresh_faces(seen.faces, now_s)
        new_faces = faces is not None and faces.stamp_s != engagement.face_stamp_s
        if faces is None:
            engagement.view = []
        elif new_faces:
            engagement.face_stamp_s = faces.stamp_s
            engagement.view = self._candidates(faces, seen, now_s)
        voice, onset = self._fresh_voice(seen, now_s)
        if voice is not None and onset:
            self._voice_onsets.add(voice.stamp_s, voice.yaw_rad + engagement.heading_rad)
        if engagement.view or voice is not None:
            self._last_stimulus_s = now_s
            self._neutral_sent = False
        return new_faces, voice, onset

    def _fresh_faces(self, frame: Optional[ResolvedFaces], now_s: float) -> Optional[ResolvedFaces]:
        if frame is None or not frame.faces or now_s - frame.stamp_s > self.settings.percept_max_age_s:
            return None
        return frame

    def _fresh_voice(self, seen: Resolved, now_s: float) -> Tuple[Optional[Voice], bool]:
        """The latest voice if fresh, and whether it starts speech (after a silence longer than the age)."""
        heard = seen.sound
        max_age_s = self.settings.percept_max_age_s
        if heard is None or not math.isfinite(heard.sound.azimuth_rad) or now_s - heard.stamp_s > max_age_s:
            return None, False
        onset = False
        if heard.stamp_s != self._last_sound_stamp:
            onset = self._last_sound_stamp is None or heard.stamp_s - self._last_sound_stamp > max_age_s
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
                self._people.saw(face.label, pose, self.engagement.heading_rad, now_s)
        self._people.forget(now_s)
        return out

    # -- choosing ------------------------------------------------------------------------------
    def _decision_due(self, new_faces: bool, voice: Optional[Voice], onset: bool, now_s: float) -> bool:
        engagement = self.engagement
        target = engagement.target
        if target is None:
            return bool(engagement.view) or voice is not None
        if target.kind is TargetKind.VOICE and target.searching:
            return bool(engagement.view)  # faces found toward the voice: engage; none: following ends the search
        if onset and self.strategy.voice_onset_interrupts:
            return True  # a voice onset ends the minimum fixation (and the hold of a lost person)
        if target.kind is TargetKind.FACE and not target.seen_fresh:
            return False  # a lost person is held for the grace period before the next choice
        return now_s >= engagement.fixation_until_s and (new_faces or (voice is not None and not engagement.view))

    def _decide(self, voice: Optional[Voice], now_s: float) -> Optional[Step]:
        engagement = self.engagement
        if not engagement.view:
            if voice is None:
                return None
            return engagement.engage_voice(voice, now_s, searching=True, why="voice only (no face in view)")
        self.decisions += 1
        view = View(engagement.view, self._view_model, self._head_yaw_at_view, engagement.heading_rad)
        return self._carry_out(self.strategy.choose(view, voice, self.decisions, now_s), now_s)

    def _carry_out(self, pick: Pick, now_s: float) -> Step:
        """The engagement the strategy's pick asks for."""
        if pick.voice is not None:
            return self.engagement.engage_voice(pick.voice, now_s, searching=False, why=pick.why)
        if pick.remembered is not None:
            label, pose = pick.remembered
            return self.engagement.engage_remembered(label, pose, now_s, why=pick.why)
        assert pick.face is not None
        return self.engagement.engage_face(pick.face, now_s, why=pick.why)

    # -- idle, aversion, status ----------------------------------------------------------------
    def _idle(self, now_s: float) -> Step:
        timeout_s = self.settings.neutral_pose_timeout_s
        if self._neutral_sent or timeout_s <= 0.0 or now_s - self._last_stimulus_s < timeout_s:
            return None, ""
        self._neutral_sent = True
        return (GazeRequest(CENTRE_POSE, allow_base=False, duration_s=NEUTRAL_MOVE_S),
                f"no face or voice for {timeout_s:g} s: neutral pose")

    def _aversion(self, gaze: Optional[GazeRequest], now_s: float) -> Step:
        """Optional culturally-motivated gaze aversion: after long mutual gaze, look briefly away."""
        target = self.engagement.target
        face = target is not None and target.kind is TargetKind.FACE
        step = self._averter.step(target.pose if face else None, face and target.mutual_gaze and target.seen_fresh,
                                  now_s)
        if step.action is AversionAction.HOLD:
            return None, ""  # looking away: no retargeting until the aversion ends
        if step.action is AversionAction.LOOK_BACK:
            return gaze_at(self.settings, target.pose), "aversion over: back to the person"
        if step.action is AversionAction.KEEP:
            return gaze, ""
        # Never let the fixation end during the aversion (it belongs to the same engagement).
        self.engagement.fixation_until_s = max(self.engagement.fixation_until_s, step.until_s + 0.1)
        away = HeadPose(comfort_pitch(self.settings, step.away.pitch_rad), step.away.yaw_rad)
        settings = self.settings
        return (GazeRequest(away, allow_base=False), f"gaze aversion after {settings.gaze_aversion_after_s:g} s of "
                f"mutual gaze, for {settings.gaze_aversion_duration_s:g} s")

    def _status(self, now_s: float) -> ModeStatus:
        """SUCCESS while the engaged person was seen, with mutual gaze, within ``perceptMaxAge``.

        A face message that misses the person or their mutual gaze for a moment (detectors drop
        frames and flicker at the gaze threshold) does not flip the status: the behaviour controller
        polls it and should not see 2, -1, 2.
        """
        target = self.engagement.target
        max_age_s = self.settings.percept_max_age_s
        engaged = (target is not None and target.kind is TargetKind.FACE and target.last_mutual_s is not None
                   and now_s - target.last_mutual_s <= max_age_s
                   and now_s - target.last_seen_s <= max_age_s and target.distance_m <= self.settings.engagement_radius_m)
        return ModeStatus.SUCCESS if engaged else ModeStatus.DEFAULT
