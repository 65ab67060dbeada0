"""The tables of Fidelity III's calibration (docs/calibration-plan-3.md) for
docs/reconstruction.md, from a CSV of every point's cells (docs/calibration/calibration3.csv),
so the tables can be re-derived without rerunning the 720 screening runs; and that CSV from
the plan's `pursuit-bn tune` folders.

    python docs/calibration/calibration3.py                          # the tables, from the CSV
    python docs/calibration/calibration3.py --from-folders calib3    # the CSV, from the studies

A point's cells (every one from its ps runs: no `+bn` run exists in a calibration): PM's
mean steps of the successful trials per half (mean over seeds of each seed's mean), (a)'s
set-10 success, the shadow network's mean edges at R (Table 4), (b)'s success in set 10 and
set 20, the phase breakdown (steps before the first detection and from it to the capture,
per half), and its objective as `tune` computed it (the study's points.csv).

A *reading* is the keys every task shares (layout, run speed, reward-trigger variant); its
screening score is its (a) value plus its best (b) value over the flee variants plus its best
(c) value over the random variants (the plan's stage 1).
"""

from __future__ import annotations

import argparse
import csv
import io
import math
import sys
from collections import defaultdict
from collections.abc import Sequence
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))  # this checkout first

from experiments.config.methods import PS, Task
from experiments.config.paper_reference import PAPER_STEPS
from experiments.report.tables import phase_means
from experiments.run.metrics import after, before, mean_steps_success, success_rate
from experiments.store.rundata import RunData, load_runs
from experiments.util.atomic import write_atomic

CSV = Path(__file__).with_name("calibration3.csv")
SHARED = ["sim.sensor_layout", "sim.run_speed", "sim.detect_trigger", "sim.wall_touch_trigger"]
VARIANT = {"b": ["sim.flee_mode"], "c": ["sim.random_speed", "sim.random_actions"]}
DEFAULTS = {"sim.sensor_layout": "split", "sim.run_speed": "2.0", "sim.detect_trigger": "enter",
            "sim.wall_touch_trigger": "begin", "sim.flee_mode": "away3",
            "sim.random_speed": "ca", "sim.random_actions": "all17"}
CELLS = ["steps_1", "steps_2", "edges", "set10", "set20", "pre_1", "chase_1",
         "pre_2", "chase_2"]
HEADER = ["study", "point", "task", "seeds", "value", "seed_values", *DEFAULTS, *CELLS]


def _mean(values: Sequence[float | None]) -> float | None:
    present = [v for v in values if v is not None]
    return math.fsum(present) / len(present) if present else None


def _set_success(runs: Sequence[RunData], number: int) -> float | None:
    return _mean([success_rate([t for t in r.records
                                if (number - 1) * 100 < t.trial <= number * 100]) for r in runs])


def point_cells(runs: Sequence[RunData]) -> dict[str, float | None]:
    """One point's cells from its runs (one task, several seeds)."""
    cells: dict[str, float | None] = {}
    for half, cut in enumerate((before, after), start=1):
        cells[f"steps_{half}"] = _mean([mean_steps_success(cut(r.records, r.split))
                                        for r in runs])
        phases = [m for r in runs if (m := phase_means(r, half - 1)) is not None]
        cells[f"pre_{half}"] = _mean([m[0] for m in phases])
        cells[f"chase_{half}"] = _mean([m[1] for m in phases])
    cells["set10"], cells["set20"] = _set_success(runs, 10), _set_success(runs, 20)
    cells["edges"] = _mean([float(r.shadow_bn.edges_at_r) if r.shadow_bn else None
                            for r in runs])
    return cells


def _study_tasks(study: Path) -> list[str]:
    """The tasks a study searched (its tune.md says). A point may hold runs of other tasks:
    paper-pm of (b) alone runs (c) at the fixed config for its ē_c."""
    for line in (study / "tune.md").read_text().splitlines():
        if line.startswith("Each point runs task"):
            return line.split(" ", 4)[4].split(" × ")[0].split(", ")
    raise ValueError(f"{study / 'tune.md'}: no 'Each point runs task' line")


def from_folders(root: Path) -> str:
    """The CSV of every complete point of every study folder under ``root``."""
    rows = []
    for study in sorted(p for p in root.iterdir() if (p / "points.csv").is_file()):
        with open(study / "points.csv", newline="") as f:
            points = [p for p in csv.DictReader(f) if p["state"] == "complete"]
        tasks = _study_tasks(study)
        for point in points:
            runs = load_runs(study / "points" / point["point"])
            keys = {k: point.get(k) or DEFAULTS[k] for k in DEFAULTS}
            for task in tasks:
                mine = [r for r in runs if str(r.task) == task]
                cells = point_cells(mine)
                rows.append([study.name, point["point"], str(task), str(len(mine)),
                             point["value"], point["seed_values"], *keys.values(),
                             *("" if cells[c] is None else repr(cells[c]) for c in CELLS)])
    text = io.StringIO()
    writer = csv.writer(text, lineterminator="\n")
    writer.writerow(HEADER)
    writer.writerows(sorted(rows))
    return text.getvalue()


def _steps(value: str, task: str, half: int) -> str:
    if not value:
        return "—"
    paper = PAPER_STEPS[Task(task)][PS][half - 1]
    return f"{float(value):.0f} ({(float(value) - paper) / paper:+.0%})".replace("-", "−")


def _num(value: str, digits: int = 2) -> str:
    return "—" if not value else f"{float(value):.{digits}f}"


def _reading(row: dict[str, str]) -> tuple[str, ...]:
    return tuple(row[k] for k in SHARED)


def _variant(row: dict[str, str]) -> str:
    keys = VARIANT.get(row["task"], [])
    return " ".join(row[k] for k in keys) or "—"


def screening_table(rows: Sequence[dict[str, str]]) -> list[str]:
    """One line per reading, best first: its (a) point and best (b) and (c) variants."""
    best: dict[tuple[str, ...], dict[str, dict[str, str]]] = defaultdict(dict)
    for row in rows:
        held = best[_reading(row)].get(row["task"])
        if held is None or float(row["value"]) < float(held["value"]):
            best[_reading(row)][row["task"]] = row
    scored = sorted((sum(float(t["value"]) for t in tasks.values()), reading, tasks)
                    for reading, tasks in best.items() if len(tasks) == 3)
    lines = ["| layout | run speed | detect | wall touch | (b) flee | (c) random "
             "| (a) 1–10 | (a) 11–20 | (b) 1–10 | (b) 11–20 | (c) 1–10 | (c) 11–20 "
             "| (a) set 10 | edges (a) | edges (b) | edges (c) | (b) set 10 → 20 | score |",
             "|" + "---|" * 18]
    for score, reading, tasks in scored:
        a, b, c = tasks["a"], tasks["b"], tasks["c"]
        cells = [_steps(t[f"steps_{h}"], k, h) for k, t in (("a", a), ("b", b), ("c", c))
                 for h in (1, 2)]
        lines.append("| " + " | ".join([*reading, _variant(b), _variant(c), *cells,
                                        _num(a["set10"]), _num(a["edges"], 1),
                                        _num(b["edges"], 1), _num(c["edges"], 1),
                                        f"{_num(b['set10'])} → {_num(b['set20'])}",
                                        f"{score:.3f}"]) + " |")
    return lines


def _per_seed(row: dict[str, str]) -> tuple[float, float]:
    """The mean and standard error over seeds of a point's objective (tune's per-seed
    values: each seed's runs alone)."""
    values = [float(v.split("=")[1]) for v in row["seed_values"].split("; ")]
    mean = math.fsum(values) / len(values)
    sd = math.sqrt(math.fsum((v - mean) ** 2 for v in values) / (len(values) - 1))
    return mean, sd / math.sqrt(len(values))


def confirmation_table(rows: Sequence[dict[str, str]]) -> list[str]:
    """One line per confirmed reading (a study of one point over the three tasks), lowest
    per-seed mean first, with its (b) and (c) variants and paper-pm's mean ± SE over seeds."""
    studies: dict[str, dict[str, dict[str, str]]] = defaultdict(dict)
    for row in rows:
        studies[row["study"]][row["task"]] = row
    lines = ["| reading | (b) flee | (c) random | (a) 1–10 | (a) 11–20 | (b) 1–10 | (b) 11–20 "
             "| (c) 1–10 | (c) 11–20 | (a) set 10 | edges (a) | edges (b) | edges (c) "
             "| (b) set 10 → 20 | paper-pm (all runs) | paper-pm (per-seed mean ± SE) |",
             "|" + "---|" * 16]
    ranked = sorted(studies.values(), key=lambda t: _per_seed(t["a"])[0])
    for tasks in ranked:
        a, b, c = tasks["a"], tasks["b"], tasks["c"]
        today = " (today's)" if _reading(a) == tuple(DEFAULTS[k] for k in SHARED) else ""
        mean, se = _per_seed(a)
        cells = [_steps(t[f"steps_{h}"], k, h) for k, t in (("a", a), ("b", b), ("c", c))
                 for h in (1, 2)]
        lines.append("| " + " | ".join([", ".join(_reading(a)) + today, _variant(b),
                                        _variant(c), *cells, _num(a["set10"]),
                                        _num(a["edges"], 1), _num(b["edges"], 1),
                                        _num(c["edges"], 1),
                                        f"{_num(b['set10'])} → {_num(b['set20'])}",
                                        f"{float(a['value']):.3f}",
                                        f"{mean:.2f} ± {se:.2f}"]) + " |")
    return lines


def phases_table(rows: Sequence[dict[str, str]], readings: int = 5) -> list[str]:
    """The phase breakdown of today's reading and the best ``readings`` others, per task."""
    lines = ["| layout | run speed | detect | wall touch | task | variant "
             "| before detection 1–10 | detection to capture 1–10 "
             "| before detection 11–20 | detection to capture 11–20 |", "|" + "---|" * 10]
    order = [line.strip("| ").split(" | ")[:4] for line in screening_table(rows)[2:]]
    keep = [tuple(r) for r in order[:readings]]
    today = tuple(DEFAULTS[k] for k in SHARED)
    if today not in keep:
        keep.append(today)
    for reading in keep:
        for task in "abc":
            found = [r for r in rows if r["task"] == task and _reading(r) == reading]
            if found:
                r = min(found, key=lambda r: float(r["value"]))
                lines.append("| " + " | ".join([*reading, f"({task})", _variant(r),
                             *(_num(r[c], 0) for c in ("pre_1", "chase_1", "pre_2",
                                                       "chase_2"))]) + " |")
    return lines


def main(argv: Sequence[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--from-folders", type=Path, metavar="ROOT",
                        help="write the CSV from the plan's tune folders under ROOT")
    args = parser.parse_args(argv)
    if args.from_folders:
        write_atomic(CSV, from_folders(args.from_folders))
        print(f"wrote {CSV}")
        return
    with open(CSV, newline="") as f:
        rows = list(csv.DictReader(f))
    screened = [r for r in rows if not r["study"].startswith("confirm")]
    confirmed = [r for r in rows if r["study"].startswith("confirm")]
    print("\n".join(screening_table(screened)))
    print()
    print("\n".join(phases_table(screened)))
    if confirmed:
        print()
        print("\n".join(confirmation_table(confirmed)))
        print()
        print("\n".join(phases_table(confirmed, readings=len(confirmed))))


if __name__ == "__main__":
    main()
