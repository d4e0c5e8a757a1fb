"""The benchmark suite runs to the end in its quick mode: every benchmark gives its rows, every row
with a baseline has a ratio, and the table is written as JSON and Markdown. No timing is asserted:
the figures of a quick run mean nothing, the code that makes them must not rot."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "bench"))

from run_suite import BENCHMARKS  # noqa: E402

pytestmark = pytest.mark.ros


def test_quick_suite_runs_every_benchmark_to_the_end(tmp_path):
    process = subprocess.run(
        [str(REPO / ".venv" / "bin" / "python"), str(REPO / "bench" / "run_suite.py"), "--quick", "--out", str(tmp_path)],
        capture_output=True, text=True, timeout=600, cwd=str(REPO),
    )
    assert process.returncode == 0, process.stdout[-3000:] + process.stderr[-3000:]
    results = json.loads((tmp_path / "results.json").read_text())
    rows = results["rows"]
    assert results["quick"] is True and results["machine"]
    finished = [r for r in rows if r["measure"] == "benchmark did not finish"]
    assert not finished, finished
    assert {r["bench"] for r in rows} >= {"motion", "render", "sim", "saliency", "scanning", "growth", "seeking",
                                         "soak", "node", "social"}
    assert len({f"{name}.json" for name in BENCHMARKS} - {p.name for p in (tmp_path / "logs").iterdir()}) == 0
    for row in rows:
        if row["baseline"] is not None and row["baseline"] > 0:
            assert row["ratio"] == pytest.approx(row["value"] / row["baseline"]), row
        if row["target_max"] is not None:
            assert row["met"] in (True, False), row
    markdown = (tmp_path / "results.md").read_text()
    assert markdown.count("\n| ") == len(rows) + 1  # the header and one line per row
    for measure in ("set_mode median", "CPU, disabled mode", "decision latency p99, 1 face(s)",
                    "frame 320x240, head moving, cpu", "faces per message: 1000 face(s)", "attention memory: 1000 entries"):
        assert any(r["measure"] == measure for r in rows), measure
    assert "verdict" in process.stdout and "rows," in process.stdout


def test_strict_mode_turns_a_missed_target_into_the_exit_code(tmp_path):
    from _harness import Row, error_row

    assert Row("x", "y", 2.0, "ms", 1.0, "b", target_max=1.5, target_on="ratio").met is False
    assert Row("x", "y", 2.0, "ms", 1.0, "b", target_max=2.5, target_on="ratio").met is True
    assert Row("x", "y", 2.0, "ms", target_max=1.9).met is False
    assert Row("x", "y", float("nan"), "ms", target_max=1.9).met is False
    assert error_row("x", "crashed").met is False
    # A quick run of the motion benchmark meets its targets; the strict exit code follows the table.
    command = [str(REPO / ".venv" / "bin" / "python"), str(REPO / "bench" / "run_suite.py"), "--quick", "--strict",
               "--only", "bench_motion", "--out", str(tmp_path)]
    process = subprocess.run(command, capture_output=True, text=True, timeout=120, cwd=str(REPO))
    rows = json.loads((tmp_path / "results.json").read_text())["rows"]
    assert process.returncode == (1 if any(r["met"] is False for r in rows) else 0), process.stdout


def test_the_profiling_tools_import_and_time_stages_that_exist(tmp_path):
    """``profile_node.py --stages`` runs the node under ``stage_timed_node.py``, which wraps named
    methods of the node's classes: a renamed module or method must fail here, not in a profile."""
    import os

    env = dict(os.environ, STAGE_TIMES_OUT=str(tmp_path / "stages.json"))
    code = ("import sys; sys.path.insert(0, 'bench'); import profile_node, stage_timed_node; "
            "from overt_attention.control import controller; "
            "assert controller.AttentionController._move.__name__ == 'wrapper'")
    process = subprocess.run([str(REPO / ".venv" / "bin" / "python"), "-c", code], capture_output=True, text=True,
                             timeout=120, cwd=str(REPO), env=env)
    assert process.returncode == 0, process.stderr[-3000:]
