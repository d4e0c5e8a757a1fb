"""The simulated Pepper as a ROS node: ``overt-attention sim SCENARIO``.

A :class:`~overt_attention.sim.world.SimWorld` runs in simulation time and this node publishes
what the real robot stack and the CSSR4Africa perception nodes publish (topic names from the
simulator's topic file), and consumes the head action and the base commands:

* ``/clock`` every step; the node owns the clock, so it sets ``/use_sim_time`` and its own rospy
  time is the simulation time (other nodes started afterwards follow ``/clock``);
* ``/joint_states`` at 50 Hz, ``/robotLocalization/pose`` (Pose2D, theta in degrees) at 20 Hz;
* the camera image at the scenario's rate and resolution (``rgb8`` or ``bgr8``), stamped with the
  simulation time of the pose it was rendered from, rendered only while someone subscribes;
* ``/faceDetection/data`` per camera frame with a face (never empty), after the detector latency;
* ``/soundDetection/direction`` (Float32, degrees; by default with the sign the node's
  configuration reads, ``soundAngleSign``, so the two agree; ``--sound-sign`` overrides it);
* ground truth as JSON on :data:`GROUND_TRUTH_TOPIC` (and optionally a JSON-lines file);
* the head ``FollowJointTrajectory`` action and the base on the Wheels topic and ``/cmd_vel``.

The loop advances the world by ``--step-s`` and waits for the wall clock so that simulation time
runs at ``--real-time-factor`` times real time (0: as fast as the machine allows).
"""

from __future__ import annotations

import argparse
import dataclasses
import faulthandler
import json
import logging
import math
import signal
import threading
import time
from pathlib import Path
from typing import IO, List, Optional, Tuple

import rospy
from geometry_msgs.msg import Pose2D
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import Image, JointState
from std_msgs.msg import Float32, String

from ..settings.config import Config, ConfigError, load_config
from ..sim.world import GroundTruth, SimWorld
from ..types import BaseRotation, HeadTrajectory, JointStateSample
from . import conversions as conv
from .messages import face_detection_msg_file
from .standin_robot import HeadActionServer, subscribe_base_commands

LOGGER = logging.getLogger(__name__)

NODE_NAME = "pepperSimulator"
GROUND_TRUTH_TOPIC = "/overtAttention/sim/ground_truth"
JOINT_STATE_RATE_HZ = 50.0
POSE_RATE_HZ = 20.0
DEFAULT_STEP_S = 0.005
#: When the loop falls this far behind its wall-clock schedule, it stops trying to catch up.
MAX_LAG_S = 0.25
IMAGE_ENCODINGS = ("rgb8", "bgr8")
#: After a stop signal, how long the simulator may take to exit before it prints every thread's stack.
STOP_STACKS_AFTER_S = 5.0
#: How often the start-up wait for subscribers looks at the connections (wall seconds).
SUBSCRIBER_POLL_S = 0.02


def ground_truth_to_dict(truth: GroundTruth) -> dict:
    """Ground truth as plain JSON-able data: degrees for angles, metres, pixels."""
    def rounded(values, digits=4):
        return [round(float(v), digits) for v in values]

    return {
        "stamp_s": round(truth.stamp_s, 6),
        "robot": {"x_m": round(truth.robot.x_m, 4), "y_m": round(truth.robot.y_m, 4),
                  "theta_deg": round(math.degrees(truth.robot.theta_rad), 4)},
        "head": {"pitch_deg": round(math.degrees(truth.head.pitch_rad), 4),
                 "yaw_deg": round(math.degrees(truth.head.yaw_rad), 4)},
        "camera_position_m": rounded(truth.camera_position_m),
        "camera_axis": rounded(truth.camera_axis, 6),
        "centre_person": truth.centre_person,
        "speakers": list(truth.speakers),
        "people": [
            {
                "name": p.name, "label": p.label, "position_m": rounded(p.position_m),
                "face_centre_m": rounded(p.face_centre_m), "heading_deg": round(math.degrees(p.heading_rad), 3),
                "looking_at_robot": p.looking_at_robot, "speaking": p.speaking, "walking": p.walking,
                "mutual_gaze": p.mutual_gaze, "angle_from_axis_deg": round(math.degrees(p.angle_from_axis_rad), 4),
                "face_px": rounded(p.face_px, 2) if p.face_px is not None else None,
                "face_visible": p.face_visible, "distance_m": round(p.distance_m, 4),
            }
            for p in truth.people
        ],
    }


def node_sound_sign(config: Config, world: SimWorld) -> int:
    """The wire sign the node reads (``soundAngleSign``), so that both agree; else the scenario's."""
    try:
        return int(config.social.sound_angle_sign)
    except KeyError:
        return int(world.scenario.sound.sign)


def own_the_clock() -> None:
    """Make this process's rospy time the simulation time, set only by :func:`set_sim_time`.

    rospy subscribes a node to ``/clock`` when ``/use_sim_time`` is already set at ``init_node``;
    here that subscription would echo our own clock back late (time jumping backwards), so it is
    dropped. Then ``/use_sim_time`` is set for the nodes that start after us.
    """
    from rospy.impl import simtime

    sub = getattr(simtime, "_clock_sub", None)
    if sub is not None:
        sub.unregister()
        simtime._clock_sub = None
    rospy.set_param("/use_sim_time", True)


def set_sim_time(t_s: float) -> rospy.Time:
    """Set this process's rospy time (what ``/clock`` from an external simulator would do)."""
    stamp = rospy.Time.from_sec(t_s)
    rospy.rostime._set_rostime(stamp)
    return stamp


class _WorldHead:
    """The world's head plant as a :class:`~overt_attention.ros.standin_robot.HeadDriver`."""

    def __init__(self, sim: "SimNode") -> None:
        self._sim = sim

    def start(self, trajectory: HeadTrajectory) -> None:
        with self._sim.lock:
            self._sim.world.apply_head_goal(trajectory)

    def cancel(self, now_s: float) -> None:
        with self._sim.lock:
            world = self._sim.world
            world.cancel_head(max(now_s, world.now_s))

    def sample(self, now_s: float) -> JointStateSample:
        with self._sim.lock:
            return self._sim.world.joint_state()


class SimNode:
    """Publishes a :class:`SimWorld` and serves its robot over ROS; :meth:`run` drives the time."""

    def __init__(self, world: SimWorld, config: Config, *, real_time_factor: float = 1.0,
                 step_s: float = DEFAULT_STEP_S, encoding: str = "rgb8", sound_sign: Optional[int] = None,
                 ground_truth_rate_hz: float = 10.0, ground_truth_log: Optional[Path] = None,
                 cmd_vel_topic: str = "/cmd_vel") -> None:
        if not (real_time_factor >= 0 and math.isfinite(real_time_factor)):
            raise ValueError(f"`real_time_factor` must be >= 0 (0: as fast as possible); got {real_time_factor!r}")
        if not 0 < step_s <= 1.0 / JOINT_STATE_RATE_HZ:
            raise ValueError(f"`step_s` must be in (0, {1.0 / JOINT_STATE_RATE_HZ}] s; got {step_s!r}")
        if encoding not in IMAGE_ENCODINGS:
            raise ValueError(f"`encoding` must be one of {', '.join(IMAGE_ENCODINGS)}; got {encoding!r}")
        if sound_sign not in (None, 1, -1):
            raise ValueError(f"`sound_sign` must be 1 (positive = left) or -1 (positive = right); got {sound_sign!r}")
        if not ground_truth_rate_hz > 0:
            raise ValueError(f"`ground_truth_rate_hz` must be positive; got {ground_truth_rate_hz!r}")
        self.world = world
        self.config = config
        self.lock = threading.Lock()
        self.real_time_factor = float(real_time_factor)
        self.step_s = float(step_s)
        self.encoding = encoding
        self.sound_sign = int(sound_sign if sound_sign is not None else node_sound_sign(config, world))
        self.ground_truth_period_s = 1.0 / ground_truth_rate_hz
        self._log: Optional[IO[str]] = None
        if ground_truth_log is not None:
            Path(ground_truth_log).parent.mkdir(parents=True, exist_ok=True)
            self._log = open(ground_truth_log, "w")
        topics = config.topics
        self._clock_pub = rospy.Publisher("/clock", Clock, queue_size=10)
        self._joint_pub = rospy.Publisher(topics.joint_states, JointState, queue_size=5)
        self._pose_pub = rospy.Publisher(topics.robot_pose, Pose2D, queue_size=5)
        self._image_pub = rospy.Publisher(topics.camera, Image, queue_size=2)
        self._faces_pub = rospy.Publisher(topics.face_detection, face_detection_msg_file, queue_size=5)
        self._sound_pub = rospy.Publisher(topics.sound_localization, Float32, queue_size=5)
        self._truth_pub = rospy.Publisher(GROUND_TRUTH_TOPIC, String, queue_size=5)
        self._base_subs = subscribe_base_commands(config, self._on_base_command, cmd_vel_topic=cmd_vel_topic)
        self.head_server = HeadActionServer(topics.head, _WorldHead(self))
        self.published = {"clock": 0, "joint_states": 0, "pose": 0, "images": 0, "faces": 0, "sound": 0,
                          "ground_truth": 0}
        rospy.loginfo("%s: scenario %s (%s %dx%d at %.0f Hz); images on %s (%s), faces on %s, sound on %s "
                      "(sign %+d), ground truth on %s; serving %s; base commands on %s; real-time factor %s",
                      rospy.get_name(), world.scenario.name, world.scenario.camera.name,
                      world.scenario.camera.width_px, world.scenario.camera.height_px, world.scenario.camera.rate_hz,
                      topics.camera, encoding, topics.face_detection, topics.sound_localization, self.sound_sign,
                      GROUND_TRUTH_TOPIC, topics.head, ", ".join(s.name for s in self._base_subs),
                      self.real_time_factor or "as fast as possible")

    def _on_base_command(self, command: BaseRotation) -> None:
        with self.lock:
            self.world.apply_base_command(command, self.world.now_s)

    # -- the loop --------------------------------------------------------------------------------
    def wait_for_subscribers(self, timeout_s: float, stop: threading.Event) -> List[str]:
        """Wait (wall time) until the robot's sensor topics each have a subscriber; those still without one.

        Messages published before a subscriber's connection is made are lost, and connections are
        made in the background after both nodes registered: a scenario that started at once could
        lose the first voice or joint states to a node that started a moment earlier.
        """
        publishers = [self._joint_pub, self._pose_pub, self._faces_pub, self._sound_pub]
        deadline = time.monotonic() + timeout_s
        said = False
        while True:
            missing = [pub.resolved_name for pub in publishers if pub.get_num_connections() == 0]
            if not missing or stop.is_set() or rospy.is_shutdown() or time.monotonic() >= deadline:
                return missing
            if not said:
                rospy.loginfo("%s: waiting up to %g s for subscribers to %s before the scenario starts",
                              rospy.get_name(), timeout_s, ", ".join(missing))
                said = True
            stop.wait(SUBSCRIBER_POLL_S)

    def run(self, stop: threading.Event, *, duration_s: Optional[float] = None) -> float:
        """Step and publish until ``stop`` is set, ROS shuts down or ``duration_s`` of simulation time.

        Returns the achieved real-time factor (simulation seconds per wall second).
        """
        world = self.world
        start_sim = world.now_s
        k = 0
        wall_start = time.monotonic()
        schedule_wall, schedule_sim = wall_start, start_sim
        next_joint = next_pose = next_truth = start_sim
        stamp = set_sim_time(start_sim + 1e-3)  # rospy treats time zero as "not started"
        while not stop.is_set() and not rospy.is_shutdown():
            k += 1
            t = start_sim + k * self.step_s
            if duration_s is not None and t > start_sim + duration_s + 1e-9:
                break
            if self.real_time_factor > 0:
                due = schedule_wall + (t - schedule_sim) / self.real_time_factor
                wait = due - time.monotonic()
                if wait > 0:
                    stop.wait(wait)
                elif -wait > MAX_LAG_S:  # too slow for this factor: run as fast as possible from here
                    schedule_wall, schedule_sim = time.monotonic(), t
            with self.lock:
                world.render_images = self._image_pub.get_num_connections() > 0
                world.step(t)
                joints, pose = world.joint_state(), world.robot_pose()
                faces, sounds, images = world.poll_faces(t), world.poll_sound(t), world.poll_images(t)
                truth = world.ground_truth(t) if t >= next_truth - 1e-9 else None
            stamp = set_sim_time(t)
            try:
                self._clock_pub.publish(Clock(clock=stamp))
                self.published["clock"] += 1
                if t >= next_joint - 1e-9:
                    next_joint += 1.0 / JOINT_STATE_RATE_HZ
                    self._joint_pub.publish(conv.joint_state_to_msg(joints))
                    self.published["joint_states"] += 1
                if t >= next_pose - 1e-9:
                    next_pose += 1.0 / POSE_RATE_HZ
                    self._pose_pub.publish(conv.pose_to_msg(pose))
                    self.published["pose"] += 1
                self._publish_sensors(images, faces, sounds)
                if truth is not None:
                    next_truth += self.ground_truth_period_s
                    self._publish_truth(truth)
            except rospy.ROSException:  # publishing while shutting down
                break
        elapsed = time.monotonic() - wall_start
        return (world.now_s - start_sim) / elapsed if elapsed > 0 else math.inf

    def _publish_sensors(self, images, faces, sounds) -> None:
        """The camera images, face messages and sound directions that came due in this step."""
        for frame in images:
            self._image_pub.publish(conv.image_to_msg(frame, encoding=self.encoding))
            self.published["images"] += 1
        for face_frame in faces:
            self._faces_pub.publish(conv.faces_to_msg(face_frame))
            self.published["faces"] += 1
        for sound in sounds:
            self._sound_pub.publish(conv.sound_to_msg(sound, sign=self.sound_sign))
            self.published["sound"] += 1

    def _publish_truth(self, truth: GroundTruth) -> None:
        text = json.dumps(ground_truth_to_dict(truth), separators=(",", ":"))
        self._truth_pub.publish(String(data=text))
        self.published["ground_truth"] += 1
        if self._log is not None:
            self._log.write(text + "\n")

    def close(self) -> None:
        if self._log is not None:
            self._log.close()
            self._log = None
        with self.lock:  # not while a callback uses the world
            self.world.close()


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="overt-attention sim", description=__doc__.splitlines()[0])
    parser.add_argument("scenario", help="a shipped scenario name (e.g. one_person) or a YAML file")
    parser.add_argument("--config", help="the node's configuration file whose simulator topics to use")
    parser.add_argument("--real-time-factor", type=float, default=1.0,
                        help="simulation seconds per wall second (default 1.0; 0 = as fast as possible)")
    parser.add_argument("--step-s", type=float, default=DEFAULT_STEP_S, help="simulation step and /clock period (s)")
    parser.add_argument("--seed", type=int, default=0, help="seed of the perception noise")
    parser.add_argument("--encoding", choices=IMAGE_ENCODINGS, default="rgb8", help="camera image encoding")
    parser.add_argument("--sound-sign", type=int, choices=(1, -1), default=None,
                        help="wire sign of the sound direction: 1 = positive left, -1 = positive right "
                             "(default: the configuration's soundAngleSign, what the node reads)")
    parser.add_argument("--ground-truth-rate", type=float, default=10.0, help="ground-truth messages per second")
    parser.add_argument("--ground-truth-log", type=Path, default=None, help="also write ground truth as JSON lines here")
    parser.add_argument("--duration-s", type=float, default=None,
                        help="stop after this much simulation time (default: run until stopped)")
    parser.add_argument("--wait-for-subscribers", type=float, default=10.0, metavar="SECONDS",
                        help="before the scenario starts, wait up to this long (wall time) until joint states, "
                             "pose, faces and sound each have a subscriber, so a node started with the "
                             "simulator misses nothing (default 10; 0 starts at once)")
    parser.add_argument("--cmd-vel-topic", default="/cmd_vel", help="velocity command topic (besides Wheels)")
    parser.add_argument("--robot-pose", type=float, nargs=3, default=None, metavar=("X_M", "Y_M", "THETA_DEG"),
                        help="start the robot here in the world instead of the scenario's pose")
    return parser


def _load_world(args: argparse.Namespace) -> Optional[Tuple[SimWorld, Config]]:
    """The scenario's world and the configuration, or None after printing what is wrong."""
    import sys

    from ..sim.scenario import ScenarioError, load_scenario
    from ..sim.world import SimModelMissingError

    try:
        scenario = load_scenario(args.scenario)
    except (ScenarioError, FileNotFoundError, KeyError, ValueError) as error:
        print(f"overt-attention sim: {error}", file=sys.stderr)
        return None
    if args.robot_pose is not None:
        if not all(math.isfinite(v) for v in args.robot_pose):
            print(f"overt-attention sim: --robot-pose must be finite numbers; got {args.robot_pose!r}", file=sys.stderr)
            return None
        x_m, y_m, theta_deg = args.robot_pose
        robot = dataclasses.replace(scenario.robot, x_m=x_m, y_m=y_m, theta_rad=math.radians(theta_deg))
        scenario = dataclasses.replace(scenario, robot=robot)
    overrides = {"platform": "simulator", "camera": scenario.camera.name}
    try:
        config = load_config(args.config, overrides) if args.config else load_config(overrides=overrides)
    except ConfigError as error:
        for problem in error.problems:
            print(f"overt-attention sim: configuration error: {problem}", file=sys.stderr)
        return None
    try:
        return SimWorld(scenario, seed=args.seed), config
    except SimModelMissingError as error:
        print(f"overt-attention sim: {error}", file=sys.stderr)
        return None


def run(argv: Optional[List[str]] = None, ros_args: Optional[List[str]] = None) -> int:
    """Parse the options, start the simulated world and the node, run until stopped."""
    import sys

    args = build_parser().parse_args(argv)
    if not (math.isfinite(args.wait_for_subscribers) and args.wait_for_subscribers >= 0):
        print(f"overt-attention sim: --wait-for-subscribers must be a finite number of seconds >= 0; "
              f"got {args.wait_for_subscribers!r}", file=sys.stderr)
        return 1
    loaded = _load_world(args)
    if loaded is None:
        return 1
    world, config = loaded
    sys.argv = [sys.argv[0]] + list(ros_args or [])
    rospy.init_node(NODE_NAME, disable_signals=True)
    own_the_clock()
    try:
        node = SimNode(world, config, real_time_factor=args.real_time_factor, step_s=args.step_s,
                       encoding=args.encoding, sound_sign=args.sound_sign,
                       ground_truth_rate_hz=args.ground_truth_rate, ground_truth_log=args.ground_truth_log,
                       cmd_vel_topic=args.cmd_vel_topic)
    except ValueError as error:
        world.close()
        print(f"overt-attention sim: {error}", file=sys.stderr)
        return 1
    stop = threading.Event()

    def on_signal(*_) -> None:
        stop.set()
        # A shutdown that hangs says where: every thread's stack on stderr after this long.
        faulthandler.dump_traceback_later(STOP_STACKS_AFTER_S, exit=False)

    signal.signal(signal.SIGINT, on_signal)
    signal.signal(signal.SIGTERM, on_signal)
    try:
        if args.wait_for_subscribers > 0:
            missing = node.wait_for_subscribers(args.wait_for_subscribers, stop)
            if missing:
                rospy.logwarn("%s: no subscriber after %g s on %s; starting the scenario anyway", rospy.get_name(),
                              args.wait_for_subscribers, ", ".join(missing))
            else:
                rospy.loginfo("%s: every sensor topic has a subscriber; starting the scenario", rospy.get_name())
        factor = node.run(stop, duration_s=args.duration_s)
        rospy.loginfo("%s: stopped at %.2f s of simulation time (%.2fx real time); published %s",
                      rospy.get_name(), world.now_s, factor, node.published)
    finally:
        rospy.signal_shutdown("simulation stopped")  # first: the head action's thread ends its goal
        node.close()
    return 0
