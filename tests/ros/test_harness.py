"""The D5.3 test harness end to end: the launch file the README gives, against the simulated robot.

Each run starts its own master (``roslaunch -p PORT``), so the simulator's ``/use_sim_time`` stays
out of the session's master. The report's blocks are read back and their figures checked.
"""

from __future__ import annotations

import re
import subprocess
from pathlib import Path
from typing import Dict

import pytest

from conftest import REPO, Process, child_env, free_port, overt_attention, wait_until

pytestmark = pytest.mark.ros

HARNESS = "roslaunch -p {port} overt_attention overtAttentionLaunchTestHarness.launch launch_drivers:=true launch_test:=true"


def parse_report(text: str) -> Dict[str, dict]:
    """{mode: {"verdict": ..., figure name: value, "notes": [...]}} from overtAttentionTestOutput.dat."""
    blocks: Dict[str, dict] = {}
    current = None
    for line in text.splitlines():
        header = re.match(r"^\[(\w+)\] (PASSED|FAILED|SKIPPED)$", line)
        if header:
            current = blocks.setdefault(header.group(1), {"verdict": header.group(2), "notes": []})
        elif current is not None and line.startswith("  note: "):
            current["notes"].append(line[len("  note: "):])
        elif current is not None and line.startswith("  ") and ": " in line:
            key, value = line.strip().split(": ", 1)
            current[key] = value
        elif not line.strip():
            current = None
    return blocks


def run_harness(tmp_path: Path, *extra: str, timeout_s: float = 240.0) -> tuple:
    port = free_port()
    report = tmp_path / "overtAttentionTestOutput.dat"
    report.write_text("[stale] PASSED\n  from an earlier run\n")
    command = (f"source {REPO}/build/setup.bash && " + HARNESS.format(port=port)
               + f" report:={report} " + " ".join(extra))
    env = child_env(ROS_MASTER_URI=f"http://127.0.0.1:{port}")
    done = subprocess.run(["bash", "-c", command], env=env, capture_output=True, text=True, timeout=timeout_s)
    assert report.is_file(), done.stdout[-3000:] + done.stderr[-3000:]
    text = report.read_text()
    return parse_report(text), text, done


def test_all_five_modes_pass_against_the_simulator(tmp_path):
    blocks, text, done = run_harness(tmp_path)
    assert done.returncode == 0, done.stderr[-3000:]
    assert "stale" not in text, "the report must be erased when a run starts"
    assert list(blocks) == ["disabled", "location", "social", "scanning", "seeking"], text
    assert all(b["verdict"] == "PASSED" for b in blocks.values()), text + "\n--- roslaunch:\n" + done.stdout[-20000:]
    assert float(blocks["disabled"]["largest offset from centre (deg)"]) <= 2.0
    assert float(blocks["disabled"]["head motion in the still window (deg)"]) <= 0.5
    assert float(blocks["location"]["largest axis miss after settling (deg)"]) <= 2.0
    assert int(blocks["social"]["stimuli judged"]) >= 4
    assert blocks["social"]["turned toward"] == blocks["social"]["stimuli judged"]
    assert float(blocks["scanning"]["yaw swept inside (deg)"]) >= 10.0
    assert float(blocks["scanning"]["furthest outside the ranges (deg)"]) <= 1.0
    assert blocks["seeking"]["reported value"] == "2" and blocks["seeking"]["expected value"] == "2"
    assert "summary: 5 passed, 0 failed, 0 skipped" in text


def test_a_mode_set_false_is_skipped_and_seeking_without_faces_reports_failure(tmp_path):
    config = tmp_path / "overtAttentionTestConfiguration.ini"
    config.write_text("disabled true\nlocation true\nsocial false\nscanning true\nseeking true\n"
                      "platform simulator\nverboseMode false\n")
    blocks, text, done = run_harness(tmp_path, f"test_config:={config}", "driver_args:=--no-faces")
    assert blocks["social"]["verdict"] == "SKIPPED", text + "\n--- roslaunch:\n" + done.stdout[-20000:]
    assert blocks["social"]["notes"] == ["set to false in the test configuration"]
    assert "stimuli" not in blocks["social"]
    for mode in ("disabled", "location", "scanning", "seeking"):
        assert blocks[mode]["verdict"] == "PASSED", text + "\n--- roslaunch:\n" + done.stdout[-20000:]
    assert blocks["seeking"]["reported value"] == "3" and blocks["seeking"]["expected value"] == "3"
    assert "summary: 4 passed, 0 failed, 1 skipped" in text


def test_a_node_that_answers_but_never_moves_fails_the_behaviour_checks(tmp_path, ros_client):
    """The harness can fail: every set_mode answers 1, yet the head stays where it was."""
    report = tmp_path / "overtAttentionTestOutput.dat"
    sim = Process("harness-sim", overt_attention("sim", "empty_room"))
    driver = Process("harness-driver", [str(REPO / "scripts" / "overtAttentionTestDriver"), "--mode", "scripted"])
    standin = Process("harness-standin", [str(REPO / "scripts" / "overtAttentionStandinNode")])
    try:
        wait_until(lambda: "/overtAttention/set_mode" in _services(ros_client), 30.0, "stand-in node up")
        app = subprocess.run([str(REPO / "scripts" / "overtAttentionTestApplication"), "--report", str(report),
                              "--seek-timeout-s", "8"], env=child_env(), capture_output=True, text=True, timeout=180)
    finally:
        for process in (standin, driver, sim):
            process.stop()
        ros_client.delete_param("/use_sim_time") if ros_client.has_param("/use_sim_time") else None
    assert report.is_file(), app.stdout[-3000:] + app.stderr[-3000:]
    text = report.read_text()
    blocks = parse_report(text)
    assert app.returncode == 1, app.stdout[-2000:] + app.stderr[-2000:]
    for mode in ("location", "social", "scanning", "seeking"):
        assert blocks[mode]["verdict"] == "FAILED", text
    assert float(blocks["location"]["largest axis miss after settling (deg)"]) > 10.0
    assert int(blocks["social"]["turned toward"]) == 0 < int(blocks["social"]["stimuli judged"])
    assert float(blocks["scanning"]["yaw swept inside (deg)"]) < 1.0
    assert blocks["seeking"]["reported value"] == "None"
    # Disabled asks for the centre and stillness, which the motionless start pose already has.
    assert blocks["disabled"]["verdict"] == "PASSED"


def _services(rospy) -> list:
    import rosservice

    try:
        return rosservice.get_service_list()
    except Exception:
        return []
