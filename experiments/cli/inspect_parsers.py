"""The commands that read files: ``record`` (videos of a run folder's trials), ``evaluate``
(its frozen policy over fresh episodes) and ``bn`` (the network of any discrete CSV); their
parsers and handlers (``experiments.cli.parser`` adds them)."""

from __future__ import annotations

import argparse
from pathlib import Path

from experiments.cli.options import (
    UsageError,
    add_config_options,
    add_run_options,
    as_usage_error,
    check_seed,
    config_files,
    config_from_args,
    path_arg,
    single_run_config,
)
from experiments.config import Config
from experiments.util.errors import ArgumentError

__all__ = ["add_inspect_parsers"]


def cmd_record(args: argparse.Namespace) -> None:
    from experiments.commands.record import record_command
    from renderers import VideoOptions

    source: Path | tuple[Config, int]
    if args.run_dir is not None:
        given = [option for option, value in (
            ("--task", args.task), ("--method", args.method), ("--seed", args.seed),
            ("--scenario", args.scenario), ("--config", args.config),
            ("--set", args.overrides or None)) if value is not None]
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


def cmd_bn(args: argparse.Namespace) -> None:
    from experiments.commands.bn import bn_command

    config = config_from_args(args)
    if args.max_states < 0:
        raise UsageError(f"--max-states {args.max_states}: must be an integer >= 1, or 0 for "
                         "no limit")
    if (args.csv is None) == (args.from_run is None):
        raise UsageError("give FILE.csv or --from-run RUN_DIR (one of them)")
    if args.from_run is not None and (config_files(args) is not None or args.overrides):
        raise UsageError("--from-run RUN_DIR takes the run's own bayes.* settings: drop "
                         "--scenario, --config and --set")
    with as_usage_error():
        try:
            bn_command(args.csv, args.out, config.bayes, target=args.target,
                       positive=args.positive, missing=args.missing,
                       max_states=args.max_states or None, from_run=args.from_run)
        except ArgumentError:
            raise  # as_usage_error spells it as its option
        except ValueError as exc:
            raise ValueError(_cli_spelling(str(exc), args.missing)) from None


def _cli_spelling(message: str, missing: str) -> str:
    """A ``bayes`` message about a CSV as the command line spells it: its options, not the
    API's keyword arguments.

    >>> _cli_spelling('pass missing="drop" to drop the rows with one', "error")
    'give --missing drop to drop the rows with one'
    """
    message = (message.replace("a missing value (None)", "a missing value (an empty or NA cell)")
               .replace('pass missing="drop"', "give --missing drop")
               .replace('missing="state" to keep them as the state None',
                        "--missing state to keep them as a state of their own"))
    if missing == "drop" and "has no rows and no declared states" in message:
        path = message.split(": column ")[0]
        return (f"{path}: every row has a missing cell, so --missing drop leaves none; give "
                "--missing state, or fill the cells")
    return message


def _add_bn_parser(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser(
        "bn", help="learn the MDL network of any discrete CSV",
        description="Learn the MDL structure of a discrete CSV (a header line, one column "
                    "per variable) with the runs' search (bayes.* keys of --set), and write "
                    "OUT/<name>.bif (with its CPTs), .json, .png and .summary.json (the MDL "
                    "score, edges and, with --target, the best value of each neighbour of "
                    "the target: eq. 4).")
    p.add_argument("csv", type=path_arg, nargs="?", metavar="FILE.csv", help="the table")
    p.add_argument("--from-run", type=path_arg, metavar="RUN_DIR",
                   help="instead of FILE.csv: a ps+bn run folder's samples.csv, learned as "
                        "the run learned it (its declared states, bayes.* settings and "
                        "search seed; target R = positive): the run's network.bif again")
    p.add_argument("--target", metavar="COL", help="the column whose value to raise")
    p.add_argument("--positive", metavar="VALUE", help="the target's value to raise")
    p.add_argument("--missing", choices=["error", "drop", "state"], default="error",
                   help="a missing cell (empty, NA, NaN...): refuse (default), drop its "
                        "row, or keep it as a state of its own")
    p.add_argument("--max-states", type=int, default=100, metavar="N",
                   help="refuse a column with more distinct values (likely continuous; "
                        "default 100, 0 = no limit)")
    p.add_argument("--out", type=path_arg, default=Path("bn"), help="output folder (default: bn)")
    add_config_options(p)
    p.set_defaults(func=cmd_bn)


def _add_record_parser(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser("record", help="write videos of chosen trials of a run",
                       description="Write one video per chosen trial into OUT, named <run "
                                   "folder>-t<trial>. From RUN_DIR: its config and seed "
                                   "(run.json) and its trials.csv; the run is replayed once "
                                   "up to the last chosen trial, and refused when it was "
                                   "made by other code. Without RUN_DIR: the run given by "
                                   "--task, --method, --seed, --config and --set, made in "
                                   "one pass.")
    p.add_argument("run_dir", type=path_arg, nargs="?", metavar="RUN_DIR",
                   help="a run folder (as `pursuit-bn run` writes it)")
    p.add_argument("--trials", required=True, metavar="LIST",
                   help="trial numbers and/or selectors, comma-separated, e.g. 1,1000,2000 or "
                        "last-success (selectors: first-success, last-success, "
                        "first-failure, last-failure, fastest-success)")
    p.add_argument("--out", type=path_arg, default=Path("videos"),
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
    """The ``record``, ``evaluate`` and ``bn`` parsers."""
    _add_record_parser(sub)
    _add_bn_parser(sub)
    p = sub.add_parser(
        "evaluate", help="the learned policy of a run, frozen, over fresh episodes",
        description="Freeze the final strengths (strengths.csv) of the run in RUN_DIR, play "
                    "N fresh episodes of its world and task without learning, and report "
                    "the success rate (Wilson 95%% interval) and the steps (t-intervals) "
                    "over episodes; writes OUT/<run>-<policy>-e<seed>-n<N>.csv and .json, "
                    "and with --record K videos of the first K episodes.")
    p.add_argument("run_dir", type=path_arg, metavar="RUN_DIR", help="a run folder")
    p.add_argument("--episodes", type=int, default=100, help="episodes to play (100)")
    p.add_argument("--policy", choices=["greedy", "roulette"], default="greedy",
                   help="greedy: the strongest pair of the inputs (default); roulette: "
                        "selection proportional to strength, as in training")
    p.add_argument("--record", type=int, default=0, metavar="K",
                   help="MP4 videos of the first K episodes (default 0)")
    p.add_argument("--seed", type=int, default=0,
                   help="the evaluation's seed (its streams also depend on the run's seed)")
    p.add_argument("--out", type=path_arg, default=Path("evaluations"),
                   help="output folder (default: evaluations)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=cmd_evaluate)
