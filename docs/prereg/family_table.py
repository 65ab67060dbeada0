"""The pre-registered tests' family tables (docs/results.md) from their per-seed paired
differences, so their verdicts can be re-derived without rerunning their runs; and each CSV
from its registered command's output folder.

    python docs/prereg/family_table.py                       # round 2's table, from the CSV
    python docs/prereg/family_table.py --from-folder prereg  # round 2's CSV, from the runs
    python docs/prereg/family_table.py --csv docs/prereg/differences-2.csv   # round 3's

The registered commands are (docs/preregistration.md, round 2: differences.csv, 603 runs)

    pursuit-bn paper --sample-rows trial,episode_newest --seeds 67 --seed-start 100 \\
        --trials 2000 --out prereg

and (docs/preregistration-2.md, round 3: differences-2.csv, 657 runs)

    pursuit-bn paper --sample-rows trial,episode_newest --seeds 73 --seed-start 310 \\
        --trials 2000 --out prereg2

Each row of the CSV is one member (task and row definition) and seed: the second-half success
rate with the improvement minus that without, written as Python's shortest exact float text,
so the table recomputes to the same bytes as the command's report.md.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))  # this checkout first

from experiments.report.family import (
    family_members,
    family_table,
    members_csv,
    read_differences,
)
from experiments.stats.verdicts import Member
from experiments.store.rundata import load_runs
from experiments.util.atomic import write_atomic

CSV = Path(__file__).with_name("differences.csv")


def read_members(path: Path) -> list[Member]:
    """The members of a CSV written by ``members_csv``, in its order."""
    return [Member(name, tuple(d for _, d in pairs), tuple(s for s, _ in pairs))
            for name, pairs in read_differences(path).items()]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--from-folder", type=Path, metavar="OUT",
                        help="write the CSV from the run folders in OUT instead")
    parser.add_argument("--csv", type=Path, default=CSV, help=f"the CSV (default {CSV})")
    args = parser.parse_args(argv)
    if args.from_folder is not None:
        write_atomic(args.csv, members_csv(family_members(load_runs(args.from_folder))))
        print(f"wrote {args.csv}")
    else:
        print("\n".join(family_table(read_members(args.csv))))
    return 0


if __name__ == "__main__":
    sys.exit(main())
