"""docs/study.md's summary of the study: per member of the family the registered b and Δ, the
mean difference with its 95% t-interval, the verdict (as `pursuit-bn study --table`), and the
observed SD of the per-seed differences beside the planning SD and the power that
docs/preregistration-study.md's stage 3 declared for it.

    python docs/study/summary.py [docs/study/differences.csv] [--study docs/study/study.toml]

The planning figures are read from the registration's stage-3 tables (rows named
``corridor+harder | c | q | 500 | W1``, powers ``- corridor+harder (c) q 500 W1: 0.26 / 0.00``),
matched to the study's members by rung, learner, improve_at and window.
"""

from __future__ import annotations

import argparse
import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from experiments.config.study_file import read_study  # noqa: E402
from experiments.config.study_spec import StudySpec  # noqa: E402
from experiments.report.study_family import read_members  # noqa: E402
from experiments.stats.verdicts import judge_family  # noqa: E402
from experiments.util.text_tables import markdown_table  # noqa: E402

REGISTRATION = ROOT / "docs" / "preregistration-study.md"
#: The registration's names of stage 2's variants (docs/study/rungs.py): a rung with a `set`.
VARIANTS = {"corridor": "corridor+harder", "random-starts": "random-starts+easier"}
PLAN_ROW = re.compile(r"^\| ([\w+-]+) \| ([abc]) \| (\w+) \| (\d+) \| (W[12]) \| [\d.]+ \| "
                      r"[\d.]+ \| [\d.]+ \| ([\d.]+) \|")
POWER_ROW = re.compile(r"^- ([\w+-]+) \(([abc])\) (\w+) (\d+) (W[12]): ([\d.]+) / ([\d.]+)$")

Key = tuple[str, str, str, int, str]


def planning(text: str) -> tuple[dict[Key, float], dict[Key, str]]:
    """The registration's planning SD and declared power (helps / no effect) per member."""
    sds: dict[Key, float] = {}
    powers: dict[Key, str] = {}
    for line in text.splitlines():
        if match := PLAN_ROW.match(line):
            *key, sd = match.groups()
            sds[(key[0], key[1], key[2], int(key[3]), key[4])] = float(sd)
        elif match := POWER_ROW.match(line):
            *key, helps, none = match.groups()
            powers[(key[0], key[1], key[2], int(key[3]), key[4])] = f"{helps} / {none}"
    return sds, powers


def summary(spec: StudySpec, differences: Path, registration: str) -> list[str]:
    """The summary table's Markdown lines, in the family's order."""
    sds, powers = planning(registration)
    members = {m.name: m for m in spec.members()}
    rows = []
    for v in judge_family(read_members(differences, spec), alpha=0.05):
        m = members[v.member.name]
        rung = VARIANTS[m.rung.scenario] if m.rung.overrides else m.rung.scenario
        window = "W1" if m.window[0] == m.improve_at + 1 else "W2"
        key = (rung, m.rung.task, m.learner.name, m.improve_at, window)
        if key not in sds:
            raise ValueError(f"{REGISTRATION.name}: no planning SD for {m.name!r} ({key})")
        low, high = v.t.ci95
        rows.append([m.name, f"{m.baseline:g}", f"{m.margin:.3f}", f"{v.t.mean:+.4f}",
                     f"[{low:+.4f}, {high:+.4f}]", v.verdict, f"{v.t.sd:.4f}",
                     f"{sds[key]:.4f}", powers[key]])
    return markdown_table(["comparison", "b", "Δ", "mean", "95% t-interval", "verdict",
                           "observed SD", "planning SD", "declared power helps / no effect"],
                          rows)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("differences", type=Path, nargs="?",
                        default=ROOT / "docs" / "study" / "differences.csv",
                        help="the study's differences CSV (default docs/study/differences.csv)")
    parser.add_argument("--study", type=Path, default=ROOT / "docs" / "study" / "study.toml",
                        help="the study file (default docs/study/study.toml)")
    args = parser.parse_args()
    try:
        lines = summary(read_study(args.study), args.differences, REGISTRATION.read_text())
    except (OSError, ValueError) as error:
        parser.exit(2, f"{parser.prog}: {error}\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
