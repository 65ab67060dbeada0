"""Wall time of `pursuit-bn paper` against its ideal (the trial loops of its runs, a shared
prefix counted once, divided by the workers), for one or more worker counts, each in a fresh
output folder so nothing is skipped.

    python benchmarks/paper_speed.py [--seeds N] [--trials T] [--workers 1 2] [--keep DIR]
        [--step-by-step]

``--step-by-step`` also runs the command with ``run_trial``'s step-by-step loop
(``segments=False``) in every process, its workers included (a ``sitecustomize`` on
``PYTHONPATH`` sets the default; nothing of the project changes), and prints the two wall
times and their ratio; the two outputs must be the same bytes, and are compared.
"""

from __future__ import annotations

import argparse
import filecmp
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


#: Imported by every Python process started with its folder on PYTHONPATH (site's rule).
STEP_BY_STEP = """import sim.trial
sim.trial.run_trial.__kwdefaults__["segments"] = False
"""


def measure(seeds: int, trials: int, workers: int, out: Path,
            step_by_step: bool = False) -> dict[str, float]:
    """Run the command once into ``out``; its timings and the process's wall time."""
    argv = [sys.executable, "-m", "experiments.cli", "paper", "--seeds", str(seeds),
            "--trials", str(trials), "--workers", str(workers), "--quiet", "--out", str(out)]
    path = [str(ROOT)]  # this checkout's code, whatever the installed package points at
    if step_by_step:
        site = out.parent / f"{out.name}-site"
        site.mkdir(parents=True, exist_ok=True)
        (site / "sitecustomize.py").write_text(STEP_BY_STEP)
        path.insert(0, str(site))
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(path)}
    start = time.perf_counter()
    subprocess.run(argv, cwd=ROOT, check=True, stdout=subprocess.DEVNULL, env=env)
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
    parser.add_argument("--step-by-step", action="store_true",
                        help="also time the step-by-step loop (segments=False) and compare")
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
    if args.step_by_step:
        workers = args.workers[-1]
        out = base / f"w{workers}-step-by-step"
        t = measure(args.seeds, args.trials, workers, out, step_by_step=True)
        segments = results[workers]
        print(f"step by step, --workers {workers}: command {t['command_seconds']:.1f} s (runs "
              f"{t['wall_seconds']:.1f} s); trial loops {t['trial_loop_seconds']:.1f} s; "
              f"segments / step by step (command): "
              f"{segments['command_seconds'] / t['command_seconds']:.2f}", flush=True)
        print("same outputs:", _same_tree(base / f"w{workers}", out))
    if 1 in results and len(results) > 1:
        one = results[1]["wall_seconds"]
        for workers, t in results.items():
            if workers != 1:
                print(f"speed-up of {workers} workers over 1 (runs): "
                      f"{one / t['wall_seconds']:.2f}x")
    if args.keep is None:
        import shutil

        shutil.rmtree(base, ignore_errors=True)


def _same_tree(a: Path, b: Path) -> bool:
    """Whether two output folders hold the same files with the same bytes (timing files and
    the report and the manifests, which quote wall times or their digests, aside)."""
    names = _files(a)
    return names == _files(b) and all(filecmp.cmp(a / n, b / n, shallow=False) for n in names)


def _files(root: Path) -> set[Path]:
    skip = {"paper_timing.json", "timing.json", "report.md", "report.html", "manifest.json"}
    return {p.relative_to(root) for p in root.rglob("*") if p.is_file() and p.name not in skip}


if __name__ == "__main__":
    main()
