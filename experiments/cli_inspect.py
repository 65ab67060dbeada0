"""The commands that look at what a run learned, from its folder: ``evaluate`` (its frozen
policy over fresh episodes); their parsers and handlers (``experiments.cli`` adds them)."""

from __future__ import annotations

import argparse
from pathlib import Path

from experiments.cli_options import UsageError, as_usage_error

__all__ = ["add_inspect_parsers"]


def cmd_evaluate(args: argparse.Namespace) -> None:
    from experiments.commands.evaluate import evaluate_command

    if args.seed < 0:
        raise UsageError(f"--seed {args.seed}: must be an integer >= 0")
    with as_usage_error():
        evaluate_command(args.run_dir, args.episodes, args.out, mode=args.policy,
                         seed=args.seed, record=args.record, quiet=args.quiet)


def add_inspect_parsers(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """The ``evaluate`` parser."""
    p = sub.add_parser(
        "evaluate", help="the learned policy of a run, frozen, over fresh episodes",
        description="Freeze the final strengths (strengths.csv) of the run in RUN_DIR, play "
                    "N fresh episodes of its world and task without learning, and report "
                    "the success rate (Wilson 95%% interval) and the steps (t-intervals) "
                    "over episodes; writes OUT/<run>-<policy>-e<seed>-n<N>.csv and .json, "
                    "and with --record K videos of the first K episodes.")
    p.add_argument("run_dir", type=Path, metavar="RUN_DIR", help="a run folder")
    p.add_argument("--episodes", type=int, default=100, help="episodes to play (100)")
    p.add_argument("--policy", choices=["greedy", "roulette"], default="greedy",
                   help="greedy: the strongest pair of the inputs (default); roulette: "
                        "selection proportional to strength, as in training")
    p.add_argument("--record", type=int, default=0, metavar="K",
                   help="MP4 videos of the first K episodes (default 0)")
    p.add_argument("--seed", type=int, default=0,
                   help="the evaluation's seed (its streams also depend on the run's seed)")
    p.add_argument("--out", type=Path, default=Path("evaluations"),
                   help="output folder (default: evaluations)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=cmd_evaluate)
