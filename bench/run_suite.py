#!/usr/bin/env python3
"""Run every benchmark to the end and print one table (also written as JSON and Markdown).

    .venv/bin/python bench/run_suite.py [--quick] [--strict] [--only NAME ...] [--out DIR]

Each ``bench/bench_*.py`` runs in its own process (the ROS ones start their own master) with a
time limit; its detailed output goes to ``DIR/logs/NAME.log``. A benchmark that misses a target,
fails or runs out of time is a row in the table and the run goes on. The exit code is 0 unless
``--strict`` is given and a target was missed (or a benchmark did not finish). ``--quick`` takes
a few samples of everything: it checks that the code runs, its figures mean nothing.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import time
from dataclasses import asdict
from pathlib import Path
from typing import List

from _harness import REPO, VENV_BIN, Row, error_row, markdown_table, row_from_dict, text_table

#: Run order and time limit (s) of each benchmark in the full run (the quick run: a third, at least 60 s).
BENCHMARKS = {
    "bench_motion": 60, "bench_render": 150, "bench_sim": 120, "bench_saliency": 90, "bench_scanning": 90,
    "bench_growth": 90, "bench_step": 90, "bench_seeking": 150, "bench_soak": 300, "bench_node": 150, "bench_social": 120,
    "bench_naoqi": 120,
}


#: The benchmarks run as the node runs: numpy's OpenBLAS on one thread (its threads cost 10-100x on a
#: busy two-core machine for the core's small products; ``overt_attention.cli`` sets the same).
BENCH_ENV = dict(os.environ, OPENBLAS_NUM_THREADS=os.environ.get("OPENBLAS_NUM_THREADS", "1"))


def machine_description() -> str:
    """CPU model, logical cores and memory, from /proc."""
    model = "unknown CPU"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
        mem_kb = next(int(l.split()[1]) for l in Path("/proc/meminfo").read_text().splitlines() if l.startswith("MemTotal"))
    except (OSError, StopIteration):
        mem_kb = 0
    return (f"{model}, {os.cpu_count()} logical cores, {mem_kb / 1e6:.1f} GB RAM, {platform.system()} "
            f"{platform.release()}, Python {platform.python_version()}")


def run_one(name: str, limit_s: float, quick: bool, logs: Path) -> List[Row]:
    json_path = logs / f"{name}.json"
    json_path.unlink(missing_ok=True)
    command = [str(VENV_BIN / "python"), str(REPO / "bench" / f"{name}.py"), "--json-out", str(json_path)]
    if quick:
        command.append("--quick")
    with open(logs / f"{name}.log", "w") as log:
        try:
            process = subprocess.run(command, stdout=log, stderr=subprocess.STDOUT, timeout=limit_s, cwd=str(REPO),
                                     env=BENCH_ENV)
        except subprocess.TimeoutExpired:
            return [error_row(name, f"no result within {limit_s:.0f} s")]
    if process.returncode != 0 or not json_path.exists():
        tail = (logs / f"{name}.log").read_text(errors="replace").strip().splitlines()[-1:] or ["no output"]
        return [error_row(name, f"exit code {process.returncode}: {tail[0]}")]
    return [row_from_dict(d) for d in json.loads(json_path.read_text())]


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="a few samples of each benchmark (seconds each)")
    parser.add_argument("--strict", action="store_true", help="exit 1 when a target is missed")
    parser.add_argument("--only", nargs="+", choices=sorted(BENCHMARKS), help="run only these benchmarks")
    parser.add_argument("--out", type=Path, default=REPO / "output" / "bench", help="where results and logs go")
    parser.add_argument("--update-readme", action="store_true",
                        help="put the table into README.md (between its bench-table markers)")
    args = parser.parse_args()
    logs = args.out / "logs"
    logs.mkdir(parents=True, exist_ok=True)
    started = time.time()
    rows: List[Row] = []
    for name, limit_s in BENCHMARKS.items():
        if args.only and name not in args.only:
            continue
        t0 = time.monotonic()
        new = run_one(name, max(60.0, limit_s / 3) if args.quick else limit_s, args.quick, logs)
        rows += new
        missed = sum(r.met is False for r in new)
        print(f"[bench] {name}: {len(new)} rows, {missed} missed, {time.monotonic() - t0:.0f} s", flush=True)
    stamp = time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime(started))
    machine = machine_description()
    header = f"overt-attention benchmarks, {stamp}{' (quick: figures not meaningful)' if args.quick else ''}\n{machine}"
    print()
    print(header)
    print(text_table(rows))
    missed = [r for r in rows if r.met is False]
    print(f"\n{len(rows)} rows, {sum(r.met is not None for r in rows)} with a target, {len(missed)} missed "
          f"({time.time() - started:.0f} s)")
    (args.out / "results.json").write_text(json.dumps(
        {"date": stamp, "machine": machine, "quick": args.quick, "rows": [asdict(r) for r in rows]}, indent=1))
    (args.out / "results.md").write_text(f"Benchmarks of {stamp} on {machine}"
                                         f"{' (quick run)' if args.quick else ''}.\n\n{markdown_table(rows)}\n")
    print(f"written: {args.out / 'results.json'}, {args.out / 'results.md'}")
    if args.update_readme and not args.quick:
        update_readme(f"Measured {stamp} on {machine} (`make bench`; each figure next to its baseline measured "
                      f"in the same run, see [performance](docs/performance.md)):\n\n{markdown_table(rows)}")
    return 1 if args.strict and missed else 0


def update_readme(text: str, readme: Path = REPO / "README.md") -> None:
    """Replace what lies between the README's ``<!-- bench-table -->`` markers."""
    start, end = "<!-- bench-table -->", "<!-- /bench-table -->"
    content = readme.read_text(encoding="utf-8")
    if start not in content or end not in content:
        raise SystemExit(f"{readme} has no {start} ... {end} markers")
    head, rest = content.split(start, 1)
    _, tail = rest.split(end, 1)
    readme.write_text(f"{head}{start}\n{text}\n{end}{tail}", encoding="utf-8")
    print(f"written: the table in {readme}")


if __name__ == "__main__":
    sys.exit(main())
