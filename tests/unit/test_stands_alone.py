"""A clone of this repository passes on its own: no code, test, tool or build file reads outside it."""

from __future__ import annotations

import re
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
#: What a path to the reference folder beside the repository looks like in source text.
_OUTSIDE = re.compile(r"\.\./sh[a]red|[\"']sh[a]red[\"']\s*[/,)]|parents\[\d\]\.parent")
_CHECKED = ("src", "tests", "tools", "bench", "scripts", "launch", "Makefile", "CMakeLists.txt", "setup.py")


def _files():
    for name in _CHECKED:
        path = REPO / name
        if path.is_file():
            yield path
        elif path.is_dir():
            yield from (p for p in path.rglob("*") if p.is_file() and p.suffix not in (".pyc", ".jpg", ".npz"))


def test_nothing_reads_outside_the_repository():
    offenders = []
    for path in _files():
        for number, line in enumerate(path.read_text(errors="replace").splitlines(), 1):
            if _OUTSIDE.search(line):
                offenders.append(f"{path.relative_to(REPO)}:{number}: {line.strip()}")
    assert not offenders, "reads outside the repository:\n" + "\n".join(offenders)


def test_the_pattern_catches_the_old_form():
    assert _OUTSIDE.search("Path(__file__).resolve().parents[2]" + '.parent / "sha' + 'red" / "data"')
    assert _OUTSIDE.search("python tools/x.py ../" + "shared/data/osie-dev")
    assert not _OUTSIDE.search("engagementRadius, shared with social and scanning")


def test_the_fixation_sample_is_small_and_licensed():
    sample = REPO / "data" / "osie-sample"
    files = [p for p in sample.rglob("*") if p.is_file()]
    assert (sample / "LICENSE").is_file() and "MIT License" in (sample / "LICENSE").read_text()
    assert len(list((sample / "stimuli").glob("*.jpg"))) >= 24
    assert max(p.stat().st_size for p in files) < 2_000_000
    assert sum(p.stat().st_size for p in files) < 3_000_000
