"""``overt-attention record``: the node's inputs (and what it sent) to a rosbag, for replay and comparison.

Recorded, each message at its arrival time here (on ROS time, so on simulation time in the
simulator): the five inputs (joint states, faces, sound, pose, camera), the mode status (the mode
requests replay takes from it), the events, the node's tick trace (its tick times and the inputs
each tick held, see :mod:`overt_attention.ros.tick_trace`), and the node's outputs (the head goals and the base
commands) that a replay is compared against. The node's private parameters go in first, as JSON
on :data:`CONFIG_TOPIC`, so a replay runs the core with the same configuration.

The bag is written with Debian's ``python3-rosbag``; ``rosbag info`` and ``rosbag play`` read it.
"""

from __future__ import annotations

import argparse
import json
import signal
import sys
import threading
from datetime import datetime
from typing import Dict, List, Tuple

STATUS_TOPIC = "/overtAttention/mode"
CONFIG_TOPIC = "/overtAttention/recorded_parameters"
NODE_PARAMETERS = "/overtAttention"
IMAGE_BUFF_SIZE = 2**24
#: The tick trace is small and a replay needs every tick: a recorder behind on its images must not drop one.
TICKS_QUEUE_SIZE = 10000


def recorded_topics(config, *, camera: bool = True) -> Dict[str, Tuple[str, str]]:
    """Topic → (role, message type name) of everything a recording holds."""
    from .debug_topics import EVENTS_TOPIC
    from .tick_trace import TICKS_TOPIC

    topics = config.topics
    table = {
        topics.joint_states: ("JointStates", "sensor_msgs/JointState"),
        topics.face_detection: ("FaceDetection", "overt_attention/face_detection_msg_file"),
        topics.sound_localization: ("SoundLocalization", "std_msgs/Float32"),
        topics.robot_pose: ("RobotPose", "geometry_msgs/Pose2D"),
        STATUS_TOPIC: ("Status", "overt_attention/Status"),
        EVENTS_TOPIC: ("Events", "overt_attention/AttentionEvent"),
        TICKS_TOPIC: ("Ticks", "overt_attention/TickTrace"),
        topics.head + "/goal": ("HeadGoal", "control_msgs/FollowJointTrajectoryActionGoal"),
        topics.wheels: ("Wheels", "geometry_msgs/Twist"),
    }
    if camera:
        table[topics.camera] = ("Camera", "sensor_msgs/Image")
    return table


def _message_class(type_name: str):
    import roslib.message

    from . import messages  # noqa: F401  (puts the generated types on the path)

    cls = roslib.message.get_message_class(type_name)
    if cls is None:
        raise RuntimeError(f"message type {type_name} not found (run `make setup`)")
    return cls


class Recorder:
    """Writes every message of the recorded topics to one bag, under one lock."""

    def __init__(self, rospy, bag, topics: Dict[str, Tuple[str, str]]) -> None:
        self._rospy = rospy
        self._bag = bag
        self._lock = threading.Lock()
        self.counts: Dict[str, int] = {topic: 0 for topic in topics}
        self._closed = False
        self.subscribers = [
            rospy.Subscriber(topic, _message_class(type_name), self._writer(topic),
                             queue_size=TICKS_QUEUE_SIZE if role == "Ticks" else 100, buff_size=IMAGE_BUFF_SIZE)
            for topic, (role, type_name) in topics.items()
        ]

    def _writer(self, topic: str):
        def write(msg) -> None:
            stamp = self._rospy.Time.now()
            with self._lock:
                if self._closed:
                    return
                self._bag.write(topic, msg, stamp)
                self.counts[topic] += 1

        return write

    def write_parameters(self) -> None:
        from std_msgs.msg import String

        params = self._rospy.get_param(NODE_PARAMETERS, {}) if self._rospy.has_param(NODE_PARAMETERS) else {}
        with self._lock:
            self._bag.write(CONFIG_TOPIC, String(data=json.dumps(params, sort_keys=True)), self._rospy.Time.now())

    def close(self) -> None:
        self.write_parameters()  # again: the node may have started after the recorder
        for subscriber in self.subscribers:
            subscriber.unregister()
        with self._lock:
            self._closed = True
            self._bag.close()


def parse_args(argv: List[str]) -> argparse.Namespace:
    parser = argparse.ArgumentParser(prog="overt-attention record", description=__doc__.splitlines()[0])
    parser.add_argument("-o", "--output", help="the bag to write (default: overt-attention-DATE-TIME.bag)")
    parser.add_argument("--duration", type=float, default=0.0, help="stop after this many seconds of ROS time (0: until stopped)")
    parser.add_argument("--config", help="configuration file whose topics to record (the node's)")
    parser.add_argument("--platform", choices=("robot", "simulator"), default=None,
                        help="the topic file of this platform (default: the configuration's)")
    parser.add_argument("--no-camera", action="store_true", help="leave the camera images out (a much smaller bag)")
    return parser.parse_args(argv)


def record_main(argv: List[str], ros_args: List[str]) -> int:
    """Record until SIGINT/SIGTERM or ``--duration``; prints what was written."""
    args = parse_args(argv)
    from ..settings.config import load_config_for_command

    config = load_config_for_command(args.config, {"platform": args.platform} if args.platform else None)
    if config is None:
        return 1
    output = args.output or datetime.now().strftime("overt-attention-%Y%m%d-%H%M%S.bag")
    sys.argv = [sys.argv[0]] + ros_args
    import rosbag
    import rospy

    rospy.init_node("overtAttentionRecorder", anonymous=True, disable_signals=True)
    topics = recorded_topics(config, camera=not args.no_camera)
    recorder = Recorder(rospy, rosbag.Bag(output, "w"), topics)
    recorder.write_parameters()
    print(f"overt-attention record: recording {len(topics)} topics to {output}", flush=True)
    stop = threading.Event()
    signal.signal(signal.SIGINT, lambda *_: stop.set())
    signal.signal(signal.SIGTERM, lambda *_: stop.set())
    start_s = rospy.get_time()
    while not stop.is_set() and not rospy.is_shutdown():
        if args.duration > 0 and rospy.get_time() - start_s >= args.duration:
            break
        stop.wait(0.05)
    recorder.close()
    for topic, count in sorted(recorder.counts.items()):
        print(f"  {topic}: {count} messages")
    print(f"overt-attention record: wrote {output}", flush=True)
    rospy.signal_shutdown("recording done")
    return 0
