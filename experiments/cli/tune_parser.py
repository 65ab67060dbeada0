"""The ``pursuit-bn tune`` command line: its options and its call (the parsing helpers are
``experiments.cli.parser``'s, so every command reports bad input the same way)."""

from __future__ import annotations

import argparse
from pathlib import Path

from experiments.cli.options import add_config_options, config_files, path_arg
from experiments.config.methods import Task
from experiments.tune.objectives import BUILTIN, OBJECTIVE_DOCS

__all__ = ["add_tune_parser", "cmd_tune"]

#: Trials per run unless --trials or a config says: a quick look, but the paper's for paper-pm.
TUNE_TRIALS, PAPER_PM_TRIALS = 600, 2000


def cmd_tune(args: argparse.Namespace) -> None:
    from experiments.cli.options import UsageError, as_usage_error, given_options, split_list
    from experiments.commands.tune import prepare_tune, tune_command

    for option, value, low in (("--budget", args.budget, 1), ("--seeds", args.seeds, 1),
                               ("--seed", args.seed, 0), ("--seed-start", args.seed_start, 0),
                               ("--workers", args.workers, 1)):
        if value < low:
            raise UsageError(f"{option} {value}: must be an integer >= {low}")
    with as_usage_error():
        tasks = None if args.task is None else split_list(args.task, Task.parse, "--task")
    trials = PAPER_PM_TRIALS if args.objective == "paper-pm" else TUNE_TRIALS
    options = given_options(
        experiment__trials=None if args.trials is None else (f"--trials {args.trials}",
                                                              args.trials),
        experiment__method=None if args.method is None else ("--method", args.method))
    seeds = range(args.seed_start, args.seed_start + args.seeds)
    with as_usage_error():
        tune = prepare_tune(args.space, args.objective, seeds, tasks, args.out,
                            config_path=config_files(args), overrides=args.overrides,
                            defaults={"experiment.trials": trials, "experiment.method": "ps"},
                            options=options)
        tune_command(tune, args.budget, seed=args.seed, sampler=args.sampler,
                     workers=args.workers,
                     scheduler=args.scheduler, prune=not args.no_prune,
                     figures=not args.no_figures, quiet=args.quiet)


def _objectives_help() -> str:
    return "; ".join(f"{name}: {OBJECTIVE_DOCS[name]}" for name in (*BUILTIN, "user"))


def add_tune_parser(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add ``tune`` to the command parsers."""
    from experiments.execute.executors import default_workers

    p = sub.add_parser(
        "tune", help="search config keys for an objective with Optuna (resumable)",
        description="Search the keys of a space file for an objective: each point (a set of "
                    "values) runs every task x seed as run folders in OUT/points/<id>/, "
                    "reports the objective after each set of 100 trials (hopeless points "
                    "are pruned), and the study lives in OUT/study.journal, so a rerun "
                    "resumes it up to --budget points. Writes OUT/tune.md, OUT/best.toml "
                    "(a config file for `run --config`), OUT/points.csv and OUT/figures/. "
                    "Space file: one table per key, [sim.vr] with choices = [100.0, 140.0], "
                    "or low = ..., high = ... with optional log = true or step = ...; "
                    "paper-pm's weights in an [objective] table. See docs/tune.md.",
        epilog=f"objectives: {_objectives_help()}")
    p.add_argument("--space", type=path_arg, required=True, metavar="SPACE.toml",
                   help="the search space (TOML)")
    p.add_argument("--objective", default="success", metavar="NAME",
                   help=f"{', '.join(BUILTIN)} or package.module:function (default success; "
                        "see below)")
    p.add_argument("--budget", type=int, default=20,
                   help="points to evaluate in all, pruned ones included (default 20)")
    p.add_argument("--task", help="task(s), e.g. b or a,b,c (default: paper-pm a,b,c; "
                                  "otherwise the config's, a)")
    p.add_argument("--method",
                   help="ps (default; every point is a candidate default), ps+bn, or any "
                        "method `run` takes: q, sarsa (a learner alone, e.g. to calibrate "
                        "it), q+bn, package.module:Class[+bn]")
    p.add_argument("--seed", type=int, default=0,
                   help="the sampler's seed (default 0): with one worker and no interruption "
                        "the same seed proposes the same points")
    p.add_argument("--sampler", choices=["auto", "grid", "tpe"], default="auto",
                   help="grid: every point of a finite space once (choices, int ranges, "
                        "ranges with a step); tpe: Optuna's TPE; auto (default): the grid when "
                        "every key has choices, else TPE")
    p.add_argument("--seeds", type=int, default=2, help="seeds per point (default 2)")
    p.add_argument("--seed-start", type=int, default=0,
                   help="each point runs seeds S..S+K-1, K = --seeds (default 0)")
    p.add_argument("--trials", type=int,
                   help=f"trials per run (default: the config's, else {TUNE_TRIALS}; "
                        f"paper-pm: {PAPER_PM_TRIALS}, the paper's)")
    p.add_argument("--no-prune", action="store_true", help="run every point to its end")
    p.add_argument("--workers", type=int, default=default_workers(),
                   help=f"local worker processes (default: all cores, here "
                        f"{default_workers()}); 1 = in this process, one point at a time")
    p.add_argument("--scheduler", metavar="ADDR",
                   help="run on an existing Dask cluster, e.g. tcp://host:8786 (needs pip "
                        "install 'pursuit-bn[cluster]'); its worker threads set how many "
                        "points are in flight")
    p.add_argument("--no-figures", action="store_true", help="no figures")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.add_argument("--out", type=path_arg, default=Path("tune"),
                   help="the study's folder (default: tune)")
    add_config_options(p)
    p.set_defaults(func=cmd_tune)
