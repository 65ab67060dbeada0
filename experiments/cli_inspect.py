"""The commands that look at what a run did or learned: ``record`` (videos of its trials)
and ``evaluate`` (its frozen policy over fresh episodes); their parsers and handlers
(``experiments.cli`` adds them)."""

from __future__ import annotations

import argparse
from pathlib import Path

from experiments.cli_options import (
    UsageError,
    add_run_options,
    as_usage_error,
    check_seed,
    single_run_config,
)
from experiments.config import Config

__all__ = ["add_inspect_parsers"]


def cmd_record(args: argparse.Namespace) -> None:
    from experiments.commands.record import record_command
    from renderers import VideoOptions

    source: Path | tuple[Config, int]
    if args.run_dir is not None:
        given = [option for option, value in (
            ("--task", args.task), ("--method", args.method), ("--seed", args.seed),
            ("--config", args.config), ("--set", args.overrides or None)) if value is not None]
        if given:
            raise UsageError(f"{args.run_dir} gives the config and seed; drop "
                             f"{', '.join(given)}")
        source = args.run_dir
    else:
        source = (single_run_config(args), check_seed(0 if args.seed is None else args.seed))
    with as_usage_error():
        options = VideoOptions(fps=args.fps, frame_skip=args.frame_skip, scale=args.scale)
        record_command(source, args.trials, args.out, suffix=f".{args.format}",
                       options=options, quiet=args.quiet)


def cmd_evaluate(args: argparse.Namespace) -> None:
    from experiments.commands.evaluate import evaluate_command

    check_seed(args.seed)
    with as_usage_error():
        evaluate_command(args.run_dir, args.episodes, args.out, mode=args.policy,
                         seed=args.seed, record=args.record, quiet=args.quiet)


def _add_record_parser(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser("record", help="write videos of chosen trials of a run",
                       description="Write one video per chosen trial into OUT, named <run "
                                   "folder>-t<trial>. From RUN_DIR: its config and seed "
                                   "(run.json) and its trials.csv; the run is replayed once "
                                   "up to the last chosen trial, and refused when it was "
                                   "made by other code. Without RUN_DIR: the run given by "
                                   "--task, --method, --seed, --config and --set, made in "
                                   "one pass.")
    p.add_argument("run_dir", type=Path, nargs="?", metavar="RUN_DIR",
                   help="a run folder (as `pursuit-bn run` writes it)")
    p.add_argument("--trials", required=True, metavar="LIST",
                   help="trial numbers and/or selectors, comma-separated, e.g. 1,1000,2000 or "
                        "last-success (selectors: first-success, last-success, "
                        "first-failure, last-failure, fastest-success)")
    p.add_argument("--out", type=Path, default=Path("videos"),
                   help="folder for the videos (default: videos)")
    p.add_argument("--format", choices=["mp4", "gif"], default="mp4",
                   help="video format (default mp4)")
    p.add_argument("--fps", type=float, default=30.0, help="frames per second (30)")
    p.add_argument("--frame-skip", type=int, default=1,
                   help="draw every k-th step (1); first and last always drawn")
    p.add_argument("--scale", type=float, default=1.0,
                   help="pixels per world unit (1.0 gives 500 px of arena)")
    add_run_options(p)
    p.set_defaults(func=cmd_record, seed=None)


def add_inspect_parsers(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """The ``record`` and ``evaluate`` parsers."""
    _add_record_parser(sub)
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
