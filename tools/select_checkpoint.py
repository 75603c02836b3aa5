"""Pick a training run's best checkpoint on the training layouts, never on the evaluation set.

Training is not monotone: issue 12's step-mode run was better at iteration 850 than at its end
(69% against 58% success on the training layouts). This evaluates every ``--every``-th checkpoint
of a PPO run folder with the tuning harness of ``tools/tune_eval.py`` (training layouts 0-3,
environment seed 1000, deterministic policy, high density, the default people mix), each through
its ONNX export (the deploy runner, about 10x faster than a torch checkpoint), and keeps the one
with the highest success rate (ties: fewer near-misses per episode, then the later checkpoint).

It writes, atomically, into the run folder:
  - ``selection.json``: every checkpoint's figures, the chosen one and how they were measured;
  - ``best.onnx``: the chosen checkpoint's ONNX export, what ``eval --policy`` takes.
and prints one JSON line per checkpoint. Already-measured checkpoints (same harness settings)
are read back from ``selection.json``, so an interrupted sweep resumes.

    .venv/bin/python tools/select_checkpoint.py runs/issue12/near_miss [--every 100] [--episodes 200]
"""

from __future__ import annotations

import argparse
import json
import re
import shutil
import sys
import tempfile
import time
from pathlib import Path

from tune_eval import add_harness_arguments, harness_of, tuning_row

from warehouse_mj.errors import UserError
from warehouse_mj.fileio import write_text_atomic

_CHECKPOINT = re.compile(r"model_(\d+)\.pt$")


def checkpoints(run: Path, every: int) -> list[tuple[int, Path]]:
    """(iterations done, path) of the run's checkpoints whose iteration count is a multiple of ``every``.

    ``model_849.pt`` holds 850 iterations; the run's last checkpoint is always included.
    """
    found = sorted((int(m.group(1)) + 1, p) for p in run.glob("model_*.pt") if (m := _CHECKPOINT.search(p.name)))
    if not found:
        raise UserError(f"{run}: no model_*.pt checkpoints")
    keep = [(it, p) for it, p in found if it % every == 0]
    if keep[-1:] != found[-1:]:
        keep.append(found[-1])
    return keep


def rank_key(entry: dict) -> tuple[float, float, int]:
    """Higher is better: success, then fewer near-misses, then more training."""
    return (entry["success_rate"], -entry["near_misses_per_episode"], entry["iterations"])


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run", type=Path, help="a PPO training run folder")
    parser.add_argument("--every", type=int, default=100, help="iterations between the checkpoints measured")
    add_harness_arguments(parser)
    args = parser.parse_args()
    try:
        if args.every < 1:
            raise UserError("--every must be positive")
        args.harness = harness_of(args)
        return select(args)
    except UserError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2


def select(args: argparse.Namespace) -> int:
    from warehouse_mj_train.export import export_onnx

    harness = args.harness
    out = args.run / "selection.json"
    measured: dict[int, dict] = {}
    if out.exists():
        old = json.loads(out.read_text())
        if old.get("harness") == harness:
            measured = {e["iterations"]: e for e in old["checkpoints"]}
    with tempfile.TemporaryDirectory() as tmp:
        for iterations, path in checkpoints(args.run, args.every):
            if iterations not in measured:
                start = time.perf_counter()
                onnx_path = export_onnx(path, Path(tmp) / f"{path.stem}.onnx")
                entry = {
                    "iterations": iterations,
                    "checkpoint": path.name,
                    **tuning_row(str(onnx_path), harness, args.workers),
                }
                entry["wall_s"] = round(time.perf_counter() - start, 1)
                measured[iterations] = entry
                _write(out, harness, measured)
            print(json.dumps(measured[iterations]), flush=True)
        best = max(measured.values(), key=rank_key)
        onnx_path = export_onnx(args.run / best["checkpoint"], Path(tmp) / "best.onnx")
        staged = args.run / ".best.onnx.tmp"
        shutil.copyfile(onnx_path, staged)
        staged.replace(args.run / "best.onnx")
    _write(out, harness, measured, best)
    print(
        json.dumps(
            {"best": best["checkpoint"], "success_rate": best["success_rate"], "onnx": str(args.run / "best.onnx")}
        )
    )
    return 0


def _write(out: Path, harness: dict, measured: dict[int, dict], best: dict | None = None) -> None:
    entries = [measured[k] for k in sorted(measured)]
    document = {
        "harness": harness,
        "rule": "highest success, then fewer near-misses, then later",
        "checkpoints": entries,
    }
    if best is not None:
        document["best"] = best["checkpoint"]
    write_text_atomic(out, json.dumps(document, indent=1) + "\n")


if __name__ == "__main__":
    raise SystemExit(main())
