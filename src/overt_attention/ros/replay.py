"""``overt-attention replay BAG``: a recording through the core offline, faster than real time.

A recording holds the node's tick trace (:mod:`overt_attention.ros.tick_trace`): the core steps at
the node's own tick times, with the requests it had accepted and, for each input its snapshot held,
the recorded message nearest the node's arrival, converted as the node converted it, so the replay
decides as the node did. A recording without the trace (made by an older node) is converted at
the bag times, its mode requests taken from the mode status, and ticked as the node ticks (see
:mod:`overt_attention.runtime.offline`). Every tick that sends something is printed; at the end the head
goals are compared with the ones the node sent during the recording (recorded on the action's goal
topic), so a change to the core can be judged on a session recorded before it.

No master is needed: the bag is read with Debian's ``python3-rosbag``.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from typing import Dict, Iterator, List, Optional, Tuple, Union

from ..settings.config import DEFAULT_CONFIG_PATH, Config, ConfigError, load_config
from ..explanation.debug_images import render_camera
from ..explanation.explain import overlay_for_frame
from ..runtime.validation import InputValidator
from ..explanation.events import EventKind
from ..runtime.offline import Arrival, ModeCall, OfflineRunner, TickResult, compare_head_goals, compare_targets
from . import conversions as conv
from .recording import CONFIG_TOPIC, STATUS_TOPIC
from .traced_inputs import MatchReport, has_trace, traced_ticks

#: With the node's tick trace a replayed decision is at the node's tick time (its message stamp is
#: rounded to the nanosecond) with the same float64 angles.
TRACED_TIME_TOLERANCE_S = 1e-6
TRACED_ANGLE_TOLERANCE_RAD = 1e-9
#: Without the trace, a replayed and a recorded change of target this close in time are the same
#: decision: a change is decided on a face message, and the replay may take it one message later or
#: earlier than the node (face messages come at 5 Hz or more).
TARGET_TIME_TOLERANCE_S = 0.25
#: Without the trace, a replayed and a recorded goal this close in time and in aim are the same
#: decision: the node's ticks and snapshots differ from the replay's by the few milliseconds its
#: messages and timer take, which moves a goal for a walking person by a tick (up to 0.07 s) and a
#: degree or so.
GOAL_TIME_TOLERANCE_S = 0.1
GOAL_ANGLE_TOLERANCE_RAD = math.radians(2.0)


def parameter_overrides(params: Dict[str, object]) -> Dict[str, str]:
    """Configuration overrides from the node's private parameters (as the node reads them)."""
    return {key: str(value).lower() if isinstance(value, bool) else str(value)
            for key, value in params.items() if key != "config"}


def recorded_config(bag, config_path: Optional[str]) -> Config:
    """The configuration the node ran with: its file and private parameters (the last recorded)."""
    params: Dict[str, object] = {}
    for _topic, msg, _t in bag.read_messages(topics=[CONFIG_TOPIC]):
        params = json.loads(msg.data) or params
    path = config_path or str(params.get("config", DEFAULT_CONFIG_PATH))
    return load_config(path, parameter_overrides(params))


class Converter:
    """Bag messages → the core's arrivals and mode calls, as the node converts them."""

    def __init__(self, config: Config) -> None:
        topics = config.topics
        self._face_latency_s = config.face_detection_latency_s
        self._sound_latency_s = config.sound_detection_latency_s
        self._sound_sign = config.social.sound_angle_sign
        self.roles = {
            topics.joint_states: "JointStates", topics.face_detection: "FaceDetection",
            topics.sound_localization: "SoundLocalization", topics.robot_pose: "RobotPose",
            topics.camera: "Camera",
        }
        self._mode: Optional[str] = None
        # The node's checks: a message it refuses is not used (its last good value stays).
        self._validator = InputValidator(face_image_size=config.face_image_size)
        self._checks = {"JointStates": self._validator.joints, "FaceDetection": self._validator.faces,
                        "SoundLocalization": self._validator.sound, "RobotPose": self._validator.pose,
                        "Camera": self._validator.image}

    def convert(self, topic: str, msg, t_s: float) -> Optional[Union[Arrival, ModeCall]]:
        if topic == STATUS_TOPIC:
            return self._mode_call(msg, t_s)
        role = self.roles.get(topic)
        if role is None:
            return None
        return Arrival(t_s, role, self.value_at(role, msg, t_s))

    def value_at(self, role: str, msg, t_s: float):
        """The value the node stores for ``msg`` arriving at ``t_s``; None when it refuses it."""
        try:
            value = self._value(role, msg, t_s)
        except Exception:  # the node refuses a message its conversion cannot read
            return None
        return self._checks[role](value, t_s).value if value is not None else None

    def _value(self, role: str, msg, t_s: float):
        if role == "JointStates":
            return conv.joint_state_from_msg(msg, t_s)
        if role == "FaceDetection":
            return conv.faces_from_msg(msg, t_s - self._face_latency_s)
        if role == "SoundLocalization":
            return conv.sound_from_msg(msg, t_s - self._sound_latency_s, sign=self._sound_sign)
        if role == "RobotPose":
            return conv.pose_from_msg(msg, t_s)
        return conv.image_from_msg(msg, t_s)

    def _mode_call(self, msg, t_s: float) -> Optional[ModeCall]:
        """A request whenever the reported mode changes (the node reports a request at once)."""
        if msg.state == self._mode:
            return None
        self._mode = msg.state
        return ModeCall(t_s, msg.state)


def read_items(bag, converter: Converter) -> Iterator[Union[Arrival, ModeCall]]:
    topics = list(converter.roles) + [STATUS_TOPIC]
    for topic, msg, t in bag.read_messages(topics=topics):
        item = converter.convert(topic, msg, t.to_sec())
        if item is not None:
            yield item


def recorded_head_goals(bag, config: Config) -> List[Tuple[float, float, float]]:
    """(decision time, final pitch, final yaw) of every head goal the node sent during the recording.

    The decision time is the goal's planned start (its stamp) when stamped, else its arrival.
    """
    goals = []
    for _topic, msg, t in bag.read_messages(topics=[config.topics.head + "/goal"]):
        trajectory = msg.goal.trajectory
        if not trajectory.points:
            continue
        names = list(trajectory.joint_names)
        final = trajectory.points[-1].positions
        stamp = trajectory.header.stamp
        when = t.to_sec() if stamp.is_zero() else stamp.to_sec()
        goals.append((when, final[names.index("HeadPitch")], final[names.index("HeadYaw")]))
    return goals


def recorded_target_changes(bag) -> List[Tuple[float, str]]:
    """(time, target id) of the node's ``target_changed`` events during the recording."""
    from .debug_topics import EVENTS_TOPIC

    return [(msg.header.stamp.to_sec(), msg.target_id) for _topic, msg, _t in bag.read_messages(topics=[EVENTS_TOPIC])
            if msg.kind == EventKind.TARGET_CHANGED.value]


def replayed_target_changes(ticks: List[TickResult]) -> List[Tuple[float, str]]:
    return [(e.stamp_s, e.target_id) for tick in ticks for e in tick.events if e.kind is EventKind.TARGET_CHANGED]


def parse_args(argv: List[str]) -> argparse.Namespace:
    parser = argparse.ArgumentParser(prog="overt-attention replay", description=__doc__.splitlines()[0])
    parser.add_argument("bag", help="a recording made with `overt-attention record`")
    parser.add_argument("--config", help="configuration file (default: the one the node ran with)")
    parser.add_argument("--events", action="store_true", help="print the events too")
    parser.add_argument("--quiet", action="store_true", help="print only the summary")
    parser.add_argument("--video", help="also write the camera with the replayed focus, faces and mode to this .mp4")
    return parser.parse_args(argv)


def replay(bag, config: Config, *, events: bool = False, quiet: bool = False, out=sys.stdout,
           video: Optional["ReplayVideo"] = None, report: Optional[MatchReport] = None
           ) -> Tuple[List[TickResult], List[Tuple[float, float, float]]]:
    """Run the bag through the core; prints as it goes; returns the ticks and the replayed head goals.

    A recording with the node's tick trace steps at the node's ticks with the inputs each one held
    (``report`` then says how closely the recorded messages matched); one without ticks as the node would.
    """
    runner = OfflineRunner(config, on_arrival=video.on_arrival if video is not None else None)
    ticks: List[TickResult] = []
    goals: List[Tuple[float, float, float]] = []
    if has_trace(bag):
        results = runner.run_traced(traced_ticks(bag, Converter(config), report, camera_frames=video is not None))
    else:  # a recording without the node's tick trace: tick as the node would
        results = runner.run(read_items(bag, Converter(config)))
    for tick in results:
        ticks.append(tick)
        if tick.decision.head is not None:
            final = tick.decision.head.final
            goals.append((tick.now_s, final.pitch_rad, final.yaw_rad))
        if not quiet and tick.acted:
            print(tick.describe(), file=out)
        if events and not quiet:
            for event in tick.events:
                print(f"{'':10s} event {event.describe()}", file=out)
    return ticks, goals


class ReplayVideo:
    """The camera frames of a replay with the replayed core's overlay, as an H.264 video."""

    def __init__(self, path: str, config: Config) -> None:
        self.path = path
        self.frames = 0
        self._writer = None
        self._face_image_size = config.face_image_size
        self._last_stamp_s = -math.inf

    def on_arrival(self, runner: OfflineRunner, arrival: Arrival) -> None:
        if arrival.role != "Camera" or arrival.value is None or arrival.value.stamp_s <= self._last_stamp_s:
            return
        frame = arrival.value
        self._last_stamp_s = frame.stamp_s
        controller = runner.controller
        overlay = overlay_for_frame(runner.observer, frame, controller.resolver, runner.snapshot(arrival.stamp_s),
                                    mode=controller.active_mode.name, status=controller.status,
                                    face_image_size=self._face_image_size)
        self._write(render_camera(frame.pixels, overlay))

    def _write(self, picture) -> None:
        import imageio_ffmpeg
        import numpy as np

        if self._writer is None:
            height, width = picture.shape[:2]
            self._writer = imageio_ffmpeg.write_frames(self.path, (width, height), fps=15, codec="libx264",
                                                       pix_fmt_out="yuv420p", macro_block_size=8, quality=7,
                                                       ffmpeg_log_level="error")
            self._writer.send(None)
        self._writer.send(np.ascontiguousarray(picture))
        self.frames += 1

    def close(self) -> None:
        if self._writer is not None:
            self._writer.close()


def main(argv: List[str]) -> int:
    args = parse_args(argv)
    import rosbag

    try:
        bag = rosbag.Bag(args.bag)
    except (OSError, rosbag.ROSBagException) as error:
        print(f"overt-attention replay: cannot read {args.bag}: {error}", file=sys.stderr)
        return 1
    with bag:
        try:
            config = recorded_config(bag, args.config)
        except ConfigError as error:
            for problem in error.problems:
                print(f"error: {problem}", file=sys.stderr)
            return 1
        video = ReplayVideo(args.video, config) if args.video else None
        started = time.perf_counter()
        report = MatchReport()
        try:
            ticks, goals = replay(bag, config, events=args.events, quiet=args.quiet, video=video, report=report)
        finally:
            if video is not None:
                video.close()
        elapsed_s = time.perf_counter() - started
        recorded = recorded_head_goals(bag, config)
        recorded_targets = recorded_target_changes(bag)
        length_s = bag.get_end_time() - bag.get_start_time() if bag.get_message_count() else 0.0
    traced = report.ticks > 0
    goal_time_s, goal_angle_rad, target_time_s = (
        (TRACED_TIME_TOLERANCE_S, TRACED_ANGLE_TOLERANCE_RAD, TRACED_TIME_TOLERANCE_S) if traced
        else (GOAL_TIME_TOLERANCE_S, GOAL_ANGLE_TOLERANCE_RAD, TARGET_TIME_TOLERANCE_S))
    matched, problems = compare_head_goals(goals, recorded, time_tolerance_s=goal_time_s,
                                           angle_tolerance_rad=goal_angle_rad)
    targets = replayed_target_changes(ticks)
    same_targets, target_problems = compare_targets(targets, recorded_targets, time_tolerance_s=target_time_s)
    speed = length_s / elapsed_s if elapsed_s > 0 else math.inf
    print(f"replayed {length_s:.1f} s of recording in {elapsed_s:.2f} s ({speed:.1f}x real time): "
          f"{len(ticks)} ticks, {len(goals)} head goals")
    print(report.describe() if traced else "no tick trace in the recording: ticked as the node would")
    print(f"recorded head goals: {len(recorded)}; the same decision (within {goal_time_s:g} s and "
          f"{math.degrees(goal_angle_rad):g} deg): {matched}")
    print(f"recorded target changes: {len(recorded_targets)}; the same (in order, within "
          f"{target_time_s:g} s): {same_targets}")
    for line in (target_problems + problems)[:20]:
        print(f"  differs: {line}")
    if video is not None:
        print(f"wrote {video.frames} frames to {video.path}")
    return 0
