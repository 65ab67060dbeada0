"""docs/learners.md's calibration rule over the two studies' points.csv files: the grid point
complete in both with the highest mean of the q and sarsa objectives, and those within one
standard error (over seeds) of it, as a Markdown table.

    python docs/calibration/learners_rule.py calib-learners/q/points.csv \
        calib-learners/sarsa/points.csv
"""

from __future__ import annotations

import csv
import math
import statistics
import sys
from pathlib import Path

KEYS = ("learning.temperature", "learning.alpha", "learning.discount",
        "learning.temperature_decay")

Point = tuple[float, ...]


def load(path: Path) -> dict[Point, tuple[str, float, dict[str, float]]]:
    """Each point's state, objective and per-seed objectives."""
    out = {}
    with path.open(newline="") as f:
        for row in csv.DictReader(f):
            seeds = dict(part.split("=") for part in row["seed_values"].split("; ")
                         if part)
            out[tuple(float(row[k]) for k in KEYS)] = (
                row["state"], float(row["value"]) if row["value"] else math.nan,
                {s: float(v) for s, v in seeds.items()})
    return out


def main(q_path: Path, sarsa_path: Path) -> None:
    q, sarsa = load(q_path), load(sarsa_path)
    rows = []
    for point in sorted(set(q) & set(sarsa)):
        (q_state, q_value, q_seeds), (s_state, s_value, s_seeds) = q[point], sarsa[point]
        if q_state == s_state == "complete":
            per_seed = [(q_seeds[s] + s_seeds[s]) / 2 for s in sorted(q_seeds)]
            se = statistics.stdev(per_seed) / math.sqrt(len(per_seed))
            rows.append((statistics.mean(per_seed), se, point, q_value, s_value))
    rows.sort(key=lambda r: -r[0])
    best_mean, best_se = rows[0][0], rows[0][1]
    print(f"{len(q)} points; {len(rows)} complete in both studies (pruned: q "
          f"{sum(s.startswith('pruned') for s, _, _ in q.values())}, sarsa "
          f"{sum(s.startswith('pruned') for s, _, _ in sarsa.values())})\n")
    print("| temperature | alpha | discount | temperature_decay | q | sarsa "
          "| mean ± SE over seeds | |")
    print("|---|---|---|---|---|---|---|---|")
    for i, (mean, se, point, q_value, s_value) in enumerate(rows):
        mark = ("**default**" if i == 0 else
                "tied (within 1 SE)" if mean >= best_mean - best_se else "")
        cells = " | ".join(f"{v:g}" for v in point)
        print(f"| {cells} | {q_value:.4f} | {s_value:.4f} | {mean:.4f} ± {se:.4f} | {mark} |")


if __name__ == "__main__":
    main(Path(sys.argv[1]), Path(sys.argv[2]))
