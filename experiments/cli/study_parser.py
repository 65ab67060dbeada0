"""The ``pursuit-bn study`` command line: its options and its call (the parsing helpers are
``experiments.cli.options``', so every command reports bad input the same way)."""

from __future__ import annotations

import argparse
import textwrap

from experiments.cli.options import path_arg

__all__ = ["add_study_parser", "cmd_study"]

FORMAT = """\
study file (TOML; docs/study-command.md, an example in docs/examples/study.toml):
  trials = 2000            trials per run
  seeds = 20               seeds seed_start .. seed_start + seeds - 1
  seed_start = 1000
  improve_at = [300, 1000] one run with the improvement after each (increasing)
  window = 250             windows: the 250 trials after improve_at, then the rest
  config = "base.toml"     optional: a config file under everything (relative to the file)
  [margin]                 TOST margin max(floor, relative * (1 - b))
  relative = 0.1
  floor = 0.02
  [[learner]]              one per learner: a method without +bn, optional overrides
  method = "q"
  set = { "learning.alpha" = 0.3 }
  [[rung]]                 one per scenario x task; b per learner, one per improve_at
  scenario = "rooms"
  task = "b"
  baseline = { q = [0.3, 0.5] }
"""


def cmd_study(args: argparse.Namespace) -> None:
    from experiments.cli.options import UsageError, as_usage_error
    from experiments.commands.study import study_command, table_command

    if args.table is not None:
        given = [o for o, v in (("--out", args.out), ("--scheduler", args.scheduler))
                 if v is not None]
        if given:
            raise UsageError(f"--table recomputes the table from a CSV and runs nothing; "
                             f"drop {', '.join(given)}")
        with as_usage_error():
            table_command(args.table, args.study)
        return
    if args.out is None:
        raise UsageError("give --out DIR (the study's output folder), or --table CSV")
    if args.workers < 1:
        raise UsageError(f"--workers {args.workers}: must be an integer >= 1")
    with as_usage_error():
        study_command(args.study, args.out, workers=args.workers, scheduler=args.scheduler,
                      quiet=args.quiet)


def add_study_parser(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add ``study`` to the command parsers."""
    from experiments.execute.executors import default_workers

    p = sub.add_parser(
        "study", help="run a registered study file: rungs x learners x improve_at, a family",
        formatter_class=argparse.RawDescriptionHelpFormatter,
        description=textwrap.fill(
                    "Run the study a study file fixes: per rung (scenario x task), learner "
                    "and seed the learner alone and, per improve_at, with the network's "
                    "improvement there (sharing the baseline's trials up to it), then "
                    "judge the family (every rung x learner x improve_at x window: paired "
                    "t, Holm, TOST at each member's margin) and write DIR/report.md, "
                    "DIR/differences.csv, DIR/sets.csv, DIR/figures/. A rerun skips the "
                    "complete runs. The file is checked whole before anything runs.", 79),
        epilog=FORMAT)
    p.add_argument("study", type=path_arg, metavar="STUDY.toml", help="the study file")
    p.add_argument("--out", type=path_arg, metavar="DIR",
                   help="the output folder (only this study's runs may be in it)")
    p.add_argument("--table", type=path_arg, metavar="CSV",
                   help="run nothing: print the family table recomputed from a "
                        "differences.csv and the study file")
    p.add_argument("--workers", type=int, default=default_workers(),
                   help=f"local worker processes (default: all cores, here "
                        f"{default_workers()}); 1 = in this process")
    p.add_argument("--scheduler", metavar="ADDR",
                   help="run on an existing Dask cluster, e.g. tcp://host:8786 (needs pip "
                        "install 'pursuit-bn[cluster]')")
    p.add_argument("--quiet", action="store_true", help="no progress bars")
    p.set_defaults(func=cmd_study)
