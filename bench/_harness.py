"""The benchmarks' shared machinery: result rows and targets, timing statistics, process CPU and
memory, a private ROS master with the processes of one benchmark, and the bare-ROS baselines.

Every benchmark module has ``run(quick: bool) -> List[Row]`` and ends with ``cli(run, __doc__)``;
``bench/run_suite.py`` runs them all, each in its own process, and prints one table. A row's
target is checked here, in one way for all: a missed target is a verdict in the table, never an
exception or an exit code (only ``run_suite.py --strict`` turns misses into an exit code).
"""

from __future__ import annotations

import argparse
import json
import os
import signal
import subprocess
import sys
import tempfile
import textwrap
import time
import xmlrpc.client
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Callable, Dict, Iterable, List, Optional, Sequence

import numpy as np

REPO = Path(__file__).resolve().parents[1]
VENV_BIN = REPO / ".venv" / "bin"
if str(REPO / "src") not in sys.path:
    sys.path.insert(0, str(REPO / "src"))

from overt_attention.ros.loopback import free_port  # noqa: E402


# ------------------------------------------------------------------------------------------------
# Rows and targets
# ------------------------------------------------------------------------------------------------


@dataclass
class Row:
    """One figure of a benchmark, with the baseline measured in the same run and its target.

    ``target_max`` applies to ``value`` (``target_on="value"``) or to the ratio value/baseline
    (``target_on="ratio"``). ``met`` is None when the row has no target.
    """

    bench: str
    measure: str
    value: float
    unit: str
    baseline: Optional[float] = None
    baseline_label: str = ""
    target_max: Optional[float] = None
    target_on: str = "value"
    note: str = ""
    ratio: Optional[float] = field(default=None)
    met: Optional[bool] = field(default=None)

    def __post_init__(self) -> None:
        if self.target_on not in ("value", "ratio"):
            raise ValueError(f"target_on must be value or ratio; got {self.target_on!r}")
        if self.baseline is not None and self.baseline > 0 and np.isfinite(self.value):
            self.ratio = float(self.value) / float(self.baseline)
        if self.target_max is not None:
            checked = self.ratio if self.target_on == "ratio" else self.value
            self.met = checked is not None and bool(np.isfinite(checked)) and checked <= self.target_max

    @property
    def target_text(self) -> str:
        if self.target_max is None:
            return ""
        return f"<= {self.target_max:g}x" if self.target_on == "ratio" else f"<= {self.target_max:g} {self.unit}"

    @property
    def verdict(self) -> str:
        return "" if self.met is None else ("met" if self.met else "MISSED")


def error_row(bench: str, message: str) -> Row:
    """A benchmark that crashed or ran out of time: a row whose target is missed."""
    return Row(bench.replace("bench_", ""), "benchmark did not finish", float("nan"), "", target_max=0.0, note=message[-200:])


def row_from_dict(data: Dict) -> Row:
    data = dict(data)
    data.pop("ratio", None)
    data.pop("met", None)
    return Row(**data)


def _fmt(value: Optional[float]) -> str:
    if value is None:
        return ""
    if not np.isfinite(value):
        return "nan"
    magnitude = abs(value)
    return f"{value:.0f}" if magnitude >= 1000 else f"{value:.3g}" if magnitude < 10 else f"{value:.1f}"


TABLE_COLUMNS = ("benchmark", "measure", "value", "unit", "bare-ROS / baseline", "ratio", "target", "verdict")


def table_cells(row: Row) -> List[str]:
    baseline = f"{_fmt(row.baseline)} ({row.baseline_label})" if row.baseline is not None else ""
    ratio = f"{row.ratio:.2f}x" if row.ratio is not None else ""
    return [row.bench, row.measure, _fmt(row.value), row.unit, baseline, ratio, row.target_text, row.verdict]


def text_table(rows: Sequence[Row]) -> str:
    cells = [list(TABLE_COLUMNS)] + [table_cells(r) for r in rows]
    widths = [max(len(c[i]) for c in cells) for i in range(len(TABLE_COLUMNS))]
    lines = ["  ".join(c.ljust(w) for c, w in zip(line, widths)).rstrip() for line in cells]
    lines.insert(1, "-" * len(lines[0]))
    return "\n".join(lines)


def markdown_table(rows: Sequence[Row]) -> str:
    lines = ["| " + " | ".join(TABLE_COLUMNS) + " |", "|" + "---|" * len(TABLE_COLUMNS)]
    for row in rows:
        cells = [c.replace("|", "/") for c in table_cells(row)]
        if row.verdict == "MISSED":
            cells[-1] = "**MISSED**"
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def cli(run: Callable[[bool], List[Row]], doc: Optional[str]) -> None:
    """A benchmark's command line: ``[--quick] [--json-out FILE]``; prints its rows as a table."""
    parser = argparse.ArgumentParser(description=(doc or "").strip().splitlines()[0] if doc else None)
    parser.add_argument("--quick", action="store_true", help="a few samples only: exercise the code, in seconds")
    parser.add_argument("--json-out", type=Path, help="write the rows as JSON to this file")
    args = parser.parse_args()
    rows = run(args.quick)
    print()
    print(text_table(rows), flush=True)
    if args.json_out:
        args.json_out.write_text(json.dumps([asdict(r) for r in rows], indent=1), encoding="utf-8")
    sys.exit(0)


# ------------------------------------------------------------------------------------------------
# Timing statistics and process measurements
# ------------------------------------------------------------------------------------------------


def percentiles(values: Iterable[float]) -> Dict[str, float]:
    """n, median, p95, p99 and max of a sample (nan when empty)."""
    data = np.asarray(list(values), dtype=float)
    if data.size == 0:
        return {"n": 0, "median": float("nan"), "p95": float("nan"), "p99": float("nan"), "max": float("nan")}
    return {"n": int(data.size), "median": float(np.median(data)), "p95": float(np.percentile(data, 95)),
            "p99": float(np.percentile(data, 99)), "max": float(data.max())}


def median_call_ms(fn: Callable[[], object], repeats: int, *, warmup: int = 1, clock: str = "wall") -> float:
    """Median time of ``fn()`` in ms: wall time, or (``clock="cpu"``) this process's CPU time.

    On a machine shared with other work, wall time includes the waits for a core; CPU time is
    what the code itself costs.
    """
    timer = time.perf_counter if clock == "wall" else time.process_time
    for _ in range(warmup):
        fn()
    samples = []
    for _ in range(max(1, repeats)):
        start = timer()
        fn()
        samples.append((timer() - start) * 1e3)
    return float(np.median(samples))


def cpu_seconds(pid: int) -> float:
    """User + system CPU time of a process so far (s)."""
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def rss_mb(pid: int) -> float:
    """Resident memory of a process now (MB, 10^6 bytes)."""
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) * 1024 / 1e6
    return float("nan")


def cpu_shares(pids: Sequence[int], window_s: float) -> List[float]:
    """The share of one core each process used over the same ``window_s`` of wall time."""
    start = [cpu_seconds(p) for p in pids]
    t0 = time.monotonic()
    time.sleep(window_s)
    elapsed = time.monotonic() - t0
    return [(cpu_seconds(p) - s) / elapsed for p, s in zip(pids, start)]


# ------------------------------------------------------------------------------------------------
# A private ROS master and the processes of one benchmark
# ------------------------------------------------------------------------------------------------


class RosStack:
    """``with RosStack("bench-x") as stack: stack.start([...])``: the master starts on entry.

    This process's environment points at the master too, so it can ``rospy.init_node`` afterwards.
    """

    def __init__(self, name: str) -> None:
        self.log_dir = Path(tempfile.mkdtemp(prefix=f"{name}-"))
        self.uri = f"http://127.0.0.1:{free_port()}"
        self.env = dict(os.environ, ROS_MASTER_URI=self.uri, ROS_HOSTNAME="127.0.0.1",
                        ROS_HOME=str(self.log_dir), ROS_LOG_DIR=str(self.log_dir), PYTHONUNBUFFERED="1")
        generated = str(REPO / "build" / "python")
        self.env["PYTHONPATH"] = generated + (":" + self.env["PYTHONPATH"] if self.env.get("PYTHONPATH") else "")
        self.processes: List[subprocess.Popen] = []

    def __enter__(self) -> "RosStack":
        os.environ.update({k: self.env[k] for k in ("ROS_MASTER_URI", "ROS_HOSTNAME", "ROS_HOME", "ROS_LOG_DIR")})
        sys.path.insert(0, str(REPO / "build" / "python"))
        self.start(["rosmaster", "--core", "-p", self.uri.rsplit(":", 1)[1]])
        proxy = xmlrpc.client.ServerProxy(self.uri)
        deadline = time.monotonic() + 20.0
        while True:
            try:
                proxy.getSystemState("/bench")
                return self
            except OSError:
                if time.monotonic() > deadline:
                    raise RuntimeError(f"the ROS master at {self.uri} did not start") from None
                time.sleep(0.05)

    def start(self, command: List[str]) -> subprocess.Popen:
        log = open(self.log_dir / f"{len(self.processes)}.log", "w")
        process = subprocess.Popen(command, env=self.env, stdout=log, stderr=subprocess.STDOUT, cwd=str(REPO))
        self.processes.append(process)
        return process

    def start_node(self, *args: str) -> subprocess.Popen:
        """The overtAttention node (``args``: private parameters such as ``_controlRate:=50``)."""
        return self.start([str(VENV_BIN / "overt-attention"), "node", *args])

    def start_standin_robot(self) -> subprocess.Popen:
        """The stand-in robot: joint states at 50 Hz, the pose, the head action server."""
        return self.start([str(VENV_BIN / "overt-attention"), "standin-robot"])

    def start_baseline(self, source: str) -> subprocess.Popen:
        """A bare rospy node: one of the ``BARE_*`` programs below."""
        return self.start([str(VENV_BIN / "python"), "-c", source])

    def __exit__(self, *exc_info) -> None:
        for process in reversed(self.processes):
            if process.poll() is None:
                process.send_signal(signal.SIGTERM)
                try:
                    process.wait(15)
                except subprocess.TimeoutExpired:
                    process.kill()
                    process.wait(5)


# ------------------------------------------------------------------------------------------------
# Bare-ROS baselines: what rospy costs doing the minimum over the same topics
# ------------------------------------------------------------------------------------------------

#: A topic echo: each face message republished at once (decision-latency baseline: the same hops).
BARE_ECHO = textwrap.dedent(
    """
    import rospy
    import overt_attention.ros.messages as m
    rospy.init_node("bare_echo")
    out = rospy.Publisher("/baseline/echo_out", m.face_detection_msg_file, queue_size=1, tcp_nodelay=True)
    rospy.Subscriber("/baseline/echo_in", m.face_detection_msg_file, out.publish, queue_size=1, tcp_nodelay=True)
    rospy.spin()
    """
)

#: The least a node that turns a face message into a head goal does: convert nothing, decide
#: nothing, send one two-point goal through actionlib's client (no server: the bench times the
#: goal topic). Not a target's baseline: it shows what of the node's latency is the transport and
#: actionlib's client, and what the node's own work.
BARE_GOAL = textwrap.dedent(
    """
    import actionlib
    import rospy
    from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint
    import overt_attention.ros.messages as m
    rospy.init_node("bare_goal")
    client = actionlib.SimpleActionClient("/baseline/head_action", m.FollowJointTrajectoryAction)
    def send(msg):
        x = msg.centroids[0].x / 1000.0 if msg.centroids else 0.0
        goal = m.FollowJointTrajectoryGoal()
        goal.trajectory = JointTrajectory(joint_names=["HeadPitch", "HeadYaw"], points=[
            JointTrajectoryPoint(positions=[-0.2, 0.0], velocities=[0.0, 0.0], accelerations=[0.0, 0.0],
                                 time_from_start=rospy.Duration(0.0)),
            JointTrajectoryPoint(positions=[-0.2, x], velocities=[0.0, 0.0], accelerations=[0.0, 0.0],
                                 time_from_start=rospy.Duration(0.4))])
        client.send_goal(goal)
    rospy.Subscriber("/baseline/goal_in", m.face_detection_msg_file, send, queue_size=1, tcp_nodelay=True)
    rospy.spin()
    """
)

#: A service whose handler does nothing (set_mode baseline).
BARE_SERVICE = textwrap.dedent(
    """
    import rospy
    import overt_attention.ros.messages as m
    rospy.init_node("bare_service")
    rospy.Service("/baseline/set_mode", m.setMode, lambda request: m.setModeResponse(1))
    rospy.spin()
    """
)


def bare_subscriber(topics: Dict[str, str], status_rate_hz: float) -> str:
    """A node with the node's five subscriptions (keeping the latest message) and its status rate.

    ``topics`` maps the roles JointStates, FaceDetection, SoundLocalization, RobotPose and Camera
    to topic names (the node's configuration); the CPU baseline.
    """
    return textwrap.dedent(
        f"""
        import rospy
        from geometry_msgs.msg import Pose2D
        from sensor_msgs.msg import Image, JointState
        from std_msgs.msg import Float32
        import overt_attention.ros.messages as m
        rospy.init_node("bare_subscriber")
        latest = {{}}
        def keep(role):
            return lambda msg: latest.__setitem__(role, msg)
        topics = {topics!r}
        rospy.Subscriber(topics["JointStates"], JointState, keep("j"), queue_size=1)
        rospy.Subscriber(topics["FaceDetection"], m.face_detection_msg_file, keep("f"), queue_size=1)
        rospy.Subscriber(topics["SoundLocalization"], Float32, keep("s"), queue_size=1)
        rospy.Subscriber(topics["RobotPose"], Pose2D, keep("p"), queue_size=1)
        rospy.Subscriber(topics["Camera"], Image, keep("c"), queue_size=1, buff_size=2**24)
        status = rospy.Publisher("/baseline/mode", m.Status, queue_size=1, latch=True)
        rospy.Timer(rospy.Duration(1.0 / {status_rate_hz!r}), lambda event: status.publish(m.Status("disabled", 0)))
        rospy.spin()
        """
    )
