"""Stages 2 and 3 of docs/preregistration-study.md from the re-measured ladder's run folders
(baselines only): which rows qualify, the three rungs, and per member of the family its
margin, planning SD and the seeds its power asks for; then N under the caps.

    python docs/study/rungs.py study-ladder [--variant study-ladder-half-energy ...]

A ladder holds one sweep folder per scenario (``LADDER/<scenario>/<run folders>``, as
docs/study/ladder.sh makes them); a variant's ladder names its rows ``<scenario>+<its folder's
name>``. Reads run.json, trials.csv and timing.json of complete folders (those with
manifest.json, written last); a ``+bn`` run is refused.
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import statistics
import sys
from collections import defaultdict
from dataclasses import dataclass
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))  # this checkout first

from experiments.power import power_helps, power_no_effect, seeds_needed
from experiments.util.atomic import write_atomic

ROOT = Path(__file__).resolve().parents[2]

LEARNERS = ("ps", "q", "sarsa")
#: The candidates' order (the ranking's tie-break): docs/preregistration-study.md, stage 2.
CANDIDATES = ("literal-flee", "short-sight", "low-energy", "random-starts", "corridor",
              "cluttered")
IMPROVE_AT = (500, 1000)
WINDOW = 200
TRIALS = 2000
#: The band, and the once-widened band (stage 2's last fallback).
BANDS = ((0.2, 0.8), (0.1, 0.9))
RUNGS = 3
MAX_VARIANTS = 6
ALPHA = 0.05
RELATIVE, FLOOR = 0.2, 0.05
MAX_SEEDS, MAX_HOURS, CORES = 100, 6.0, 2
#: Trials per seed of one rung x learner: the baseline and a +bn run from each improve_at.
TRIALS_PER_SEED = TRIALS + sum(TRIALS - at for at in IMPROVE_AT)
REGISTERED = [ROOT / "docs" / "prereg" / "differences.csv",
              ROOT / "docs" / "prereg" / "differences-2.csv"]

Row = tuple[str, str]  # scenario (or scenario+variant), task


@dataclass
class Runs:
    """One row x learner's baseline runs: per seed the successes of every trial (0/1) and
    the trial loop's seconds."""

    wins: dict[int, list[int]]
    seconds: dict[int, float]
    e_ca0: float = 0.0  # the runs' energy (what a stage-2 variant changes)

    def rate(self, first: int, last: int) -> list[float]:
        """Per seed, the success rate over trials first..last (1-based, inclusive)."""
        return [statistics.fmean(w[first - 1:last]) for _, w in sorted(self.wins.items())]


def read_ladder(ladder: Path, variant: str = "") -> dict[tuple[Row, str], Runs]:
    """Every complete run folder's trials, by (row, learner); a variant's rows are named
    ``<scenario>+<variant>``."""
    suffix = f"+{variant}" if variant else ""
    found: dict[tuple[Row, str], Runs] = defaultdict(lambda: Runs({}, {}))
    for info_file in sorted(ladder.glob("*/*/run.json")):
        folder = info_file.parent
        if not (folder / "manifest.json").exists():
            continue
        info = json.loads(info_file.read_text())
        exp = info["config"]["experiment"]
        if "+" in exp["method"]:
            sys.exit(f"{folder}: a run with the network ({exp['method']}); stages 2 and 3 "
                     "read baselines only")
        with (folder / "trials.csv").open(newline="") as f:
            wins = [int(r["success"]) for r in csv.DictReader(f)]
        runs = found[((folder.parent.name + suffix, exp["task"]), exp["method"])]
        runs.wins[info["seed"]] = wins
        runs.e_ca0 = info["config"]["sim"]["e_ca0"]
        runs.seconds[info["seed"]] = json.loads(
            (folder / "timing.json").read_text())["trial_loop_seconds"]
    return dict(found)


def set_before(at: int) -> tuple[int, int]:
    """The trials of the set of 100 before an improvement at ``at``."""
    return at - 99, at


def windows(at: int) -> list[tuple[str, int, int]]:
    """W1 (the WINDOW trials after the improvement) and W2 (the rest of the run)."""
    return [("W1", at + 1, at + WINDOW), ("W2", at + WINDOW + 1, TRIALS)]


def qualification(data: dict[tuple[Row, str], Runs]) -> list[tuple[Row, dict, float, int]]:
    """Per row: each learner's mean success in the set before each improvement, the row's
    score (the largest |s - 0.5|) and its tier: 0 inside the band, 1 inside the widened
    band only, 2 outside both."""
    out = []
    for row in sorted({r for r, _ in data}, key=order):
        cells = {}
        for learner in LEARNERS:
            runs = data.get((row, learner))
            for at in IMPROVE_AT:
                cells[learner, at] = (statistics.fmean(runs.rate(*set_before(at)))
                                      if runs else math.nan)
        tier = next((i for i, (low, high) in enumerate(BANDS)
                     if all(low <= s <= high for s in cells.values())), len(BANDS))
        out.append((row, cells, max(abs(s - 0.5) for s in cells.values()), tier))
    return out


def order(row: Row) -> tuple[int, str, str]:
    scenario = row[0].split("+")[0]
    return (CANDIDATES.index(scenario) if scenario in CANDIDATES else len(CANDIDATES),
            row[0], row[1])


def choose_rungs(table: list[tuple[Row, dict, float, int]], widen: bool) -> list[Row]:
    """The first RUNGS qualifying rows (by tier, then score, then the candidates' order), at
    most one per scenario unless fewer scenarios qualify."""
    ranked = [t[0] for t in sorted((t for t in table if t[3] <= int(widen)),
                                   key=lambda t: (t[3], t[2], order(t[0])))]
    chosen: list[Row] = []
    for row in ranked:
        if row[0].split("+")[0] not in {r[0].split("+")[0] for r in chosen}:
            chosen.append(row)
    chosen += [row for row in ranked if row not in chosen]
    return chosen[:RUNGS]


def variants_asked(table: list[tuple[Row, dict, float, int]]) -> list[str]:
    """Stage 2's variants: a harder one (``sim.e_ca0`` halved) for a row failing only above
    the band, an easier one (doubled) for a row failing only below it; at most six, of the
    rows with the smallest score."""
    low, high = BANDS[0]
    asked = []
    for (scenario, task), cells, _, tier in sorted(table, key=lambda t: (t[2], order(t[0]))):
        if tier == 0 or "+" in scenario:
            continue
        failing = [s for s in cells.values() if not low <= s <= high]
        if all(s > high for s in failing):
            asked.append(f"{scenario} ({task}): harder, sim.e_ca0 halved")
        elif all(s < low for s in failing):
            asked.append(f"{scenario} ({task}): easier, sim.e_ca0 doubled")
    return asked[:MAX_VARIANTS]


def registered_floor() -> float:
    """F: the largest per-seed SD of the paired differences in the registered tests."""
    members: dict[tuple[str, str], list[float]] = defaultdict(list)
    for path in REGISTERED:
        with path.open(newline="") as f:
            for r in csv.DictReader(f):
                members[path.name, r["member"]].append(float(r["difference"]))
    return max(statistics.stdev(d) for d in members.values())


def seeds_table(data: dict[tuple[Row, str], Runs], rungs: list[Row]) -> int:
    """Stage 3: per member its b, margin, planning SD and the seeds its power asks for; then
    N under the caps (returned), and the power each member reaches at N if a cap binds."""
    floor = registered_floor()
    members = []
    for row in rungs:
        for learner in LEARNERS:
            runs = data[row, learner]
            for at in IMPROVE_AT:
                b = statistics.fmean(runs.rate(*set_before(at)))
                delta = max(FLOOR, RELATIVE * (1 - b))
                for name, first, last in windows(at):
                    s = statistics.stdev(runs.rate(first, last))
                    sd = max(1.25 * math.sqrt(2) * s, floor)
                    members.append((row, learner, at, name, b, delta, s, sd))
    level = ALPHA / len(members)
    print(f"\nF = {floor:.4f}; m = {len(members)}; level = {ALPHA} / {len(members)}\n")
    print("| rung | task | learner | improve_at | window | b | delta | s | planning SD "
          "| seeds helps / no effect |")
    print("|" + "---|" * 10)
    need = 1
    for (scenario, task), learner, at, name, b, delta, s, sd in members:
        n = seeds_needed(sd, delta, level)
        need = max(need, *n)
        print(f"| {scenario} | {task} | {learner} | {at} | {name} | {b:.3f} | {delta:.3f} "
              f"| {s:.4f} | {sd:.4f} | {n[0]} / {n[1]} |")
    per_seed = sum(statistics.fmean(data[row, m].seconds.values()) * TRIALS_PER_SEED / TRIALS
                   for row in rungs for m in LEARNERS)
    by_time = int(MAX_HOURS * 3600 * CORES // per_seed)
    n_final = min(need, MAX_SEEDS, by_time)
    print(f"\nseeds asked by the power: {need}; caps: {MAX_SEEDS} seeds, {by_time} seeds in "
          f"{MAX_HOURS:g} h on {CORES} cores ({per_seed:.0f} core-s per seed)")
    print(f"N = {n_final} (seeds 1000-{1000 + n_final - 1}); estimated wall time "
          f"{n_final * per_seed / CORES / 3600:.1f} h")
    if n_final < need:
        print("\ndeclared power at N (helps / no effect):")
        for (scenario, task), learner, at, name, _, delta, _, sd in members:
            print(f"- {scenario} ({task}) {learner} {at} {name}: "
                  f"{power_helps(n_final, sd, delta, level):.2f} / "
                  f"{power_no_effect(n_final, sd, delta, level):.2f}")
    return n_final


def study_file(data: dict[tuple[Row, str], Runs], rungs: list[Row], seeds: int) -> str:
    """The study file of docs/preregistration-study.md's stage 3 for ``pursuit-bn study``
    (docs/study-command.md): the rungs with their registered b, the learners, the design."""
    lines = [
        "# The study registered in docs/preregistration-study.md, written by",
        "# `python docs/study/rungs.py LADDER --write docs/study/study.toml` from stage 2's",
        "# baselines. Run: pursuit-bn study docs/study/study.toml --out study",
        f"trials = {TRIALS}",
        f"seeds = {seeds}",
        "seed_start = 1000",
        f"improve_at = [{', '.join(str(at) for at in IMPROVE_AT)}]",
        f"window = {WINDOW}",
        'config = "learners.toml"   # stage 1\'s hyperparameters of q and sarsa',
        "",
        "[margin]",
        f"relative = {RELATIVE}",
        f"floor = {FLOOR}",
    ]
    for learner in LEARNERS:
        lines += ["", "[[learner]]", f'method = "{learner}"']
    for row in rungs:
        def registered(learner: str, row: Row = row) -> str:
            values = [statistics.fmean(data[row, learner].rate(*set_before(at)))
                      for at in IMPROVE_AT]
            return f"{learner} = [{', '.join(f'{v:.3f}' for v in values)}]"

        b = ", ".join(registered(m) for m in LEARNERS)
        lines += ["", "[[rung]]", f'scenario = "{row[0].split("+")[0]}"', f'task = "{row[1]}"']
        if "+" in row[0]:  # a stage-2 variant: its scenario with another energy
            lines.append(f'set = {{ "sim.e_ca0" = {data[row, LEARNERS[0]].e_ca0!r} }}')
        lines.append(f"baseline = {{ {b} }}")
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("ladder", type=Path, help="the re-measured ladder's folder")
    parser.add_argument("--variant", type=Path, action="append", default=[],
                        help="a variant's ladder folder (stage 2's one round of variants)")
    parser.add_argument("--widen", action="store_true",
                        help="stage 2's last fallback: the widened band (after the variants)")
    parser.add_argument("--write", type=Path, metavar="STUDY.toml",
                        help="also write the study file of the rungs and seeds found")
    args = parser.parse_args(argv)
    data = read_ladder(args.ladder)
    for ladder in args.variant:
        data.update(read_ladder(ladder, ladder.name))
    if not data:
        sys.exit("no complete run folders")
    table = qualification(data)
    head = [f"{m} set {at // 100}" for m in LEARNERS for at in IMPROVE_AT]
    print("| row | task | seeds | " + " | ".join(head) + " | max abs(s - 0.5) | band |")
    print("|" + "---|" * (len(head) + 5))
    bands = [f"[{low:g}, {high:g}]" for low, high in BANDS] + ["no"]
    for (scenario, task), cells, score, tier in table:
        seeds = "/".join(str(len(data[(scenario, task), m].wins)) if ((scenario, task), m)
                         in data else "0" for m in LEARNERS)
        values = " | ".join(f"{cells[m, at]:.3f}" for m in LEARNERS for at in IMPROVE_AT)
        print(f"| {scenario} | {task} | {seeds} | {values} | {score:.3f} | {bands[tier]} |")
    rungs = choose_rungs(table, args.widen)
    print(f"\nrungs: {', '.join(f'{s} ({t})' for s, t in rungs) or 'none'}")
    if len(rungs) < RUNGS and not args.variant and not args.widen:
        print("fewer than 3: stage 2's variants, to measure before --widen:")
        print("\n".join(f"- {v}" for v in variants_asked(table)) or "- none")
    if not rungs:
        return 0
    seeds = seeds_table(data, rungs)
    if args.write:
        write_atomic(args.write, study_file(data, rungs, seeds))
        print(f"\nwrote {args.write}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
