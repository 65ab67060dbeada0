"""The baseline ladder's tables (docs/worlds.md) from its run folders: one folder per scenario
under LADDER (``LADDER/<scenario>/<task>-<method>-s<seed>-<hash>/``), as the commands in
docs/worlds.md make them.

    python docs/worlds_table.py /work/ladder            # rewrites docs/worlds.md's tables
    python docs/worlds_table.py /work/ladder --print    # prints them instead
    python docs/worlds_table.py study-ladder ladder-extra --print   # several folders' rows

It reads only run.json of complete folders (those with manifest.json, written last), so it
does not depend on the package's layout. It writes docs/worlds/sets.csv (one flat row per
scenario, task, learner, seed and set) and the region of docs/worlds.md between the
``ladder:begin`` and ``ladder:end`` markers. A run with the network (a ``+bn`` method) is
refused: the ladder is measured on baselines only (issue 27).
"""

from __future__ import annotations

import argparse
import csv
import io
import json
import statistics
import sys
from collections import defaultdict
from pathlib import Path
from typing import Any

DOCS = Path(__file__).resolve().parent
#: The rungs in the order the ladder lists them (others follow, sorted).
ORDER = ("paper", "literal-flee", "short-sight", "low-energy", "random-starts", "corridor",
         "rooms", "shared-room", "cluttered")
LEARNERS = ("ps", "q", "sarsa")
BEGIN, END = "<!-- ladder:begin -->", "<!-- ladder:end -->"

Key = tuple[str, str, str]  # scenario, task, learner


def read_runs(ladder: Path) -> dict[Key, list[dict[str, Any]]]:
    """run.json of every complete run folder, by (scenario, task, learner), seeds sorted."""
    runs: dict[Key, list[dict[str, Any]]] = defaultdict(list)
    for info_file in sorted(ladder.glob("*/*/run.json")):
        folder = info_file.parent
        if folder.name.startswith(".") or not (folder / "manifest.json").exists():
            continue
        info = json.loads(info_file.read_text())
        exp = info["config"]["experiment"]
        if "+" in exp["method"]:
            sys.exit(f"{folder}: a run with the network ({exp['method']}); the ladder holds "
                     "baselines only")
        runs[(folder.parent.name, exp["task"], exp["method"])].append(info)
    for infos in runs.values():
        infos.sort(key=lambda i: i["seed"])
    return runs


def _mean(values: list[float | None]) -> float | None:
    present = [v for v in values if v is not None]
    return statistics.fmean(present) if present else None


def _cell(value: float | None, digits: int) -> str:
    return "" if value is None else f"{value:.{digits}f}"


def _half(info: dict[str, Any], second: bool) -> tuple[float, float | None]:
    """Success rate and mean steps of the successes over a half (split at improve_at)."""
    split = info["improve_at"]
    sets = [s for s in info["sets"]
            if ((s["set"] - 1) * s["trials"] >= split) == second]
    trials = sum(s["trials"] for s in sets)
    wins = sum(s["success_rate"] * s["trials"] for s in sets)
    steps = sum((s["mean_steps_success"] or 0.0) * s["success_rate"] * s["trials"]
                for s in sets)
    return wins / trials, (steps / wins if wins else None)


def _order(runs: dict[Key, list[dict[str, Any]]]) -> list[tuple[str, str]]:
    rungs = {(s, t) for s, t, _ in runs}
    rank = {name: i for i, name in enumerate(ORDER)}
    return sorted(rungs, key=lambda st: (rank.get(st[0], len(ORDER)), st[0], st[1]))


def summary_table(runs: dict[Key, list[dict[str, Any]]]) -> str:
    """One row per scenario x task: each learner's success over trials 1-1000 and 1001-2000
    and the steps of its successes after 1000 (means over seeds), ps's shadow edges at R."""
    head = ["scenario", "task", "seeds " + "/".join(LEARNERS)]
    for learner in LEARNERS:
        head += [f"{learner} 1st", f"{learner} 2nd", f"{learner} steps 2nd"]
    head += ["ps shadow edges at R (per seed)"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for scenario, task in _order(runs):
        seeds = [len(runs.get((scenario, task, m), [])) for m in LEARNERS]
        row = [scenario, task, "/".join(str(n) for n in seeds)]
        for learner in LEARNERS:
            infos = runs.get((scenario, task, learner), [])
            first = _mean([_half(i, False)[0] for i in infos])
            second = _mean([_half(i, True)[0] for i in infos])
            steps = _mean([_half(i, True)[1] for i in infos])
            row += [_cell(first, 2), _cell(second, 2), _cell(steps, 0)]
        shadow = [i["shadow_bn"]["edges_at_r"] for i in runs.get((scenario, task, "ps"), [])
                  if "shadow_bn" in i]
        row.append(" ".join(str(e) for e in shadow))
        lines.append("| " + " | ".join(row) + " |")
    return "\n".join(lines)


def sets_table(runs: dict[Key, list[dict[str, Any]]], field: str, digits: int) -> str:
    """One row per scenario x task x learner: ``field`` per 100-trial set, mean over seeds
    (a set's step mean over the seeds that had a success in it)."""
    count = max(len(i["sets"]) for infos in runs.values() for i in infos)
    head = ["scenario", "task", "learner", *(str(k) for k in range(1, count + 1))]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for scenario, task in _order(runs):
        for learner in LEARNERS:
            infos = runs.get((scenario, task, learner))
            if not infos:
                continue
            cells = [_cell(_mean([i["sets"][k][field] if k < len(i["sets"]) else None
                                  for i in infos]), digits) for k in range(count)]
            lines.append("| " + " | ".join([scenario, task, learner, *cells]) + " |")
    return "\n".join(lines)


def sets_csv(runs: dict[Key, list[dict[str, Any]]]) -> str:
    """Flat rows: scenario, task, learner, seed, set, success rate, steps."""
    out = io.StringIO()
    writer = csv.writer(out, lineterminator="\n")
    writer.writerow(["scenario", "task", "learner", "seed", "set", "success_rate",
                     "mean_steps_success", "mean_steps_all"])
    for (scenario, task, learner), infos in sorted(runs.items()):
        for info in infos:
            for s in info["sets"]:
                writer.writerow([scenario, task, learner, info["seed"], s["set"],
                                 s["success_rate"], "" if s["mean_steps_success"] is None
                                 else s["mean_steps_success"], s["mean_steps_all"]])
    return out.getvalue()


def tables(runs: dict[Key, list[dict[str, Any]]]) -> str:
    """The Markdown of docs/worlds.md's generated region."""
    return "\n\n".join([
        "Generated by `python docs/worlds_table.py /work/ladder` (do not edit by hand).",
        "**The ladder.** Success rate over trials 1-1000 (1st) and 1001-2000 (2nd) and the "
        "mean steps of the successful trials over 1001-2000, means over the seeds (the "
        "seeds column: complete runs per learner); ps's shadow network's edges at R, per seed.",
        summary_table(runs),
        "**Success per 100-trial set**, mean over the seeds.",
        sets_table(runs, "success_rate", 2),
        "**Mean steps of the successful trials per set**, mean over the seeds that had one.",
        sets_table(runs, "mean_steps_success", 0),
    ])


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("ladder", type=Path, nargs="+",
                        help="the folder of scenario folders (several: their rows together)")
    parser.add_argument("--print", action="store_true", help="print, do not write")
    args = parser.parse_args(argv)
    runs: dict[Key, list[dict[str, Any]]] = {}
    for ladder in args.ladder:
        for key, infos in read_runs(ladder).items():
            if key in runs:
                sys.exit(f"{ladder}: {' '.join(key)} is in an earlier folder too; give each "
                         "row's folder once")
            runs[key] = infos
    if not runs:
        sys.exit(f"{' '.join(map(str, args.ladder))}: no complete run folders")
    text = tables(runs)
    if args.print:
        print(text)
        return 0
    (DOCS / "worlds").mkdir(exist_ok=True)
    (DOCS / "worlds" / "sets.csv").write_text(sets_csv(runs))
    doc = DOCS / "worlds.md"
    before, _, rest = doc.read_text().partition(BEGIN)
    _, _, after = rest.partition(END)
    doc.write_text(f"{before}{BEGIN}\n{text}\n{END}{after}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
