"""The ``overtAttentionTestApplication`` node: run the selected modes in order and check each one.

Every mode is set through ``/overtAttention/set_mode`` as the behaviour controller sets it; the
answer must be 1, and then the behaviour is measured from the robot's own topics (joint states,
pose, the node's status) and from what the face and sound drivers published. The verdicts are the
pure checks of :mod:`.checks`; the report is :mod:`.report`. Exit status 0 when nothing failed.
"""

from __future__ import annotations

import argparse
import math
import sys
import threading
import time
from pathlib import Path
from typing import List, Optional, Tuple

from ...settings.config import CONFIG_DIR, DATA_DIR
from . import checks
from .checks import FAILED, SKIPPED, ModeResult, Stimulus
from .report import append_block, finish_report, start_report
from .settings import load_test_configuration

DEFAULT_TEST_CONFIG = CONFIG_DIR / "overtAttentionTestConfiguration.ini"
DEFAULT_REPORT = DATA_DIR / "overtAttentionTestOutput.dat"
SERVICE = "/overtAttention/set_mode"
STATUS_TOPIC = "/overtAttention/mode"
#: How long each mode runs (s), and when its still/settled window starts.
DISABLED_S, DISABLED_SETTLE_S = 4.0, 2.5
LOCATION_S, LOCATION_SETTLE_S = 5.0, 3.5
SOCIAL_S = 9.0
SCANNING_S = 8.0
#: Seeking: the longest search the harness waits for (the node's own search ends sooner).
SEEKING_TIMEOUT_S = 150.0
#: Location: the point asked for, in the robot's frame at the start of the mode (m).
LOCATION_POINT_IN_BASE_M = (2.0, 0.8, 1.1)


class Recorder:
    """Keeps the head joints, the pose, the status and the drivers' faces and voices, time-stamped."""

    def __init__(self, rospy, config, messages) -> None:
        from geometry_msgs.msg import Pose2D
        from sensor_msgs.msg import JointState
        from std_msgs.msg import Float32

        self._lock = threading.Lock()
        self.head: List[checks.HeadSample] = []
        self.pose: Optional[Tuple[float, float, float]] = None
        self.statuses: List[Tuple[float, str, int]] = []
        self.faces: List[Tuple[float, float, bool, float]] = []  # time, x fraction, mutual, depth
        self.voices: List[Tuple[float, float]] = []  # time, angle on the wire (deg)
        self._width_px = None
        self._rospy = rospy
        rospy.Subscriber(config.topics.joint_states, JointState, self._on_joints, queue_size=50)
        rospy.Subscriber(config.topics.robot_pose, Pose2D, self._on_pose, queue_size=5)
        rospy.Subscriber(STATUS_TOPIC, messages.Status, self._on_status, queue_size=20)
        rospy.Subscriber(config.topics.face_detection, messages.face_detection_msg_file, self._on_faces, queue_size=20)
        rospy.Subscriber(config.topics.sound_localization, Float32, self._on_voice, queue_size=20)

    def now(self) -> float:
        """ROS time: simulation time against the simulator (the node's own clock), else wall time."""
        return self._rospy.get_time()

    def _on_joints(self, msg) -> None:
        names = list(msg.name)
        if "HeadPitch" in names and "HeadYaw" in names:
            sample = (self.now(), msg.position[names.index("HeadPitch")], msg.position[names.index("HeadYaw")])
            with self._lock:
                self.head.append(sample)

    def _on_pose(self, msg) -> None:
        with self._lock:
            self.pose = (msg.x, msg.y, math.radians(msg.theta))

    def _on_status(self, msg) -> None:
        with self._lock:
            self.statuses.append((self.now(), msg.state, int(msg.value)))

    def _on_faces(self, msg) -> None:
        now = self.now()
        with self._lock:
            for centroid, mutual in zip(msg.centroids, msg.mutualGaze):
                self.faces.append((now, centroid.x, bool(mutual), centroid.z))

    def _on_voice(self, msg) -> None:
        with self._lock:
            self.voices.append((self.now(), float(msg.data)))

    def snapshot(self):
        with self._lock:
            return list(self.head), self.pose, list(self.statuses), list(self.faces), list(self.voices)


def stimuli_from(faces, voices, start_s: float, end_s: float, width_px: float, sound_sign: float,
                 episode_gap_s: float = 0.7) -> List[Stimulus]:
    """The onsets of face and voice episodes in [start_s, end_s], with their side (+1 left)."""
    out: List[Stimulus] = []
    last_face, last_voice = -math.inf, -math.inf
    for t, x_px, _, _ in faces:
        if start_s <= t <= end_s:
            if t - last_face > episode_gap_s:
                offset = x_px / width_px - 0.5
                if abs(offset) > checks.SOCIAL_CENTRE_DEAD_BAND / 2:
                    out.append(Stimulus(t, "face", 1 if offset < 0 else -1))
            last_face = t
    for t, angle_deg in voices:
        if start_s <= t <= end_s:
            if t - last_voice > episode_gap_s and abs(angle_deg) > 5.0:
                out.append(Stimulus(t, "voice", 1 if angle_deg * sound_sign > 0 else -1))
            last_voice = t
    return sorted(out, key=lambda s: s.time_s)


class TestApplication:
    """Runs the modes; one method per mode returns its :class:`ModeResult`."""

    __test__ = False  # not a pytest class

    def __init__(self, rospy, config, messages, camera, seek_timeout_s: float = SEEKING_TIMEOUT_S) -> None:
        self.seek_timeout_s = seek_timeout_s
        self.rospy = rospy
        self.config = config
        self.messages = messages
        self.camera = camera
        self.recorder = Recorder(rospy, config, messages)
        self.set_mode = rospy.ServiceProxy(SERVICE, messages.setMode)
        self.image_width_px: Optional[int] = None

    def call(self, state: str, point=(0.0, 0.0, 0.0)) -> Optional[int]:
        try:
            return int(self.set_mode(state, *point).mode_set_success)
        except Exception as error:  # a dead or refusing node is a FAILED mode, not a crash
            self.rospy.logerr("set_mode(%s) failed: %s", state, error)
            return None

    def now(self) -> float:
        return self.recorder.now()

    def _wait(self, seconds: float) -> None:
        """Wait ``seconds`` of ROS time (polling the wall clock, so a stopped clock cannot hang us)."""
        end = self.now() + seconds
        wall_end = time.monotonic() + 5.0 * seconds + 10.0
        while self.now() < end and time.monotonic() < wall_end and not self.rospy.is_shutdown():
            time.sleep(0.02)

    def _enter(self, mode: str, run_s: float, point=(0.0, 0.0, 0.0)) -> Tuple[float, Optional[ModeResult]]:
        """Set ``mode`` and let it run ``run_s``; (start time, a FAILED result when set_mode failed)."""
        start = self.now()
        failed = checks.check_service(mode, self.call(mode, point))
        if failed is None:
            self._wait(run_s)
        return start, failed

    def run_disabled(self) -> ModeResult:
        from ...modes.base import CENTRE_POSE

        start, failed = self._enter("disabled", DISABLED_S)
        if failed:
            return failed
        head, *_ = self.recorder.snapshot()
        return checks.check_disabled(head, CENTRE_POSE, start + DISABLED_SETTLE_S, start + DISABLED_S)

    def run_location(self) -> ModeResult:
        from ...perception.geometry import base_to_world
        from ...types import RobotPose

        _, pose, *_ = self.recorder.snapshot()
        robot = RobotPose(0.0, *pose) if pose else None
        base_point = LOCATION_POINT_IN_BASE_M
        point = tuple(base_to_world(base_point, robot)) if robot else base_point
        start, failed = self._enter("location", LOCATION_S, point)
        if failed:
            return failed
        head, pose, *_ = self.recorder.snapshot()
        robot = RobotPose(0.0, *pose) if pose else None
        return checks.check_location(head, robot, point, self.camera, start + LOCATION_SETTLE_S, start + LOCATION_S)

    def run_social(self) -> ModeResult:
        start, failed = self._enter("social", SOCIAL_S)
        if failed:
            return failed
        head, _, _, faces, voices = self.recorder.snapshot()
        width = float(self.image_width_px or self.camera.nominal_width_px)
        stimuli = stimuli_from(faces, voices, start, start + SOCIAL_S - checks.SOCIAL_RESPONSE_S, width,
                               self.config.social.sound_angle_sign)
        return checks.check_social(head, stimuli)

    def run_scanning(self) -> ModeResult:
        start, failed = self._enter("scanning", SCANNING_S)
        if failed:
            return failed
        head, *_ = self.recorder.snapshot()
        yaw_range = tuple(math.degrees(v) for v in self.config.scanning.yaw_range_rad)
        pitch_range = tuple(math.degrees(v) for v in self.config.scanning.pitch_range_rad)
        return checks.check_scanning(head, yaw_range, pitch_range, start, start + SCANNING_S)

    def run_seeking(self) -> ModeResult:
        start, failed = self._enter("seeking", 0.0)
        if failed:
            return failed
        final: Tuple[Optional[int], Optional[float]] = (None, None)
        deadline = start + self.seek_timeout_s
        wall_deadline = time.monotonic() + 5.0 * self.seek_timeout_s
        while self.now() < deadline and time.monotonic() < wall_deadline and not self.rospy.is_shutdown():
            _, _, statuses, _, _ = self.recorder.snapshot()
            done = [(v, t) for t, state, v in statuses if t > start and state.startswith("seek") and v in (2, 3)]
            if done:
                final = done[0]
                break
            time.sleep(0.05)
        _, _, _, faces, _ = self.recorder.snapshot()
        sightings = [(t, mutual, depth) for t, _, mutual, depth in faces]
        return checks.check_seeking(final[0], final[1], sightings, self.config.social.engagement_radius_m,
                                    self.config.seeking.confirmation_s, start)


def _watch_image_width(rospy, app: TestApplication) -> None:
    from sensor_msgs.msg import Image

    def on_image(msg) -> None:
        app.image_width_px = int(msg.width)

    rospy.Subscriber(app.config.topics.camera, Image, on_image, queue_size=1)


def run(argv: Optional[List[str]] = None) -> int:
    """The ``overtAttentionTestApplication`` node."""
    parser = argparse.ArgumentParser(prog="overtAttentionTestApplication", description=__doc__.splitlines()[0])
    parser.add_argument("--test-config", default=str(DEFAULT_TEST_CONFIG), help="overtAttentionTestConfiguration.ini")
    parser.add_argument("--report", default=str(DEFAULT_REPORT), help="overtAttentionTestOutput.dat to write")
    parser.add_argument("--config", help="the node's configuration file (topics, camera, mode settings)")
    parser.add_argument("--seek-timeout-s", type=float, default=SEEKING_TIMEOUT_S,
                        help="the longest wait for seeking's result (2 or 3)")
    parser.add_argument("--wait-s", type=float, default=60.0, help="how long to wait for the node's service")
    import rospy

    args = parser.parse_args(rospy.myargv(argv if argv is not None else sys.argv)[1:])
    from ...settings.config import load_config
    from ...perception.geometry import CAMERAS
    from .. import messages

    test_config = load_test_configuration(args.test_config)
    overrides = {"platform": test_config.platform}
    config = load_config(args.config, overrides) if args.config else load_config(overrides=overrides)
    rospy.init_node("overtAttentionTestApplication")
    report = start_report(args.report, [f"platform: {test_config.platform}",
                                        "modes: " + ", ".join(f"{m}={'true' if on else 'false'}" for m, on in test_config.modes)])
    app = TestApplication(rospy, config, messages, CAMERAS[config.camera], args.seek_timeout_s)
    _watch_image_width(rospy, app)
    results: List[ModeResult] = []
    try:
        rospy.wait_for_service(SERVICE, timeout=args.wait_s)
        service_up = True
    except rospy.ROSException:
        service_up = False
    time.sleep(1.0)  # the first joint states and pose arrive
    for mode, selected in test_config.modes:
        if not selected:
            result = ModeResult(mode, SKIPPED, notes=["set to false in the test configuration"])
        elif not service_up:
            result = ModeResult(mode, FAILED, notes=[f"{SERVICE} was not advertised within {args.wait_s:.0f} s"])
        else:
            rospy.loginfo("%s: testing %s", rospy.get_name(), mode)
            result = getattr(app, f"run_{mode}")()
        results.append(result)
        append_block(report, result)
        if test_config.verbose:
            rospy.loginfo("%s: %s %s %s", rospy.get_name(), mode, result.verdict, result.figures)
        if rospy.is_shutdown():
            break
    finish_report(report, results)
    rospy.loginfo("%s: report in %s", rospy.get_name(), report)
    print(Path(report).read_text(), flush=True)
    return 1 if any(r.verdict == FAILED for r in results) else 0
