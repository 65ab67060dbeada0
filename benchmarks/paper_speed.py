"""Wall time of `pursuit-bn paper` against its ideal (the trial loops of its runs, a shared
prefix counted once, divided by the workers), for one or more worker counts, each in a fresh
output folder so nothing is skipped.

    python benchmarks/paper_speed.py [--seeds N] [--trials T] [--workers 1 2] [--keep DIR]
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def measure(seeds: int, trials: int, workers: int, out: Path) -> dict[str, float]:
    """Run the command once into ``out``; its timings and the process's wall time."""
    argv = [sys.executable, "-m", "experiments.cli", "paper", "--seeds", str(seeds),
            "--trials", str(trials), "--workers", str(workers), "--quiet", "--out", str(out)]
    start = time.perf_counter()
    subprocess.run(argv, cwd=ROOT, check=True, stdout=subprocess.DEVNULL)
    total = time.perf_counter() - start
    timing: dict[str, float] = json.loads((out / "paper_timing.json").read_text())
    timing["command_seconds"] = total
    return timing


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=1, help="seeds (default 1)")
    parser.add_argument("--trials", type=int, default=2000, help="trials (default 2000)")
    parser.add_argument("--workers", type=int, nargs="+", default=[2],
                        help="worker counts to compare (default 2)")
    parser.add_argument("--keep", type=Path, help="keep the outputs under this folder")
    args = parser.parse_args()
    base = args.keep or Path(tempfile.mkdtemp(prefix="paper_speed_"))
    results = {}
    for workers in args.workers:
        out = base / f"w{workers}"
        t = measure(args.seeds, args.trials, workers, out)
        results[workers] = t
        print(f"--seeds {args.seeds} --trials {args.trials} --workers {workers}: command "
              f"{t['command_seconds']:.1f} s (runs {t['wall_seconds']:.1f} s, report "
              f"{t['report_seconds']:.1f} s); trial loops {t['trial_loop_seconds']:.1f} s, "
              f"ideal {t['ideal_seconds']:.1f} s, runs over ideal {100 * t['overhead']:+.1f}%, "
              f"longest job {t['longest_job_seconds']:.1f} s", flush=True)
    if 1 in results and len(results) > 1:
        one = results[1]["wall_seconds"]
        for workers, t in results.items():
            if workers != 1:
                print(f"speed-up of {workers} workers over 1 (runs): "
                      f"{one / t['wall_seconds']:.2f}x")
    if args.keep is None:
        import shutil

        shutil.rmtree(base, ignore_errors=True)


if __name__ == "__main__":
    main()
