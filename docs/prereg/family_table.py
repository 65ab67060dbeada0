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
import csv
import io
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))  # this checkout first

from experiments.report.family import family_members, family_table
from experiments.stats.verdicts import Member
from experiments.store.rundata import load_runs
from experiments.util.atomic import write_atomic

CSV = Path(__file__).with_name("differences.csv")
HEADER = ["member", "seed", "difference"]


def members_csv(members: list[Member]) -> str:
    """The members' per-seed differences as CSV, in the family's order."""
    text = io.StringIO()
    writer = csv.writer(text, lineterminator="\n")
    writer.writerow(HEADER)
    for m in members:
        writer.writerows([m.name, seed, repr(d)] for seed, d in zip(m.seeds, m.differences,
                                                                     strict=True))
    return text.getvalue()


def read_members(path: Path) -> list[Member]:
    """The members of a CSV written by ``members_csv``, in its order."""
    rows: dict[str, list[tuple[int, float]]] = {}
    with path.open(newline="") as f:
        reader = csv.reader(f)
        if next(reader, None) != HEADER:
            raise ValueError(f"{path}: the header is not {','.join(HEADER)}")
        for line, (name, seed, difference) in enumerate(reader, start=2):
            try:
                rows.setdefault(name, []).append((int(seed), float(difference)))
            except ValueError:
                raise ValueError(f"{path}:{line}: seed {seed!r} or difference "
                                 f"{difference!r} is not a number") from None
    return [Member(name, tuple(d for _, d in pairs), tuple(s for s, _ in pairs))
            for name, pairs in rows.items()]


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
