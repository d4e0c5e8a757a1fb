"""Social mode, tick by tick with a fake clock: cases, strategies, engagement, status (no ROS).

The head rests at (pitch -0.2, yaw 0) throughout, so each face's gaze target is fixed and the
expected winner of every decision can be written down. Face messages come every 0.1 s (10 Hz),
control ticks every 0.02 s.
"""

import math

import numpy as np
import pytest

from overt_attention.settings.config import DEFAULT_CONFIG_PATH, load_config
from overt_attention.control.controller import AttentionController
from overt_attention.perception.geometry import CAMERAS, camera_pose_in_base
from overt_attention.modes.base import CENTRE_POSE, ModeRequest
from overt_attention.modes.disabled import DisabledMode
from overt_attention.modes.social import SocialMode, SocialState
from overt_attention.modes.social_strategy import RandomStrategy, SaliencyStrategy
from overt_attention.modes.social_engagement import TRACK_LEAD_S, TRACK_MAX_RATE_CHANGE_RAD_S2, TRACK_VELOCITY_GAIN
from overt_attention.attention.social_saliency import proximity_weight
from overt_attention.types import Face, FaceFrame, HeadPose, JointStateSample, ModeName, ModeStatus, Percepts, SoundDirection

SPEC = CAMERAS["FrontCamera"]
WIDTH, HEIGHT = SPEC.nominal_width_px, SPEC.nominal_height_px
FX = (WIDTH / 2) / math.tan(math.radians(SPEC.hfov_deg) / 2)
TICK_S = 0.02
FACE_PERIOD_TICKS = 5  # 10 Hz


def x_for_yaw(yaw_deg: float) -> float:
    """Pixel column of a far point at ``yaw_deg`` (positive left) seen with the head at yaw 0."""
    return WIDTH / 2 - FX * math.tan(math.radians(yaw_deg))


class Driver:
    """A social mode with a scripted world: set ``faces``/``sound`` and tick."""

    def __init__(self, seed: int = 0, **overrides):
        self.config = load_config(DEFAULT_CONFIG_PATH, {k: str(v) for k, v in overrides.items()})
        controller = AttentionController(self.config, mode_table={ModeName.DISABLED: DisabledMode})
        self.context, self.resolver = controller.context, controller.resolver
        self.mode = SocialMode(self.context, rng=np.random.default_rng(seed))
        self.mode.enter(0.0, ModeRequest(ModeName.SOCIAL))
        self.faces = ()
        self.sound_az_deg = None
        self.sound_stamp_s = None
        self.frame = None
        self.k = 0
        self.head_yaw_rad = CENTRE_POSE.yaw_rad

    @property
    def now_s(self) -> float:
        return self.k * TICK_S

    def tick(self, *, face_message: bool = None):
        """One control tick; a face message (stamped now) every FACE_PERIOD_TICKS unless told."""
        self.k += 1
        now = self.now_s
        if face_message is None:
            face_message = self.k % FACE_PERIOD_TICKS == 0
        if face_message and self.faces:
            self.frame = FaceFrame(now, tuple(self.faces))
        sound = None
        if self.sound_az_deg is not None:
            sound = SoundDirection(self.sound_stamp_s if self.sound_stamp_s is not None else now,
                                   math.radians(self.sound_az_deg))
        joints = JointStateSample(now, CENTRE_POSE.pitch_rad, self.head_yaw_rad)
        self.resolver.history.add_joints(joints)
        self.percepts = Percepts(joints=joints, faces=self.frame, sound=sound)
        return self.mode.step(self.resolver.resolve(self.percepts, now), now)

    def run(self, seconds: float):
        return [self.tick() for _ in range(int(round(seconds / TICK_S)))]

    def expected_gaze(self, face: Face) -> HeadPose:
        """The gaze the mode should use for ``face``, worked out here without ``resolve``."""
        head = HeadPose(CENTRE_POSE.pitch_rad, self.head_yaw_rad)
        pose = expected_gaze(face, head)
        return HeadPose(pose.pitch_rad - self.config.pitch_offset_rad, pose.yaw_rad - self.config.yaw_offset_rad)

    @property
    def engaged(self):
        target = self.mode.target
        return None if target is None else (target.kind, target.label)


def _camera_frame_point(point_base_m: np.ndarray, head: HeadPose) -> np.ndarray:
    position, rotation = camera_pose_in_base(head, SPEC)
    return rotation.T @ (point_base_m - position)


def expected_gaze(face: Face, head: HeadPose) -> HeadPose:
    """Head angles that put the face on the optical axis, from first principles.

    The face's point is rebuilt from its pixel with a pinhole of the camera's field of view and its
    depth along the optical axis (camera frame: x forward, y left, z up), placed in the base frame
    by the forward kinematics, and the head angles that centre it are found by Newton's method on
    the forward kinematics alone (``resolve`` inverts the projection in closed form instead).
    """
    fy = (HEIGHT / 2) / math.tan(math.radians(SPEC.vfov_deg) / 2)
    d = face.depth_m
    in_camera = np.array([d, -(face.x_px - WIDTH / 2) / FX * d, -(face.y_px - HEIGHT / 2) / fy * d])
    position, rotation = camera_pose_in_base(head, SPEC)
    point = position + rotation @ in_camera

    def residual(q: np.ndarray) -> np.ndarray:
        p = _camera_frame_point(point, HeadPose(float(q[0]), float(q[1])))
        return np.array([-p[2] / p[0], p[1] / p[0]])  # both zero on the axis

    q = np.array([head.pitch_rad, head.yaw_rad])
    for _ in range(50):
        r = residual(q)
        if np.max(np.abs(r)) < 1e-13:
            break
        step = 1e-7
        jacobian = np.column_stack([(residual(q + step * e) - r) / step for e in np.eye(2)])
        q = q - np.linalg.solve(jacobian, r)
    assert np.max(np.abs(residual(q))) < 1e-11
    return HeadPose(float(q[0]), float(q[1]))


def test_the_expected_gaze_centres_a_known_point():
    # A face on the optical axis is already centred; one 20 deg left of the camera needs about 20 deg.
    head = HeadPose(CENTRE_POSE.pitch_rad, 0.0)
    pose = expected_gaze(Face("a", x_for_yaw(0.0), HEIGHT / 2, 2.0), head)
    assert pose.yaw_rad == pytest.approx(0.0, abs=1e-12)
    assert pose.pitch_rad == pytest.approx(head.pitch_rad, abs=1e-9)  # already on the axis
    left = expected_gaze(Face("b", x_for_yaw(20.0), HEIGHT / 2, 2.0), head)
    assert math.radians(19.0) < left.yaw_rad < math.radians(21.0)  # near 20 deg; the camera sits ahead of the axis


def face(label, yaw_deg, depth_m, *, mutual=False, width_px=0.0, y_px=HEIGHT / 2):
    return Face(label, x_for_yaw(yaw_deg), y_px, depth_m, width_px, width_px, mutual)


# -- saliency: faces -------------------------------------------------------------------------------

def test_nearer_face_beats_farther():
    d = Driver()
    d.faces = (face("far", 10.0, 2.5), face("near", -12.0, 1.2))
    decisions = d.run(0.1)
    # Expect: nothing until the first face message (tick 5), then the nearer face.
    assert all(dec.gaze is None for dec in decisions[:4])
    assert d.engaged == ("face", "near")
    gaze = decisions[4].gaze
    assert gaze.pose.yaw_rad == pytest.approx(d.expected_gaze(d.faces[1]).yaw_rad, abs=1e-9)
    assert gaze.pose.yaw_rad == pytest.approx(math.radians(-12.0), abs=math.radians(0.5))
    assert "face near wins with 0.83" in decisions[4].reason  # 1 / 1.2


def test_faces_within_one_metre_tie_to_the_higher_one():
    d = Driver()
    d.faces = (face("low", 5.0, 0.8, y_px=300), face("high", -5.0, 0.6, y_px=200))
    d.run(0.1)
    assert d.engaged == ("face", "high")  # both weigh 1.0; first maximum in row-major order


def test_unknown_depth_is_estimated_from_the_box_not_taken_as_closest():
    # Box 30 px wide at fx = 598 px -> 3.19 m; the measured face at 2.0 m wins.
    d = Driver()
    d.faces = (face("unknown_small", 0.0, 0.0, width_px=30.0), face("measured", 15.0, 2.0, width_px=48.0))
    decisions = d.run(0.1)
    assert d.engaged == ("face", "measured")
    # Box 120 px -> 0.80 m: now the unknown-depth face is the nearest and wins.
    d = Driver()
    d.faces = (face("unknown_big", 0.0, 0.0, width_px=120.0), face("measured", 15.0, 2.0, width_px=48.0))
    decisions = d.run(0.1)
    assert d.engaged == ("face", "unknown_big")
    assert "from box size" in decisions[4].reason
    assert d.mode.target.depth_m == pytest.approx(FX * 0.16 / 120.0)


def test_stale_faces_are_ignored():
    d = Driver(perceptMaxAge=0.5)
    d.frame = FaceFrame(-0.6, (face("old", 0.0, 1.0),))  # already 0.62 s old at the first tick
    decisions = d.run(1.0)
    assert all(dec.gaze is None for dec in decisions)
    assert d.engaged is None


def test_stale_voice_is_ignored():
    d = Driver(perceptMaxAge=0.5)
    d.sound_az_deg, d.sound_stamp_s = 30.0, -0.6
    decisions = d.run(1.0)
    assert all(dec.gaze is None for dec in decisions) and d.engaged is None


# -- saliency: voices ------------------------------------------------------------------------------

def test_voice_inside_the_view_beats_faces():
    d = Driver()
    d.faces = (face("a", 20.0, 1.0), face("b", -20.0, 1.0))
    d.sound_az_deg = 0.0  # straight ahead, between the faces, inside the 56.3 deg view
    decisions = d.run(0.1)
    assert d.engaged == ("voice", "")
    gaze = decisions[4].gaze
    assert gaze.pose.yaw_rad == pytest.approx(0.0, abs=1e-12)
    assert gaze.pose.pitch_rad == pytest.approx(CENTRE_POSE.pitch_rad)
    assert "voice in view wins (salience 2.00)" in decisions[4].reason


def test_a_voice_that_won_hands_over_to_the_face_found_toward_it():
    # The voice's band (8 deg) misses the speaker's face at 12 deg (a noisy sound direction), so
    # the voice wins; the next face message finds the face within twice the band: the speaker,
    # engaged at once, long before the minimum fixation (1.5 s) is over.
    d = Driver()
    d.faces = (face("speaker", 12.0, 1.5), face("other", -30.0 + 2.0, 1.5))
    d.sound_az_deg = 0.0
    decisions = d.run(0.1)
    assert "voice in view wins" in decisions[4].reason and d.engaged == ("voice", "")
    decisions = d.run(0.1)
    assert d.engaged == ("face", "speaker")
    handover = decisions[4]
    assert "the speaker's face found toward the voice" in handover.reason
    assert handover.gaze.pose.yaw_rad == pytest.approx(d.expected_gaze(d.faces[0]).yaw_rad, abs=1e-9)


def test_a_voice_that_won_keeps_the_gaze_when_no_face_is_toward_it():
    d = Driver(minFixationTime=1.0)
    d.faces = (face("a", 20.0, 1.0), face("b", -20.0, 1.0))  # 20 deg: beyond twice the band
    d.sound_az_deg = 0.0
    d.run(0.1)
    d.run(0.8)
    assert d.engaged == ("voice", "")


def test_speaker_face_wins_even_when_farther():
    d = Driver()
    d.faces = (face("speaker", 12.0, 3.0), face("near", -12.0, 1.0))
    d.sound_az_deg = 10.0  # 2 deg from the speaker's face: the voice band covers it
    decisions = d.run(0.1)
    assert d.engaged == ("face", "speaker")
    assert "wins with 2.33" in decisions[4].reason and "speaking" in decisions[4].reason  # 1/3 + 2


def test_voice_outside_the_view_is_ignored_while_a_face_is_in_view():
    d = Driver()
    d.faces = (face("a", 5.0, 2.0),)
    d.sound_az_deg = 45.0  # outside +-28.15 deg
    decisions = d.run(0.1)
    assert d.engaged == ("face", "a")
    assert "voice outside the view ignored" in decisions[4].reason


def test_voice_outside_the_view_is_followed_when_no_face_is_in_view():
    d = Driver()
    d.sound_az_deg = 45.0
    decision = d.tick()
    # Expect: at once a gaze toward the voice, base turns allowed (the motion layer decides).
    assert d.engaged == ("voice", "")
    assert decision.gaze.pose.yaw_rad == pytest.approx(math.radians(45.0))
    assert decision.gaze.allow_base
    assert "voice only" in decision.reason


def test_a_single_voice_burst_with_no_face_turns_the_head_and_it_stays():
    for overrides in ({}, {"voiceBackSearch": "true"}):  # the default is off; on, one burst is not enough
        d = Driver(minFixationTime=1.0, **overrides)
        d.sound_az_deg = 45.0
        first = d.tick()
        d.sound_az_deg = None  # heard once
        decisions = [d.tick() for _ in range(240)]  # 4.8 s (the neutral pose comes after neutralPoseTimeout, 5 s)
        assert first.gaze.pose.yaw_rad == pytest.approx(math.radians(45.0)), overrides
        assert [dec for dec in decisions if dec.gaze is not None] == [], overrides
        assert not any("looking behind" in dec.reason for dec in decisions), overrides


def test_a_persisting_voice_with_no_face_is_looked_for_behind_at_gaze_speed_when_asked():
    d = Driver(minFixationTime=1.0, voiceBackSearch="true", comfortPitchRange="-10 5")
    d.sound_az_deg = 45.0
    decisions = []
    for _ in range(61):  # the voice goes on, a direction message every 0.1 s
        d.sound_stamp_s = math.floor(d.now_s / 0.1 + 1e-9) * 0.1
        decisions.append(d.tick())
    turns = [(i, dec) for i, dec in enumerate(decisions) if dec.gaze is not None and "behind" in dec.reason]
    assert len(turns) == 1
    index, dec = turns[0]
    # Expect: after minFixationTime (1.0 s = 50 ticks after the first) the back hypothesis, 135 deg,
    # moved over at least 90 deg / 60 deg/s = 1.5 s, inside the comfort pitch range.
    assert index + 1 >= 50
    assert dec.gaze.pose.yaw_rad == pytest.approx(math.radians(135.0))
    assert dec.gaze.duration_s == pytest.approx(math.radians(90.0) / math.radians(60.0))
    assert math.radians(-10.0) <= dec.gaze.pose.pitch_rad <= math.radians(5.0)


def test_two_bursts_from_one_direction_persist():
    d = Driver(minFixationTime=1.0, voiceBackSearch="true")
    d.sound_az_deg = 45.0
    d.tick()
    d.sound_az_deg = None
    [d.tick() for _ in range(40)]     # 0.8 s of silence: a second burst follows
    d.sound_az_deg = 47.0
    d.tick()
    d.sound_az_deg = None
    decisions = [d.tick() for _ in range(100)]
    assert any("looking behind" in dec.reason for dec in decisions)


def test_voice_search_ends_on_the_face_found():
    d = Driver()
    d.sound_az_deg = 45.0
    d.tick()
    d.faces = (face("found", 3.0, 1.5),)
    d.run(0.1)
    assert d.engaged == ("face", "found")


# -- habituation --------------------------------------------------------------------------------

@pytest.mark.parametrize("factor, decisions_window", [(0.7, 3), (0.8, 3), (0.9, 5)])
def test_habituation_moves_attention_to_the_second_face(factor, decisions_window):
    d = Driver(habituationFactor=factor, habituationDecisions=decisions_window, minFixationTime=1.0)
    d.faces = (face("first", 10.0, 1.0), face("second", -10.0, 1.5))
    w1, w2 = proximity_weight(1.0), proximity_weight(1.5)
    wins_needed = next(k for k in range(1, 50) if w1 * factor**k < w2)  # 0.7: 2, 0.8: 2, 0.9: 4
    assert wins_needed < decisions_window  # the configured window is long enough to see it
    history = []
    for _ in range(int(round((wins_needed + 1) * 1.0 / TICK_S)) + 10):
        d.tick()
        if d.engaged is not None:
            history.append((d.mode.decisions, d.engaged[1]))
    first_second = next(n for n, label in history if label == "second")
    assert first_second == wins_needed + 1
    assert all(label == "first" for n, label in history if n <= wins_needed)


def test_no_habituation_keeps_the_nearest_face():
    d = Driver(habituationDecisions=0, minFixationTime=0.5)
    d.faces = (face("first", 10.0, 1.0), face("second", -10.0, 1.5))
    d.run(5.0)
    assert d.mode.decisions >= 9 and d.engaged == ("face", "first")


# -- random strategy ----------------------------------------------------------------------------

def test_random_never_repeats_and_glances_at_the_voice_every_20th_decision():
    d = Driver(seed=3, socialAttentionMode="random", minFixationTime=0.0)
    d.faces = (face("a", 15.0, 2.0), face("b", 0.0, 2.0), face("c", -15.0, 2.0))
    d.sound_az_deg = 40.0  # outside the view: random glances anyway
    chosen = []
    while d.mode.decisions < 100:
        before = d.mode.decisions
        decision = d.tick()
        if d.mode.decisions != before:
            chosen.append((d.mode.decisions, d.engaged, decision))
    voice = [n for n, engaged, _ in chosen if engaged == ("voice", "")]
    assert voice == [20, 40, 60, 80, 100]
    faces = [engaged[1] for n, engaged, _ in chosen if engaged[0] == "face"]
    assert all(a != b for a, b in zip(faces, faces[1:]))
    counts = {label: faces.count(label) for label in "abc"}
    assert min(counts.values()) >= 20  # 95 face decisions over three faces
    glance = next(dec for n, engaged, dec in chosen if n == 20)
    assert glance.gaze.pose.yaw_rad == pytest.approx(math.radians(40.0))


def test_random_is_reproducible_with_a_seed():
    def labels(seed):
        d = Driver(seed=seed, socialAttentionMode="random", minFixationTime=0.0)
        d.faces = (face("a", 15.0, 2.0), face("b", 0.0, 2.0), face("c", -15.0, 2.0))
        out = []
        for _ in range(100):
            d.tick()
            out.append(d.engaged[1] if d.engaged else None)
        return out

    assert labels(7) == labels(7)
    assert labels(7) != labels(8)


def test_random_with_one_face_keeps_it():
    d = Driver(seed=1, socialAttentionMode="random", minFixationTime=0.0)
    d.faces = (face("only", 5.0, 2.0),)
    d.run(2.0)
    assert d.mode.decisions == 20 and d.engaged == ("face", "only")


# -- engagement ---------------------------------------------------------------------------------

def test_no_face_switch_faster_than_min_fixation():
    d = Driver(minFixationTime=1.5)
    a, b = face("a", 10.0, 1.0), face("b", -10.0, 1.4)
    d.faces = (a, b)
    d.run(0.1)
    assert d.engaged == ("face", "a")
    d.faces = (face("a", 10.0, 3.0), b)  # a steps back: b is now far more salient
    switch_s = None
    for _ in range(150):
        d.tick()
        if switch_s is None and d.engaged == ("face", "b"):
            switch_s = d.now_s
    # Expect: engaged at t = 0.1 s, the switch at the first face message at or after 1.6 s.
    assert switch_s == pytest.approx(1.6, abs=1e-9)


def test_engaged_person_is_followed_by_label_at_every_face_message():
    d = Driver(minFixationTime=10.0)
    d.faces = (face("p", 0.0, 1.5), face("q", -20.0, 3.0))
    d.run(0.1)
    yaws = []
    for step in range(1, 11):
        d.faces = (face("q", -20.0, 3.0), face("p", step * 1.0, 1.5))  # p walks left 1 deg per message
        for _ in range(FACE_PERIOD_TICKS):
            decision = d.tick()
            if decision.gaze is not None:
                yaws.append(math.degrees(decision.gaze.pose.yaw_rad))
    assert len(yaws) == 10  # one retarget per face message
    # Expect: the first aim at the person; then ahead of them by the smoothed rate (10 deg/s,
    # estimate gain 0.5 per message) times the lead (0.25 s; the messages are 0 s old).
    assert yaws[0] == pytest.approx(1.0, abs=0.3)
    rate = 0.0
    for i in range(1, 10):
        rate += TRACK_VELOCITY_GAIN * (10.0 - rate)
        assert yaws[i] == pytest.approx(i + 1 + rate * TRACK_LEAD_S, abs=0.3)
    assert d.engaged == ("face", "p")


def walk(d, person_yaw_deg, messages, *, step_deg=1.0):
    """``messages`` face messages of a person walking ``step_deg`` per message; the gaze requests sent."""
    sent = []
    for _ in range(messages):
        person_yaw_deg += step_deg
        d.faces = (face("p", person_yaw_deg, 1.5),)
        for _ in range(FACE_PERIOD_TICKS):
            decision = d.tick()
            if decision.gaze is not None:
                sent.append((person_yaw_deg, math.degrees(decision.gaze.pose.yaw_rad), decision.reason))
    return person_yaw_deg, sent


def test_a_jump_of_the_face_changes_the_rate_estimate_at_most_by_the_limit():
    # A face box jumps when a person turns their head (profile to frontal): one message 3 deg
    # ahead of the walk must not read as a burst of 40 deg/s.
    d = Driver(minFixationTime=10.0)
    d.faces = (face("p", 0.0, 1.5),)
    d.run(0.1)
    yaw, sent = walk(d, 0.0, 12)
    rate = 0.0
    for _ in range(12):
        rate += TRACK_VELOCITY_GAIN * (10.0 - rate)
    assert sent[-1][1] == pytest.approx(yaw + rate * TRACK_LEAD_S, abs=0.3)
    yaw, sent = walk(d, yaw, 1, step_deg=4.0)  # 1 deg of walking and a 3 deg jump
    most_deg_s = math.degrees(TRACK_MAX_RATE_CHANGE_RAD_S2) * FACE_PERIOD_TICKS * TICK_S  # 9 deg/s
    assert TRACK_VELOCITY_GAIN * (40.0 - rate) > most_deg_s  # the limit is what bounds this one
    assert sent[-1][1] == pytest.approx(yaw + (rate + most_deg_s) * TRACK_LEAD_S, abs=0.3)


def test_a_new_decision_for_the_same_walker_keeps_aiming_ahead():
    # When the fixation time is over and the same person wins again, the aim stays ahead of them
    # (aiming at the face itself would pull the head back behind a walker at every re-decision).
    d = Driver(minFixationTime=0.5)
    d.faces = (face("p", 0.0, 1.5),)
    d.run(0.1)
    _, sent = walk(d, 0.0, 20)
    stays = [(yaw, aim) for yaw, aim, reason in sent if "; stays" in reason]
    assert len(stays) >= 2  # re-decided at least every 0.5 s over 2 s
    for yaw, aim in stays:
        assert aim - yaw == pytest.approx(10.0 * TRACK_LEAD_S, abs=0.4)  # 10 deg/s times the lead
    assert d.engaged == ("face", "p")


def test_follows_by_nearest_angle_when_the_label_changes():
    d = Driver(minFixationTime=10.0)
    d.faces = (face("7", 0.0, 1.5), face("8", -25.0, 1.5))
    d.run(0.1)
    d.faces = (face("8", -25.0, 1.5), face("12", 2.0, 1.5))  # the tracker renamed the person
    d.run(0.1)
    assert d.engaged == ("face", "12")


def test_lost_person_is_held_for_the_grace_period():
    d = Driver(lostTargetTimeout=1.5, minFixationTime=0.5)
    d.faces = (face("a", 10.0, 1.0), face("b", -10.0, 2.0))
    d.run(0.1)
    assert d.engaged == ("face", "a")
    d.faces = (face("b", -10.0, 2.0),)  # a leaves the view at 0.1 s
    held = []
    for _ in range(100):
        decision = d.tick()
        held.append((round(d.now_s, 2), d.engaged[1], decision.gaze is not None))
    # Expect: a is held (no new gaze) until 1.5 s after it was last seen (0.1 s), then b at the
    # first tick past 1.6 s, from the latest (fresh) face message.
    assert all(label == "a" and not gaze for t, label, gaze in held if t <= 1.6)
    switch = next(t for t, label, _ in held if label == "b")
    assert switch == pytest.approx(1.62, abs=1e-9)


def test_lost_person_coming_back_within_the_grace_period_is_kept():
    d = Driver(lostTargetTimeout=1.5, minFixationTime=0.5)
    d.faces = (face("a", 10.0, 1.0), face("b", -10.0, 2.0))
    d.run(0.1)
    d.faces = (face("b", -10.0, 2.0),)
    d.run(1.0)
    d.faces = (face("a", 12.0, 1.0), face("b", -10.0, 2.0))
    d.run(0.2)
    assert d.engaged == ("face", "a")


# -- cases 4, status, pitch, offsets, aversion -----------------------------------------------------

def test_nothing_keeps_still_then_returns_to_neutral():
    d = Driver(neutralPoseTimeout=2.0)
    decisions = d.run(3.0)
    moves = [(i, dec) for i, dec in enumerate(decisions) if dec.gaze is not None]
    assert len(moves) == 1
    index, dec = moves[0]
    assert (index + 1) * TICK_S == pytest.approx(2.0)
    assert dec.gaze.pose == CENTRE_POSE and not dec.gaze.allow_base


@pytest.mark.parametrize("depth_m, mutual, expected", [
    (1.5, True, ModeStatus.SUCCESS),
    (2.5, True, ModeStatus.DEFAULT),   # beyond engagementRadius 2 m
    (1.5, False, ModeStatus.DEFAULT),
])
def test_status_reports_an_engaged_visitor(depth_m, mutual, expected):
    d = Driver()
    assert d.tick().status is ModeStatus.DEFAULT  # nothing yet
    d.faces = (face("v", 0.0, depth_m, mutual=mutual),)
    decisions = d.run(0.2)
    assert decisions[-1].status is expected


def test_status_needs_the_engaged_person_to_look():
    d = Driver(minFixationTime=10.0)
    d.faces = (face("engaged", 0.0, 1.0, mutual=False), face("other", 20.0, 1.5, mutual=True))
    decisions = d.run(0.2)
    assert d.engaged == ("face", "engaged") and decisions[-1].status is ModeStatus.DEFAULT
    d.faces = (face("engaged", 0.0, 1.0, mutual=True), face("other", 20.0, 1.5, mutual=False))
    assert d.run(0.1)[-1].status is ModeStatus.SUCCESS
    d.faces = ()
    d.frame = None  # the person is gone: a dropped message or two keep the status (no 2/-1 flicker) ...
    assert d.run(0.1)[-1].status is ModeStatus.SUCCESS
    assert d.run(0.5)[-1].status is ModeStatus.DEFAULT  # ... until perceptMaxAge (0.5 s) has passed


def test_pitch_is_not_capped_at_the_originals_minus_0_2():
    d = Driver()
    d.faces = (face("low", 0.0, 1.5, y_px=300.0),)  # a bit below the image centre
    decisions = d.run(0.1)
    pitch = decisions[4].gaze.pose.pitch_rad
    assert pitch == pytest.approx(d.expected_gaze(d.faces[0]).pitch_rad, abs=1e-9)
    assert pitch > -0.2  # the original clamped every pitch to <= -0.2 (D30)


def test_pitch_stays_in_the_comfort_range():
    d = Driver(comfortPitchRange="-10 5")
    d.faces = (face("floor", 0.0, 1.0, y_px=470.0),)
    decisions = d.run(0.1)
    assert decisions[4].gaze.pose.pitch_rad == pytest.approx(math.radians(5.0))


def test_calibration_offsets_shift_the_target():
    plain, offset = Driver(), Driver(xOffsetToHeadYaw=5, yOffsetToHeadPitch=-3)
    for d in (plain, offset):
        d.faces = (face("a", 8.0, 1.5),)
    yaw0, yaw1 = (d.run(0.1)[4].gaze.pose for d in (plain, offset))
    assert yaw1.yaw_rad - yaw0.yaw_rad == pytest.approx(math.radians(-5.0), abs=1e-9)
    assert yaw1.pitch_rad - yaw0.pitch_rad == pytest.approx(math.radians(3.0), abs=1e-9)


def test_gaze_aversion_looks_away_and_back():
    d = Driver(gazeAversion="true", gazeAversionAfter=2.0, gazeAversionDuration=0.5, gazeAversionAngle=8,
               minFixationTime=1.0)
    d.faces = (face("v", 0.0, 1.5, mutual=True),)
    events = []
    for _ in range(int(3.0 / TICK_S)):
        decision = d.tick()
        if decision.gaze is not None:
            events.append((round(d.now_s, 2), math.degrees(decision.gaze.pose.yaw_rad), decision.reason))
    away = [e for e in events if "aversion after" in e[2]]
    back = [e for e in events if "aversion over" in e[2]]
    assert len(away) == 1 and len(back) == 1
    assert away[0][0] == pytest.approx(0.1 + 2.0)  # mutual gaze from the first message at 0.1 s
    assert abs(away[0][1]) == pytest.approx(8.0, abs=0.3)
    assert back[0][0] == pytest.approx(away[0][0] + 0.5)
    assert back[0][1] == pytest.approx(0.0, abs=0.3)
    assert not any(away[0][0] < t < back[0][0] for t, _, _ in events)  # no retargeting while away


def test_gaze_aversion_is_off_by_default():
    d = Driver()
    d.faces = (face("v", 0.0, 1.5, mutual=True),)
    reasons = [dec.reason for dec in d.run(8.0)]
    assert not any("aversion" in r for r in reasons)


def test_every_decision_explains_itself():
    d = Driver()
    d.faces = (face("f003", 0.0, 1.5, mutual=True),)
    decision = d.run(0.1)[4]
    assert decision.reason.startswith("social: saliency: face f003 wins with 0.67")
    assert "mutual gaze" in decision.reason


def test_waits_for_the_head_joint_states():
    d = Driver()
    decision = d.mode.step(d.resolver.resolve(Percepts(faces=FaceFrame(0.0, (face("a", 0, 1.0),))), 0.0), 0.0)
    assert decision.gaze is None and d.mode.waiting_for == ("JointState",)


def test_bad_rng_is_refused():
    d = Driver()
    with pytest.raises(TypeError, match="`rng` must be a numpy.random.Generator"):
        SocialMode(d.context, rng=42)


def test_voice_outside_the_view_from_a_person_seen_before_turns_to_them():
    d = Driver(minFixationTime=1.0)
    d.faces = (face("left", 20.0, 1.0), face("right", -20.0, 2.0))
    d.run(0.1)
    assert d.engaged == ("face", "left")
    right_yaw = d.expected_gaze(d.faces[1]).yaw_rad
    d.head_yaw_rad = math.radians(30.0)  # the head turned left: "right" is out of view now
    d.faces = (face("left", -10.0, 1.0),)
    d.run(0.4)
    d.sound_az_deg = -50.0  # "right" starts speaking: outside the +-28 deg view
    decision = d.tick()
    # Expect: a voice onset; its direction (-20 deg from the base) matches where "right" was seen.
    assert d.engaged == ("face", "right")
    assert "voice outside the view from face right" in decision.reason
    assert decision.gaze.pose.yaw_rad == pytest.approx(right_yaw, abs=1e-9)


def test_status_holds_through_a_flicker_of_mutual_gaze():
    d = Driver(minFixationTime=10.0)
    d.faces = (face("engaged", 0.0, 1.0, mutual=True),)
    assert d.run(0.2)[-1].status is ModeStatus.SUCCESS
    d.faces = (face("engaged", 0.0, 1.0, mutual=False),)  # the detector misses the gaze for a moment
    assert all(decision.status is ModeStatus.SUCCESS for decision in d.run(0.2))
    d.faces = (face("engaged", 0.0, 1.0, mutual=True),)
    assert all(decision.status is ModeStatus.SUCCESS for decision in d.run(0.2))
    d.faces = (face("engaged", 0.0, 1.0, mutual=False),)  # ... and really looks away
    assert d.run(0.6)[-1].status is ModeStatus.DEFAULT


# -- the mode's parts ------------------------------------------------------------------------------

def test_the_state_follows_the_engagement_idle_face_holding_idle():
    d = Driver(lostTargetTimeout=1.0, neutralPoseTimeout=0)
    assert d.mode.state is SocialState.IDLE
    d.faces = (face("a", 5.0, 1.5),)
    d.run(0.2)
    assert d.mode.state is SocialState.FACE and d.engaged == ("face", "a")
    d.faces, d.frame = (), None  # the person is gone: held for the lost-target timeout
    d.run(0.5)
    assert d.mode.state is SocialState.HOLDING and d.engaged == ("face", "a")
    d.run(0.7)
    assert d.mode.state is SocialState.IDLE and d.mode.target is None


def test_a_voice_alone_is_the_voice_state():
    d = Driver()
    d.sound_az_deg = 30.0
    d.tick()
    assert d.mode.state is SocialState.VOICE and d.engaged == ("voice", "")


@pytest.mark.parametrize("strategy, kind", [("saliency", SaliencyStrategy), ("random", RandomStrategy)])
def test_the_strategy_key_picks_its_class(strategy, kind):
    assert type(Driver(socialAttentionMode=strategy).mode.strategy) is kind
