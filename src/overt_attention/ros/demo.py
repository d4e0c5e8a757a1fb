"""``make demo``: a master, the simulated Pepper and the node, driven through the service like a behaviour controller.

The demo starts a ROS master on a free port (or uses a running one), the simulator
(``overt-attention sim``, default scenario :data:`DEFAULT_SCENARIO`) on simulation time and the
node on ``/clock``; then it calls ``/overtAttention/set_mode`` like the behaviour controller:
scanning until a visitor is found (``("scanning", 2)``), seeking mutual gaze, social interaction
with the group (one person speaks), location on a poster and on a point behind the robot, and
disabled. A mode the node refuses (``mode_set_success: 0``) is reported as unavailable and
skipped. It prints the status stream as it goes, stops everything, and writes to the output
folder a video of the robot's camera view (focus of attention, detected faces, mode drawn on it)
and a plot of head yaw/pitch and base heading with the modes as coloured bands.
"""

from __future__ import annotations

import json
import math
import os
import queue
import subprocess
import sys
import tempfile
import threading
import time
import xmlrpc.client
from dataclasses import dataclass
from pathlib import Path
from typing import Dict, List, Optional, Tuple

import numpy as np

from ..runtime.processes import stop_process
from .loopback import free_port

REPO = Path(__file__).resolve().parents[3]
BUILD = REPO / "build"
VENV_BIN = REPO / ".venv" / "bin"

DEFAULT_SCENARIO = "demo_visit"
VIDEO_NAME = "demo_camera.mp4"
PLOT_NAME = "demo_head_and_base.png"
#: The video is the camera view enlarged by this factor, so the drawings are readable.
VIDEO_SCALE = 2


@dataclass(frozen=True)
class Step:
    """One call of the behaviour controller: the state, its location, how long to stay, when to move on."""

    state: str
    location: Tuple[float, float, float]
    duration_s: float
    what: str
    until: Tuple[int, ...] = ()
    """Move on early once the status value is one of these (e.g. scanning 2: a visitor was found)."""


SCRIPT: Tuple[Step, ...] = (
    Step("disabled", (0.0, 0.0, 0.0), 2.0, "head centred, base still"),
    Step("scanning", (0.0, 0.0, 0.0), 25.0, "scan the room until a visitor is found", until=(2,)),
    Step("seeking", (0.0, 0.0, 0.0), 15.0, "seek mutual gaze", until=(2, 3)),
    Step("social", (0.0, 0.0, 0.0), 15.0, "engage the group; kofi speaks"),
    Step("location", (4.5, -2.6, 1.7), 5.0, "look at the rocket poster on the front wall"),
    Step("location", (-2.0, 1.5, 1.0), 9.0, "a point behind: the base turns, then the head"),
    Step("disabled", (0.0, 0.0, 0.0), 3.0, "back to rest"),
)

MODE_COLOURS = {"disabled": "#bbbbbb", "location": "#8ecae6", "scanning": "#ffb703", "seeking": "#90be6d",
                "social": "#f28482"}


def say(text: str) -> None:
    print(f"[demo] {text}", flush=True)


def _master_up(uri: str) -> bool:
    try:
        xmlrpc.client.ServerProxy(uri).getSystemState("/demo")
        return True
    except OSError:
        return False


class Stack:
    """The processes the demo starts, stopped in reverse order whatever happens."""

    def __init__(self, log_dir: Path) -> None:
        self.log_dir = log_dir
        self.processes: List[Tuple[str, subprocess.Popen]] = []

    def start(self, name: str, args: List[str], env: dict) -> subprocess.Popen:
        log = open(self.log_dir / f"{name}.log", "w")
        process = subprocess.Popen(args, stdout=log, stderr=subprocess.STDOUT, env=env, cwd=str(REPO),
                                   start_new_session=True)
        self.processes.append((name, process))
        return process

    def stop(self) -> None:
        for name, process in reversed(self.processes):
            say(f"stopped {name} (exit code {stop_process(process)})")


def _environment(master_uri: str, log_dir: Path) -> dict:
    env = dict(os.environ)
    env.update(
        ROS_MASTER_URI=master_uri,
        ROS_HOSTNAME=env.get("ROS_HOSTNAME", "127.0.0.1"),
        ROS_HOME=str(log_dir / "ros_home"),
        ROS_LOG_DIR=str(log_dir / "ros_log"),
    )
    env["PYTHONPATH"] = str(BUILD / "python") + (":" + env["PYTHONPATH"] if env.get("PYTHONPATH") else "")
    env["PATH"] = f"{VENV_BIN}:{env.get('PATH', '')}"
    return env


def main(output_dir: str = "output", scenario: str = DEFAULT_SCENARIO) -> int:
    """Run the demo; returns 0 when the stack came up, the script ran and the outputs were written."""
    output = (REPO / output_dir) if not Path(output_dir).is_absolute() else Path(output_dir)
    output.mkdir(parents=True, exist_ok=True)
    log_dir = Path(tempfile.mkdtemp(prefix="logs-", dir=output))
    master_uri = os.environ.get("ROS_MASTER_URI", "")
    use_running = bool(master_uri) and _master_up(master_uri)
    if not use_running:
        master_uri = f"http://127.0.0.1:{free_port()}"
    env = _environment(master_uri, log_dir)
    os.environ.update({k: env[k] for k in ("ROS_MASTER_URI", "ROS_HOSTNAME", "ROS_HOME", "ROS_LOG_DIR")})
    sys.path.insert(0, str(BUILD / "python"))
    stack = Stack(log_dir)
    started = time.monotonic()
    recorder: Optional[Recorder] = None
    try:
        if use_running:
            say(f"using the running ROS master at {master_uri}")
        else:
            port = master_uri.rsplit(":", 1)[1]
            stack.start("rosmaster", ["rosmaster", "--core", "-p", port], env)
            deadline = time.monotonic() + 20
            while not _master_up(master_uri):
                if time.monotonic() > deadline:
                    say("the ROS master did not start")
                    return 1
                time.sleep(0.1)
            xmlrpc.client.ServerProxy(master_uri).setParam("/demo", "/run_id", "overt-attention-demo")
            say(f"started a ROS master at {master_uri}")
        # Every node follows the simulator's /clock; set before any of them starts.
        xmlrpc.client.ServerProxy(master_uri).setParam("/demo", "/use_sim_time", True)
        stack.start("simulator", [str(VENV_BIN / "overt-attention"), "sim", scenario,
                                  "--ground-truth-log", str(output / "demo_ground_truth.jsonl")], env)
        stack.start("overtAttention", [str(VENV_BIN / "overt-attention"), "node", "_platform:=simulator"], env)
        say(f"started the simulator (scenario {scenario}) and the overtAttention node (platform simulator, "
            "simulation time)")
        recorder = Recorder(output, scenario)
        code = _drive(recorder, log_dir)
    finally:
        if recorder is not None:
            recorder.stop_listening()
        stack.stop()
        say(f"logs of every process are in {log_dir}")
    if recorder is not None:
        frames = recorder.finish_video()
        say(f"video of the camera view ({frames} frames): {recorder.video_path}")
        recorder.plot()
        say(f"plot of head yaw/pitch and base heading with the modes: {recorder.plot_path}")
        say(f"ground truth (JSON lines): {output / 'demo_ground_truth.jsonl'}")
    say(f"finished in {time.monotonic() - started:.0f} s")
    return code


class Recorder:
    """Subscribes to the camera, faces, status, joints, pose and ground truth; writes the video as it goes."""

    def __init__(self, output: Path, scenario_name: str) -> None:
        import rospy
        from geometry_msgs.msg import Pose2D
        from sensor_msgs.msg import Image, JointState
        from std_msgs.msg import String

        from ..settings.config import load_config
        from .messages import Status, face_detection_msg_file
        from ..sim.scenario import load_scenario

        scenario = load_scenario(scenario_name)
        config = load_config(overrides={"platform": "simulator", "camera": scenario.camera.name})
        self.face_latency_s = scenario.face_detector.latency_s
        self.frame_period_s = 1.0 / scenario.camera.rate_hz
        self.video_path = output / VIDEO_NAME
        self.plot_path = output / PLOT_NAME
        self.lock = threading.Lock()
        self.joints: List[Tuple[float, float, float]] = []  # (t, yaw deg, pitch deg)
        self.headings: List[Tuple[float, float]] = []  # (t, theta deg)
        self.statuses: List[Tuple[float, str, int]] = []  # changes only
        self.faces: List[Tuple[float, object]] = []  # (receipt sim time, message)
        self.truth: Optional[dict] = None
        self.status: Optional[Tuple[str, int]] = None
        self._images: "queue.Queue" = queue.Queue(maxsize=600)
        self._writer_done = threading.Event()
        self._frames = 0
        self._listening = True
        rospy.init_node("demo_behaviour_controller", disable_signals=True)
        self._subs = [
            rospy.Subscriber(config.topics.camera, Image, self._on_image, queue_size=30, buff_size=2**24),
            rospy.Subscriber(config.topics.face_detection, face_detection_msg_file, self._on_faces, queue_size=30),
            rospy.Subscriber(config.topics.joint_states, JointState, self._on_joints, queue_size=50),
            rospy.Subscriber(config.topics.robot_pose, Pose2D, self._on_pose, queue_size=20),
            rospy.Subscriber("/overtAttention/mode", Status, self._on_status, queue_size=20),
            rospy.Subscriber("/overtAttention/sim/ground_truth", String, self._on_truth, queue_size=5),
        ]
        self._writer = threading.Thread(target=self._write_video, name="demo-video", daemon=True)
        self._writer.start()

    # -- callbacks ---------------------------------------------------------------------------------
    def now(self) -> float:
        import rospy

        return rospy.get_time()

    def _on_image(self, msg) -> None:
        from . import conversions as conv

        if self._listening:
            try:
                self._images.put_nowait(conv.image_from_msg(msg, self.now()))
            except queue.Full:
                pass

    def _on_faces(self, msg) -> None:
        with self.lock:
            self.faces.append((self.now(), msg))
            if len(self.faces) > 200:
                del self.faces[:100]

    def _on_joints(self, msg) -> None:
        names = list(msg.name)
        yaw, pitch = msg.position[names.index("HeadYaw")], msg.position[names.index("HeadPitch")]
        with self.lock:
            self.joints.append((msg.header.stamp.to_sec(), math.degrees(yaw), math.degrees(pitch)))

    def _on_pose(self, msg) -> None:
        with self.lock:
            self.headings.append((self.now(), float(msg.theta)))

    def _on_status(self, msg) -> None:
        current = (msg.state, int(msg.value))
        with self.lock:
            changed = current != self.status
            self.status = current
            if changed:
                self.statuses.append((self.now(), *current))
        if changed:
            say(f"  status stream: ({current[0]}, {current[1]}) at t = {self.now():.2f} s")

    def _on_truth(self, msg) -> None:
        with self.lock:
            self.truth = json.loads(msg.data)

    def stop_listening(self) -> None:
        self._listening = False
        for sub in self._subs:
            sub.unregister()

    # -- the video ---------------------------------------------------------------------------------
    def _faces_for(self, stamp_s: float):
        """The face message of the camera frame captured at ``stamp_s`` (delivered after the latency)."""
        due = stamp_s + self.face_latency_s
        with self.lock:
            candidates = [(abs(t - due), m) for t, m in self.faces if abs(t - due) < 0.5 * self.frame_period_s]
        return min(candidates, key=lambda c: c[0])[1] if candidates else None

    def _write_video(self) -> None:
        import imageio_ffmpeg

        writer = None
        try:
            while True:
                try:
                    frame = self._images.get(timeout=0.5)
                except queue.Empty:
                    if not self._listening:
                        break
                    continue
                # Wait until the frame's face message has had time to arrive (or the demo ended).
                while self._listening and self.now() < frame.stamp_s + self.face_latency_s + self.frame_period_s:
                    time.sleep(0.01)
                picture = self._draw(frame)
                if writer is None:
                    height, width = picture.shape[:2]
                    writer = imageio_ffmpeg.write_frames(
                        str(self.video_path), (width, height), fps=round(1.0 / self.frame_period_s),
                        codec="libx264", pix_fmt_out="yuv420p", macro_block_size=8, quality=7,
                        ffmpeg_log_level="error")
                    writer.send(None)
                writer.send(np.ascontiguousarray(picture))
                self._frames += 1
        finally:
            if writer is not None:
                writer.close()
            self._writer_done.set()

    def _draw(self, frame) -> np.ndarray:
        import cv2

        s = VIDEO_SCALE
        image = cv2.resize(frame.pixels, None, fx=s, fy=s, interpolation=cv2.INTER_NEAREST)
        height, width = image.shape[:2]
        faces = self._faces_for(frame.stamp_s)
        with self.lock:
            status, truth = self.status, self.truth
        if faces is not None:
            for i, centroid in enumerate(faces.centroids):
                w, h = faces.width[i] * s, faces.height[i] * s
                x, y = (centroid.x + 0.5) * s, (centroid.y + 0.5) * s
                colour = (40, 220, 40) if faces.mutualGaze[i] else (255, 210, 0)
                cv2.rectangle(image, (int(x - w / 2), int(y - h / 2)), (int(x + w / 2), int(y + h / 2)), colour, 2)
                text = f"{faces.face_label_id[i]} {centroid.z:.1f}m" + (" gaze" if faces.mutualGaze[i] else "")
                cv2.putText(image, text, (int(x - w / 2), int(y - h / 2) - 5), cv2.FONT_HERSHEY_SIMPLEX, 0.45,
                            colour, 1, cv2.LINE_AA)
        # The focus of attention: where the camera's optical axis points (the image centre).
        cx, cy = width // 2, height // 2
        cv2.circle(image, (cx, cy), 14, (255, 40, 40), 2, cv2.LINE_AA)
        cv2.line(image, (cx - 24, cy), (cx - 8, cy), (255, 40, 40), 2)
        cv2.line(image, (cx + 8, cy), (cx + 24, cy), (255, 40, 40), 2)
        cv2.line(image, (cx, cy - 24), (cx, cy - 8), (255, 40, 40), 2)
        cv2.line(image, (cx, cy + 8), (cx, cy + 24), (255, 40, 40), 2)
        cv2.rectangle(image, (0, 0), (width, 26), (0, 0, 0), -1)
        mode = f"mode {status[0]} ({status[1]})" if status else "mode ?"
        cv2.putText(image, f"{mode}   t = {frame.stamp_s:6.2f} s", (8, 18), cv2.FONT_HERSHEY_SIMPLEX, 0.55,
                    (255, 255, 255), 1, cv2.LINE_AA)
        if truth is not None:
            centre = truth.get("centre_person") or "-"
            speakers = ", ".join(truth.get("speakers", [])) or "nobody"
            cv2.rectangle(image, (0, height - 24), (width, height), (0, 0, 0), -1)
            cv2.putText(image, f"gaze on: {centre}   speaking: {speakers}", (8, height - 8),
                        cv2.FONT_HERSHEY_SIMPLEX, 0.5, (255, 255, 255), 1, cv2.LINE_AA)
        return image

    def finish_video(self) -> int:
        self._listening = False
        self._writer_done.wait(60)
        return self._frames

    # -- the plot ----------------------------------------------------------------------------------
    def plot(self) -> None:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        from matplotlib.patches import Patch

        with self.lock:
            joints = np.array(self.joints) if self.joints else np.zeros((0, 3))
            headings = np.array(self.headings) if self.headings else np.zeros((0, 2))
            statuses = list(self.statuses)
        end_s = max([joints[-1, 0] if len(joints) else 0.0, headings[-1, 0] if len(headings) else 0.0])
        fig, (ax_head, ax_base) = plt.subplots(2, 1, figsize=(11, 6.5), sharex=True)
        seen = {}
        for i, (t, state, _value) in enumerate(statuses):
            t_end = statuses[i + 1][0] if i + 1 < len(statuses) else end_s
            for ax in (ax_head, ax_base):
                ax.axvspan(t, t_end, color=MODE_COLOURS.get(state, "#dddddd"), alpha=0.35, lw=0)
            seen[state] = MODE_COLOURS.get(state, "#dddddd")
        if len(joints):
            ax_head.plot(joints[:, 0], joints[:, 1], label="HeadYaw (deg, + left)", color="#1d3557")
            ax_head.plot(joints[:, 0], joints[:, 2], label="HeadPitch (deg, + down)", color="#e63946")
        ax_head.set_ylabel("head (deg)")
        handles, labels = ax_head.get_legend_handles_labels()
        handles += [Patch(color=c, alpha=0.35) for c in seen.values()]
        labels += [f"mode {m}" for m in seen]
        ax_head.legend(handles, labels, loc="upper left", fontsize=8, ncol=2)
        if len(headings):
            unwrapped = np.degrees(np.unwrap(np.radians(headings[:, 1])))
            ax_base.plot(headings[:, 0], unwrapped, color="#2a9d8f", label="base heading (deg)")
        ax_base.set_ylabel("base heading (deg)")
        ax_base.set_xlabel("simulation time (s)")
        ax_base.legend(loc="upper left", fontsize=8)
        for ax in (ax_head, ax_base):
            ax.grid(alpha=0.3)
        fig.suptitle("overtAttention on the simulated Pepper: head and base over time, modes as bands")
        fig.tight_layout()
        fig.savefig(self.plot_path, dpi=110)
        plt.close(fig)


def _wait_sim(recorder: Recorder, duration_s: float, until: Tuple[int, ...], state: str) -> Optional[int]:
    """Wait ``duration_s`` of simulation time or until the status is (state, one of ``until``)."""
    start = recorder.now()
    wall_deadline = time.monotonic() + 4 * duration_s + 10
    last_line = ""
    while recorder.now() - start < duration_s and time.monotonic() < wall_deadline:
        time.sleep(0.1)
        with recorder.lock:
            status = recorder.status
            joint = recorder.joints[-1] if recorder.joints else None
            heading = recorder.headings[-1] if recorder.headings else None
            truth = recorder.truth
        if status is not None and status[0] == state and status[1] in until:
            return status[1]
        line = _progress_line(joint, heading, truth)
        if line != last_line and int(recorder.now() * 2) % 2 == 0:
            say("    " + line)
            last_line = line
    return None


def _progress_line(joint, heading, truth) -> str:
    parts = []
    if joint is not None:
        parts.append(f"head yaw {joint[1]:6.1f} pitch {joint[2]:5.1f} deg")
    if heading is not None:
        parts.append(f"base {heading[1] % 360.0:5.1f} deg")
    if truth is not None:
        parts.append(f"camera centre on {truth.get('centre_person') or '-'}")
    return ", ".join(parts) if parts else "no data yet"


def _drive(recorder: Recorder, log_dir: Path) -> int:
    import rospy

    from .messages import setMode

    try:
        rospy.wait_for_service("/overtAttention/set_mode", timeout=60)
    except rospy.ROSException:
        say(f"the node did not come up; see {log_dir / 'overtAttention.log'}")
        return 1
    set_mode = rospy.ServiceProxy("/overtAttention/set_mode", setMode)
    deadline = time.monotonic() + 30
    while recorder.status is None or not recorder.joints:
        if time.monotonic() > deadline:
            say(f"no status or joint states; see the logs in {log_dir}")
            return 1
        time.sleep(0.1)
    say("the node is up; driving the modes through /overtAttention/set_mode")
    unavailable: List[str] = []
    ran: Dict[str, float] = {}
    for step in SCRIPT:
        started = time.monotonic()
        answer = set_mode(step.state, *step.location).mode_set_success
        elapsed_ms = (time.monotonic() - started) * 1000.0
        where = " ({:g}, {:g}, {:g}) m".format(*step.location) if step.state == "location" else ""
        if answer != 1:
            say(f"set_mode {step.state}{where}: refused (mode_set_success 0 in {elapsed_ms:.0f} ms): "
                "not available in this node, skipped")
            unavailable.append(step.state)
            continue
        say(f"set_mode {step.state}{where}: accepted in {elapsed_ms:.0f} ms: {step.what}")
        t0 = recorder.now()
        reached = _wait_sim(recorder, step.duration_s, step.until, step.state)
        ran[step.state] = ran.get(step.state, 0.0) + recorder.now() - t0
        if step.until:
            if reached is not None:
                say(f"  ({step.state}, {reached}) after {recorder.now() - t0:.1f} s")
            else:
                say(f"  no ({step.state}, {'/'.join(map(str, step.until))}) within {step.duration_s:.0f} s; moving on")
    summary = ", ".join(f"{m} {s:.0f} s" for m, s in ran.items())
    say(f"done: ran {summary}" + (f"; unavailable: {', '.join(sorted(set(unavailable)))}" if unavailable else ""))
    return 0


if __name__ == "__main__":
    sys.exit(main())
