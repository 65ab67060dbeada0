"""Peak memory (RSS) of `pursuit-bn run` against its number of trials: each run in a fresh
subprocess, short trials (little energy) so that 10^5 of them take a minute or so, for each
method; the growth from the fewest to the most trials is what must stay small (issue 11,
item 13: under 20 MB from 10^3 to 10^5). ``--command evaluate`` measures `evaluate` of one
short run against its episodes (2000 to 60000), ``--command tune`` a TPE study of short
points against its points (10 to 240) (issue 25, item 15: both under 20 MB).

    python benchmarks/memory.py [--trials 1000 10000 100000] [--methods ps ps+bn]
                                [--energy 20] [--limit-mb 20] [--set KEY=VALUE ...]
    python benchmarks/memory.py --command evaluate [--sizes 2000 60000]
    python benchmarks/memory.py --command tune [--sizes 10 240]

Linux/macOS (``os.wait4``'s ``ru_maxrss``: KB on Linux, bytes on macOS).
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def peak_rss_mb(argv: list[str]) -> tuple[float, float]:
    """Run ``argv`` (cwd = the checkout) to its end; its peak RSS in MB and wall seconds."""
    start = time.perf_counter()
    proc = subprocess.Popen(argv, cwd=ROOT, stdout=subprocess.DEVNULL)
    _, status, usage = os.wait4(proc.pid, 0)
    proc.returncode = os.waitstatus_to_exitcode(status)
    if proc.returncode != 0:
        raise SystemExit(f"{' '.join(argv)} failed with exit code {proc.returncode}")
    scale = 1 / 1024 if sys.platform.startswith("linux") else 1 / 1024 ** 2
    return usage.ru_maxrss * scale, time.perf_counter() - start


def _study(command: str, sizes: list[int], energy: float, limit: float) -> bool:
    """evaluate's peak against its episodes, or tune's against its points (``sizes``);
    True when the growth is over ``limit``."""
    peaks = []
    with tempfile.TemporaryDirectory(prefix="memory_") as tmp:
        base = [sys.executable, "-m", "experiments.cli"]
        for size in sizes:
            out = Path(tmp) / f"out{size}"
            if command == "evaluate":
                runs = Path(tmp) / "runs"
                if not runs.exists():
                    subprocess.run([*base, "run", "--task", "a", "--method", "ps", "--trials",
                                    "200", "--set", f"sim.e_ca0={energy}", "--quiet", "--out",
                                    str(runs)], cwd=ROOT, check=True, stdout=subprocess.DEVNULL)
                (folder,) = runs.glob("a-ps-*")
                argv = [*base, "evaluate", str(folder), "--episodes", str(size), "--quiet",
                        "--out", str(out)]
                what = "episodes"
            else:
                space = Path(tmp) / "space.toml"
                space.write_text("[sim.e_run]\nlow = 1.5\nhigh = 4.0\n\n[sim.vr]\nlow = 60.0\n"
                                 "high = 180.0\n")
                argv = [*base, "tune", "--space", str(space), "--budget", str(size), "--seeds",
                        "1", "--trials", "100", "--task", "a", "--workers", "1", "--no-prune",
                        "--no-figures", "--quiet", "--set", f"sim.e_ca0={energy}", "--out",
                        str(out)]
                what = "points"
            peak, seconds = peak_rss_mb(argv)
            peaks.append(peak)
            print(f"{command} {size:>8} {what}: peak RSS {peak:7.1f} MB ({seconds:.0f} s)",
                  flush=True)
    growth = peaks[-1] - peaks[0]
    print(f"{command} growth from {sizes[0]} to {sizes[-1]} {what}: {growth:+.1f} MB "
          f"(limit {limit:.0f} MB)", flush=True)
    return growth > limit


SIZES = {"evaluate": [2000, 60_000], "tune": [10, 240]}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, nargs="+", default=[1000, 10_000, 100_000])
    parser.add_argument("--methods", nargs="+", default=["ps", "ps+bn"])
    parser.add_argument("--energy", type=float, default=20.0,
                        help="sim.e_ca0: the CA's energy, so the trials' length (default 20)")
    parser.add_argument("--set", action="append", default=[], dest="overrides",
                        metavar="KEY=VALUE", help="more config, e.g. experiment.shadow_bn=false")
    parser.add_argument("--limit-mb", type=float, default=20.0,
                        help="the largest growth allowed (default 20 MB); exit 1 above it")
    parser.add_argument("--command", choices=["run", "evaluate", "tune"], default="run",
                        help="what to measure (default run: --trials and --methods)")
    parser.add_argument("--sizes", type=int, nargs="+",
                        help="evaluate's episodes (default 2000 60000) or tune's points "
                             "(default 10 240)")
    args = parser.parse_args()
    if args.command != "run":
        raise SystemExit(1 if _study(args.command, args.sizes or SIZES[args.command],
                                     args.energy, args.limit_mb) else 0)
    failed = False
    for method in args.methods:
        peaks = []
        for trials in args.trials:
            with tempfile.TemporaryDirectory(prefix="memory_") as out:
                argv = [sys.executable, "-m", "experiments.cli", "run", "--task", "a",
                        "--method", method, "--trials", str(trials), "--set",
                        f"sim.e_ca0={args.energy}", "--quiet", "--out", out,
                        *(f"--set={text}" for text in args.overrides)]
                peak, seconds = peak_rss_mb(argv)
            peaks.append(peak)
            print(f"{method:>6} {trials:>8} trials: peak RSS {peak:7.1f} MB ({seconds:.0f} s)",
                  flush=True)
        growth = peaks[-1] - peaks[0]
        failed |= growth > args.limit_mb
        print(f"{method:>6} growth from {args.trials[0]} to {args.trials[-1]} trials: "
              f"{growth:+.1f} MB (limit {args.limit_mb:.0f} MB)", flush=True)
    raise SystemExit(1 if failed else 0)


if __name__ == "__main__":
    main()
