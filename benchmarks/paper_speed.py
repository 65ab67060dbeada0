"""Wall time of `pursuit-bn paper` against its ideal (the trial loops of its runs, a shared
prefix counted once, divided by the workers), for one or more worker counts, each in a fresh
output folder so nothing is skipped.

    python benchmarks/paper_speed.py [--seeds N] [--trials T] [--workers 1 2] [--keep DIR]
        [--step-by-step]
    python benchmarks/paper_speed.py --baseline REV [--seeds N] [--repeats R] [--workers W]
        [--set KEY=VALUE ...]

``--step-by-step`` also runs the command with ``run_trial``'s step-by-step loop
(``segments=False``) in every process, its workers included (a ``sitecustomize`` on
``PYTHONPATH`` sets the default; nothing of the project changes), and prints the two wall
times and their ratio; the two outputs must be the same bytes, and are compared.

``--baseline REV`` checks out REV (any git revision) into a temporary worktree and runs the
command there and here (``PYTHONPATH`` and the working folder at each tree), alternating which
goes first, ``--repeats`` times (default 5), each in fresh folders; it prints each repeat's
wall times and ratio current / REV, and the median ratio with its spread (min..max), and the
same for the runs' trial loops (``paper_timing.json``'s ``trial_loop_seconds``: the loops alone,
without the job schedule, the start-up and the report). The data
files of the two trees are compared (their run folders' names carry the code's fingerprint,
so the comparison pairs them by task, method and seed). A ratio means something only when
both trees do the same work: both get the same ``--set`` keys, by default
``sim.sensor_layout="split"`` (the default of every commit before ``other16`` became it; the
only default whose value changed since 5bec03f), and the comparison says whether every data
file of every run is the same bytes ("same data files: True"); give other keys with ``--set``
(then the default one is not added) for another baseline.
"""

from __future__ import annotations

import argparse
import filecmp
import json
import os
import re
import statistics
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


#: ``--baseline``'s keys when none are given: the world of every commit before the default
#: sensor layout became ``other16``.
BASELINE_SETS = ['sim.sensor_layout="split"']


def measure(seeds: int, trials: int, workers: int, out: Path,
            step_by_step: bool = False, root: Path = ROOT,
            sets: tuple[str, ...] = ()) -> dict[str, float]:
    """Run the command once into ``out`` with the code of ``root`` (and ``--set`` each of
    ``sets``); its timings and the process's wall time."""
    argv = [sys.executable, "-m", "experiments.cli", "paper", "--seeds", str(seeds),
            "--trials", str(trials), "--workers", str(workers), "--quiet", "--out", str(out)]
    for key in sets:
        argv += ["--set", key]
    path = [str(root)]  # that tree's code, whatever the installed package points at
    if step_by_step:
        site = out.parent / f"{out.name}-site"
        site.mkdir(parents=True, exist_ok=True)
        (site / "sitecustomize.py").write_text(STEP_BY_STEP)
        path.insert(0, str(site))
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(path)}
    start = time.perf_counter()
    subprocess.run(argv, cwd=root, check=True, stdout=subprocess.DEVNULL, env=env)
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
    parser.add_argument("--baseline", metavar="REV",
                        help="time the command here against git revision REV, interleaved")
    parser.add_argument("--repeats", type=int, default=5, help="with --baseline: repeats")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                        dest="sets", help="a config key for the command (repeatable); with "
                        f"--baseline, given to both trees (default: {BASELINE_SETS[0]}, so "
                        "that both play the same world)")
    args = parser.parse_args()
    if args.baseline:
        compare_with(args.baseline, args.seeds, args.trials, args.workers[-1], args.repeats,
                     tuple(args.sets or BASELINE_SETS))
        return
    sets = tuple(args.sets)
    base = args.keep or Path(tempfile.mkdtemp(prefix="paper_speed_"))
    results = {}
    for workers in args.workers:
        out = base / f"w{workers}"
        t = measure(args.seeds, args.trials, workers, out, sets=sets)
        results[workers] = t
        print(f"--seeds {args.seeds} --trials {args.trials} --workers {workers}: command "
              f"{t['command_seconds']:.1f} s (runs {t['wall_seconds']:.1f} s, report "
              f"{t['report_seconds']:.1f} s); trial loops {t['trial_loop_seconds']:.1f} s, "
              f"ideal {t['ideal_seconds']:.1f} s, runs over ideal {100 * t['overhead']:+.1f}%, "
              f"longest job {t['longest_job_seconds']:.1f} s", flush=True)
    if args.step_by_step:
        workers = args.workers[-1]
        out = base / f"w{workers}-step-by-step"
        t = measure(args.seeds, args.trials, workers, out, step_by_step=True, sets=sets)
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


def compare_with(rev: str, seeds: int, trials: int, workers: int, repeats: int,
                 sets: tuple[str, ...]) -> None:
    """The command here and at ``rev`` (a temporary worktree), alternating, ``repeats``
    times, both with ``--set`` each of ``sets``; the ratios of the command's wall times."""
    with tempfile.TemporaryDirectory(prefix="paper-speed-") as tmp:
        old = Path(tmp) / "baseline"
        subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", "--quiet",
                        str(old), rev], check=True)
        try:
            trees = {"current": ROOT, rev: old}
            ratios, times = [], {name: [] for name in trees}
            loops: dict[str, list[float]] = {name: [] for name in trees}
            same = True
            for r in range(repeats):
                names = list(trees) if r % 2 == 0 else list(reversed(trees))
                got = {}
                for name in names:
                    out = Path(tmp) / f"r{r}-{'old' if name == rev else 'new'}"
                    timing = measure(seeds, trials, workers, out, root=trees[name], sets=sets)
                    got[name] = timing["command_seconds"]
                    times[name].append(got[name])
                    loops[name].append(timing["trial_loop_seconds"])
                same = same and _same_data(Path(tmp) / f"r{r}-new", Path(tmp) / f"r{r}-old")
                ratios.append(got["current"] / got[rev])
                print(f"  repeat {r + 1}/{repeats}: current {got['current']:.1f} s, {rev} "
                      f"{got[rev]:.1f} s, ratio {ratios[-1]:.3f}", file=sys.stderr, flush=True)
        finally:
            subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force", str(old)],
                           check=False)
    setting = "".join(f" --set {key}" for key in sets)
    print(f"pursuit-bn paper --seeds {seeds} --trials {trials} --workers {workers}{setting}, "
          f"{repeats} interleaved repeats: current {statistics.median(times['current']):.1f} s, "
          f"{rev} {statistics.median(times[rev]):.1f} s (medians); ratio current / {rev} "
          f"{statistics.median(ratios):.3f} (spread {min(ratios):.3f}..{max(ratios):.3f})")
    loop_ratios = [a / b for a, b in zip(loops["current"], loops[rev], strict=True)]
    print(f"trial loops (CPU seconds summed over the runs, paper_timing.json): current "
          f"{statistics.median(loops['current']):.1f} s, {rev} {statistics.median(loops[rev]):.1f}"
          f" s (medians); ratio {statistics.median(loop_ratios):.3f} (spread "
          f"{min(loop_ratios):.3f}..{max(loop_ratios):.3f})")
    print("same data files:", same)


def _same_data(a: Path, b: Path) -> bool:
    """Whether two outputs' run folders (paired by name without the fingerprint) hold the
    same data files, byte for byte."""
    def runs(root: Path) -> dict[str, Path]:
        return {re.sub(r"-[0-9a-f]{10}$", "", p.parent.name): p.parent
                for p in root.rglob("trials.csv")}

    ra, rb = runs(a), runs(b)
    data = ("trials.csv", "strengths.csv", "samples.csv")
    return bool(ra) and ra.keys() == rb.keys() and all(
        filecmp.cmp(ra[k] / n, rb[k] / n, shallow=False)
        for k in ra for n in data if (ra[k] / n).exists())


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
