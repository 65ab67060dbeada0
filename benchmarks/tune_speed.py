"""Tuning overhead of ``pursuit-bn tune`` (issue 14): a study of POINTS points x SEEDS seeds x
TRIALS trials, ``--no-prune``, on WORKERS local workers; the overhead is
(wall x workers - sum of the runs' trial loops) / sum of the trial loops, the trial loops read
from the runs' timing.json, figures excluded. Then the same study with pruning on: how much
its total trial-loop time (pruned runs' partial loops included) falls.

    python benchmarks/tune_speed.py                      # 30 points x 2 seeds x 600 trials
    python benchmarks/tune_speed.py --points 10 --trials 300

Only ps runs (the pre-registration rule). The machine's other load shows in the wall time:
run it on a quiet machine, and more than once."""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

SPACE = """\
[sim.vr]
low = 60.0
high = 200.0

[sim.e_run]
low = 1.5
high = 4.0

[sim.hold_limit]
low = 5
high = 60
"""


def study(out: Path, args: argparse.Namespace, prune: bool) -> dict[str, float]:
    """Run one study into ``out/study`` as a command (no figures); its timings."""
    out.mkdir(parents=True)
    (out / "space.toml").write_text(SPACE)
    argv = [sys.executable, "-m", "experiments.cli", "tune", "--space", str(out / "space.toml"),
            "--objective", "success", "--budget", str(args.points), "--seeds", str(args.seeds),
            "--trials", str(args.trials), "--task", args.task, "--method", "ps",
            "--workers", str(args.workers), "--no-figures", "--quiet",
            "--out", str(out / "study"), *([] if prune else ["--no-prune"])]
    start = time.perf_counter()
    subprocess.run(argv, cwd=ROOT, check=True, stdout=subprocess.DEVNULL)
    wall = time.perf_counter() - start
    timing = json.loads((out / "study" / "timing.json").read_text())
    stored = sum(json.loads(p.read_text())["trial_loop_seconds"]
                 for p in (out / "study" / "points").glob("*/*/timing.json"))
    return {"wall": wall, "study_wall": timing["wall_seconds"], "stored_loops": stored,
            "all_loops": timing["trial_loop_seconds"], "runs": timing["runs_computed"],
            "trials": timing["trials_run"]}


def _overhead(wall: float, workers: int, loops: float) -> str:
    return f"{100 * (wall * workers - loops) / loops:.1f}%"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--points", type=int, default=30)
    parser.add_argument("--seeds", type=int, default=2)
    parser.add_argument("--trials", type=int, default=600)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--task", default="a")
    parser.add_argument("--no-pruned-study", action="store_true",
                        help="only the --no-prune study")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        plain = study(Path(tmp) / "no-prune", args, prune=False)
        loops = plain["stored_loops"]
        print(f"{args.points} points x {args.seeds} seeds x {args.trials} trials, task "
              f"{args.task}, {args.workers} workers, --no-prune: {plain['runs']:.0f} runs, "
              f"trial loops {loops:.1f} s; command wall {plain['wall']:.1f} s, overhead "
              f"{_overhead(plain['wall'], args.workers, loops)} (the study alone, without "
              f"the interpreter's start and imports: wall {plain['study_wall']:.1f} s, "
              f"{_overhead(plain['study_wall'], args.workers, loops)})")
        if args.no_pruned_study:
            return
        pruned = study(Path(tmp) / "prune", args, prune=True)
        saved = 1 - pruned["all_loops"] / loops
        print(f"with pruning: {pruned['runs']:.0f} runs complete, the rest pruned; trials run "
              f"{pruned['trials']:.0f} of {plain['trials']:.0f} "
              f"({100 * (1 - pruned['trials'] / plain['trials']):.0f}% fewer); trial loops "
              f"{pruned['all_loops']:.1f} s (pruned runs' partial loops included), "
              f"{100 * saved:.0f}% less; command wall {pruned['wall']:.1f} s")


if __name__ == "__main__":
    main()
