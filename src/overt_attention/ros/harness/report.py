"""``overtAttentionTestOutput.dat``: erased when a run starts, one block per mode as it finishes."""

from __future__ import annotations

import time
from pathlib import Path
from typing import Iterable, List, Union

from .checks import ModeResult


def start_report(path: Union[str, Path], header_lines: Iterable[str]) -> Path:
    """Erase the report and write its header (what was tested, where, when)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    lines = ["overtAttention test report", f"started {time.strftime('%Y-%m-%d %H:%M:%S %Z')}", *header_lines, ""]
    path.write_text("\n".join(lines) + "\n")
    return path


def format_block(result: ModeResult) -> List[str]:
    lines = [f"[{result.mode}] {result.verdict}"]
    lines += [f"  {key}: {value}" for key, value in result.figures.items()]
    lines += [f"  note: {note}" for note in result.notes]
    return lines


def append_block(path: Union[str, Path], result: ModeResult) -> None:
    with open(path, "a") as report:
        report.write("\n".join(format_block(result)) + "\n\n")


def finish_report(path: Union[str, Path], results: List[ModeResult]) -> None:
    counts = {v: sum(r.verdict == v for r in results) for v in ("PASSED", "FAILED", "SKIPPED")}
    with open(path, "a") as report:
        report.write(f"summary: {counts['PASSED']} passed, {counts['FAILED']} failed, {counts['SKIPPED']} skipped\n")
