"""Face and sound drivers: publish what the CSSR4Africa face and sound nodes publish, in their types.

``random`` (the design's drivers): episodes of one face (a random label, position, size, depth and
mutual gaze) or one voice (a random direction), each lasting a random time, with silence between.
``scripted``: what each mode's check needs, chosen from the node's own ``/overtAttention/mode``:
in social, faces and voices alternately left and right of the head; in seeking, nothing for a
while, then one person looking at the robot from 1.2 m; in the other modes nothing.

The plans are pure (:func:`random_episode`, :func:`scripted_stimulus`); :func:`run` publishes them.
"""

from __future__ import annotations

import argparse
import math
import random
import sys
from dataclasses import dataclass
from typing import List, Optional

#: Publishing rate of faces (the face node's camera rate) and of voices.
RATE_HZ = 10.0


@dataclass(frozen=True)
class FaceOut:
    """One face on the wire: pixel centre as a fraction of the image, depth (m), gaze."""

    label: str
    x_frac: float
    y_frac: float
    size_frac: float
    depth_m: float
    mutual_gaze: bool


@dataclass(frozen=True)
class Episode:
    """A stimulus held for ``duration_s``: exactly one of ``face`` and ``voice_left_deg`` is set."""

    duration_s: float
    face: Optional[FaceOut] = None
    voice_left_deg: Optional[float] = None


def random_episode(rng: random.Random, index: int) -> Episode:
    """A random face or voice, or silence; faces qualify for seeking or clearly do not."""
    kind = rng.choice(("face", "voice", "silence"))
    duration_s = rng.uniform(1.0, 3.0)
    if kind == "face":
        engaged = rng.random() < 0.5
        face = FaceOut(
            label=f"face{index}", x_frac=rng.uniform(0.1, 0.9), y_frac=rng.uniform(0.3, 0.7),
            size_frac=rng.uniform(0.08, 0.2),
            depth_m=rng.uniform(0.8, 1.5) if engaged else rng.uniform(3.0, 5.0),
            mutual_gaze=engaged or rng.random() < 0.5,
        )
        return Episode(duration_s, face=face)
    if kind == "voice":
        return Episode(duration_s, voice_left_deg=rng.choice((-1, 1)) * rng.uniform(20.0, 80.0))
    return Episode(duration_s)


#: The social script: (start s, end s, episode) in seconds after social mode began; repeats.
SOCIAL_SCRIPT = (
    (0.0, 2.0, Episode(2.0, face=FaceOut("visitorRight", 0.85, 0.5, 0.12, 1.5, True))),
    (2.5, 3.0, Episode(0.5, voice_left_deg=50.0)),
    (4.5, 6.5, Episode(2.0, face=FaceOut("visitorLeft", 0.15, 0.5, 0.12, 1.5, True))),
    (7.0, 7.5, Episode(0.5, voice_left_deg=-50.0)),
)
SOCIAL_PERIOD_S = 9.0
#: The seeking script: silence, then one engaged person for good.
SEEK_FACE_AFTER_S = 2.0
SEEK_FACE = FaceOut("visitorSeeking", 0.5, 0.5, 0.12, 1.2, True)


def scripted_stimulus(mode: str, since_mode_s: float) -> Optional[Episode]:
    """What to publish ``since_mode_s`` after the node entered ``mode`` (None: nothing)."""
    if mode == "social":
        phase = since_mode_s % SOCIAL_PERIOD_S
        for start, end, episode in SOCIAL_SCRIPT:
            if start <= phase < end:
                return episode
        return None
    if mode in ("seeking", "seek") and since_mode_s >= SEEK_FACE_AFTER_S:
        return Episode(1.0, face=SEEK_FACE)
    return None


def _face_message(face: FaceOut, width_px: int, height_px: int, message_type, point_type):
    msg = message_type()
    msg.face_label_id = [face.label]
    msg.centroids = [point_type(face.x_frac * width_px, face.y_frac * height_px, face.depth_m)]
    msg.width = [face.size_frac * width_px]
    msg.height = [face.size_frac * width_px]
    msg.mutualGaze = [face.mutual_gaze]
    return msg


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="overtAttentionTestDriver", description=__doc__.splitlines()[0])
    parser.add_argument("--mode", choices=("random", "scripted"), default="random")
    parser.add_argument("--seed", type=int, default=None, help="random mode: the seed (default: from the clock)")
    parser.add_argument("--config", help="the node's configuration file (topics, camera, soundAngleSign)")
    parser.add_argument("--no-faces", action="store_true", help="do not publish faces")
    parser.add_argument("--no-sound", action="store_true", help="do not publish sound")
    return parser


def run(argv: Optional[List[str]] = None) -> int:
    """The ``overtAttentionTestDriver`` node."""
    import rospy

    args = _parser().parse_args(rospy.myargv(argv if argv is not None else sys.argv)[1:])
    from geometry_msgs.msg import Point
    from sensor_msgs.msg import Image
    from std_msgs.msg import Float32

    from ...settings.config import load_config
    from ...perception.geometry import CAMERAS
    from ..messages import Status, face_detection_msg_file

    config = load_config(args.config) if args.config else load_config()
    sign = config.social.sound_angle_sign
    camera = CAMERAS[config.camera]
    rospy.init_node("overtAttentionTestDriver")
    size = {"w": camera.nominal_width_px, "h": camera.nominal_height_px}

    def on_image(msg) -> None:
        size["w"], size["h"] = int(msg.width), int(msg.height)

    mode = {"name": "", "since": rospy.get_time()}

    def on_status(msg) -> None:
        if msg.state != mode["name"]:
            mode["name"], mode["since"] = msg.state, rospy.get_time()

    rospy.Subscriber(config.topics.camera, Image, on_image, queue_size=1)
    rospy.Subscriber("/overtAttention/mode", Status, on_status, queue_size=5)
    faces = rospy.Publisher(config.topics.face_detection, face_detection_msg_file, queue_size=5)
    sound = rospy.Publisher(config.topics.sound_localization, Float32, queue_size=5)
    rng = random.Random(args.seed)
    episode, episode_end, index = Episode(0.0), 0.0, 0
    rospy.loginfo("%s: %s faces on %s, sound on %s", rospy.get_name(), args.mode,
                  config.topics.face_detection, config.topics.sound_localization)
    rate = rospy.Rate(RATE_HZ)
    while not rospy.is_shutdown():
        now = rospy.get_time()
        if args.mode == "random":
            if now >= episode_end:
                index += 1
                episode = random_episode(rng, index)
                episode_end = now + episode.duration_s
            current: Optional[Episode] = episode
        else:
            current = scripted_stimulus(mode["name"], now - mode["since"])
        try:
            if current is not None and current.face is not None and not args.no_faces:
                faces.publish(_face_message(current.face, size["w"], size["h"], face_detection_msg_file, Point))
            if current is not None and current.voice_left_deg is not None and not args.no_sound:
                # The wire's sign: soundAngleSign +1 means a positive angle is to the left.
                sound.publish(Float32(current.voice_left_deg * sign))
        except rospy.ROSException:
            break  # publishing during shutdown
        try:
            rate.sleep()
        except rospy.ROSInterruptException:
            break
    return 0
