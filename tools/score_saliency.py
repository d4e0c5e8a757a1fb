#!/usr/bin/env python3
"""Score the saliency models on recorded eye fixations and write a markdown table.

    python tools/score_saliency.py [DATA_DIR] --out output/saliency_scores.md
    python tools/score_saliency.py DATA_DIR --half odd --models fineGrained \
        --param fineGrained:width_px=640 --out output/fine_grained_odd.md

DATA_DIR holds ``fixations.json`` and ``stimuli/`` (for example the full OSIE development split);
without it the tool scores the 24-image sample shipped in ``data/osie-sample``. ``--half`` scores
the odd- or even-numbered images only (choose settings on one half, report on the other).

Metrics (``overt_attention.saliency.metrics``): AUC-Judd, shuffled AUC (negatives: the other
images' fixations), NSS, CC, SIM, KL (lower is better), each the mean over images, and the median
compute time per image (one thread). A centre-bias baseline (a Gaussian at the image centre, sigma a
quarter of each side) is scored alongside.
"""

from __future__ import annotations

import argparse
import ast
import sys
from pathlib import Path

import cv2

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "src"))

from overt_attention.saliency import available_models, make_saliency_model  # noqa: E402
from overt_attention.saliency.fixations import (  # noqa: E402
    METRIC_NAMES,
    centre_bias_model,
    load_fixation_dataset,
    score_models,
)

SAMPLE_DIR = Path(__file__).resolve().parent.parent / "data" / "osie-sample"
DEFAULT_MODELS = ("spectralResidual", "colourSpectralResidual", "fineGrained", "ittiKoch", "aim")
HEADERS = {"auc_judd": "AUC-Judd ↑", "sauc": "sAUC ↑", "nss": "NSS ↑", "cc": "CC ↑", "sim": "SIM ↑", "kl": "KL ↓"}


def format_table(results: dict) -> str:
    """Markdown table: one row per model, the metrics and the time per image."""
    cols = [HEADERS[m] for m in METRIC_NAMES] + ["ms / image"]
    lines = ["| model | " + " | ".join(cols) + " |", "|---|" + "---:|" * len(cols)]
    for name, r in results.items():
        cells = [f"{r[m]:.3f}" for m in METRIC_NAMES] + [f"{r['time_ms']:.1f}"]
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def parse_params(specs) -> dict:
    """``MODEL:NAME=VALUE`` strings -> {model: {name: value}} (values are Python literals)."""
    out: dict = {}
    for spec in specs:
        model, _, rest = spec.partition(":")
        name, _, value = rest.partition("=")
        if not (model and name and value):
            raise SystemExit(f"--param must look like MODEL:NAME=VALUE; got {spec!r}")
        out.setdefault(model, {})[name] = ast.literal_eval(value)
    return out


def main() -> int:
    parser = argparse.ArgumentParser(description="Score saliency models on eye fixations.")
    parser.add_argument("data_dir", type=Path, nargs="?", default=SAMPLE_DIR,
                        help="folder with fixations.json and stimuli/ (default: the shipped sample)")
    parser.add_argument("--out", type=Path, required=True, help="markdown file to write")
    parser.add_argument("--models", nargs="+", default=list(DEFAULT_MODELS), choices=available_models())
    parser.add_argument("--limit", type=int, default=None, help="score only the first N images")
    parser.add_argument("--half", choices=("odd", "even"), default=None,
                        help="score only the odd- or even-numbered images (1001, 1003, ... or 1002, 1004, ...): "
                             "choose settings on one half, report on the other")
    parser.add_argument("--param", action="append", default=[], metavar="MODEL:NAME=VALUE",
                        help="a model parameter (a Python literal), e.g. fineGrained:width_px=640; repeatable")
    args = parser.parse_args()

    cv2.setNumThreads(1)
    dataset = load_fixation_dataset(args.data_dir)
    scored = dataset[: args.limit] if args.limit else dataset
    if args.half:
        scored = [item for k, item in enumerate(scored) if (k % 2 == 0) == (args.half == "odd")]
    params = parse_params(args.param)
    models = {"centre bias (baseline)": centre_bias_model()}
    models.update({name: make_saliency_model(name, **params.get(name, {})) for name in args.models})

    def progress(done: int, total: int) -> None:
        if done % 25 == 0 or done == total:
            print(f"{done}/{total} images", file=sys.stderr)

    results = score_models(models, scored, negatives_from=dataset, progress=progress)
    table = format_table(results)
    text = (
        f"# Saliency scores on {args.data_dir.name} ({len(scored)} images)\n\n"
        f"{table}\n\nCommand: `python tools/score_saliency.py {args.data_dir.name} --out {args.out.name}"
        + (f" --limit {args.limit}" if args.limit else "")
        + (f" --half {args.half}" if args.half else "")
        + "".join(f" --param {p}" for p in args.param)
        + (f" --models {' '.join(args.models)}" if tuple(args.models) != DEFAULT_MODELS else "")
        + "`\n"
    )
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(text, encoding="utf-8")
    print(table)
    return 0


if __name__ == "__main__":
    sys.exit(main())
