"""ROS Noetic runs Python 3.8: the package, its entry points and its dependency ranges must fit it."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
MINIMUM = "3.8"


def _vermin(*paths: Path) -> subprocess.CompletedProcess:
    return subprocess.run(
        [str(Path(sys.executable).parent / "vermin"), f"-t={MINIMUM}-", "--violations", "--no-tips", "--eval-annotations",
         *map(str, paths)],
        capture_output=True, text=True, timeout=120,
    )


def test_everything_the_node_imports_runs_on_python_3_8():
    # The whole package (a superset of what the node imports) and the Python entry points.
    scripts = [p for p in (REPO / "scripts").iterdir() if p.read_text().startswith("#!/usr/bin/env python3")]
    result = _vermin(REPO / "src" / "overt_attention", *scripts)
    assert result.returncode == 0, result.stdout + result.stderr
    assert f"Minimum required versions: {MINIMUM}" in result.stdout, result.stdout


def test_vermin_does_flag_newer_syntax(tmp_path):
    # The check can fail: a match statement (3.10) and str.removeprefix (3.9) are both reported.
    newer = tmp_path / "newer.py"
    newer.write_text("def f(x):\n    match x:\n        case 1:\n            return 'a'.removeprefix('a')\n")
    result = _vermin(newer)
    assert result.returncode != 0
    assert "3.10" in result.stdout


def test_requires_python_and_ranges_allow_3_8():
    text = (REPO / "pyproject.toml").read_text()
    assert re.search(r'requires-python\s*=\s*">=3\.8"', text)
    # The two simulator packages whose newer releases dropped 3.8 have a 3.8 branch.
    for package, last_for_38 in (("scikit-image", "0.21"), ("matplotlib", "3.7")):
        assert re.search(rf'"{package}>={re.escape(last_for_38)},[^"]*python_version < \'3\.9\'"', text), package
