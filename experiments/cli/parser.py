"""The ``pursuit-bn`` command line: it parses the options, builds the typed arguments and
calls one function per command (``experiments.commands``). Bad options or values end with a
one-line message naming what to fix, exit code 2, and nothing written."""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Sequence
from pathlib import Path

from experiments.cli.inspect_parsers import add_inspect_parsers
from experiments.cli.options import (
    BATCH_TRIALS,
    UsageError,
    add_batch_options,
    add_config_options,
    add_run_options,
    as_usage_error,
    batch_config,
    check_seed,
    chosen,
    config_files,
    config_from_args,
    given_trials,
    learner_arg,
    note_unused,
    path_arg,
    refuse_written,
    sample_rows_arg,
    single_run_config,
    split_list,
    written_value,
)
from experiments.cli.study_parser import add_study_parser
from experiments.cli.tune_parser import add_tune_parser
from experiments.config import with_method, with_task
from experiments.config.methods import PAPER_METHODS, MethodSpec, Task
from experiments.store.provenance import code_fingerprint, package_version
from learning import TRACEBACK_ENV, SampleRows, UserCodeError

__all__ = ["build_parser", "main"]


def cmd_run(args: argparse.Namespace) -> None:
    from experiments.commands.run import run_command

    config = single_run_config(args, trials=args.trials)
    with as_usage_error():
        if args.record is not None:
            from experiments.run.recording import parse_trials

            parse_trials(args.record, config.experiment.trials, "record")
        run_command(config, check_seed(args.seed), args.out, quiet=args.quiet,
                    record=args.record)


def cmd_config(args: argparse.Namespace) -> None:
    from experiments.commands.config import config_command

    given = config_files(args) is not None or bool(args.overrides)
    config = config_from_args(args) if given else None
    with as_usage_error():
        config_command(args.toml, config)


def cmd_paper(args: argparse.Namespace) -> None:
    from experiments.commands.paper import learner_methods, paper_command

    why = "paper runs every task with each --learners learner, without and with the improvement"
    with as_usage_error():
        for key in ("experiment.task", "experiment.method"):
            refuse_written(args, key, why)
    config = batch_config(args)
    for key in ("experiment.task", "experiment.method"):
        note_unused(args, key, why)
    with as_usage_error():
        rows = sample_rows_arg(args.sample_rows)
        fixed = written_value(args, "learning.sample_rows", file=False)
        if rows and fixed is not None and [SampleRows(fixed[1])] != list(rows):
            raise ValueError(f"--sample-rows {args.sample_rows} and {fixed[0]} disagree; give "
                             "one of them")
        learners = split_list(args.learners, learner_arg, "--learners")
        paper_command(config, args.seeds, args.out, workers=args.workers,
                      scheduler=args.scheduler, quiet=args.quiet, videos=args.videos,
                      seed_start=args.seed_start, methods=learner_methods(learners),
                      sample_rows=rows)


def cmd_report(args: argparse.Namespace) -> None:
    from experiments.commands.report import report_command
    from experiments.report.build import HTML_FILE, REPORT_FILE

    with as_usage_error({"folder": "DIR"}):
        written = report_command(args.dir, figures=not args.no_figures)
    print(f"wrote {len(written)} files; {args.dir / REPORT_FILE}, {args.dir / HTML_FILE}")


def cmd_sweep(args: argparse.Namespace) -> None:
    from experiments.commands.sweep import parse_sweeps, sweep_command, sweep_points

    batch_config(args)  # the options and the fixed config are valid
    tasks = chosen(args, "task", Task.parse, [Task.B])
    methods = chosen(args, "method", MethodSpec.parse, list(PAPER_METHODS))
    if not args.sweeps:
        raise UsageError("give at least one --sweep KEY=[V1, V2, ...]")
    with as_usage_error():
        sweeps = parse_sweeps(args.sweeps, args.overrides)
        points = sweep_points(sweeps, tasks, config_files(args), args.overrides,
                              defaults={"experiment.trials": BATCH_TRIALS["sweep"]},
                              options=given_trials(args))
        sweep_command(points, methods, args.seeds, args.out, workers=args.workers,
                      scheduler=args.scheduler, quiet=args.quiet, metric=args.metric,
                      seed_start=args.seed_start)


def cmd_structure(args: argparse.Namespace) -> None:
    from experiments.commands.structure import structure_command

    methods = chosen(args, "method", MethodSpec.parse, [PAPER_METHODS[0]])
    if len(methods) != 1 or methods[0].bn:
        raise UsageError(f"--method {','.join(m.name for m in methods)}: structure compares "
                         "the row definitions on one learner's trials up to improve_at, "
                         "where no improvement has acted: give one learner, e.g. --method "
                         f"{methods[0].learner}")
    why = ("structure learns the network at improve_at under every sample-row definition, "
           "with or without the shadow network")
    with as_usage_error():
        for key in ("learning.sample_rows", "experiment.shadow_bn"):
            refuse_written(args, key, why)
    base = with_method(batch_config(args), methods[0])
    for key in ("learning.sample_rows", "experiment.shadow_bn"):
        note_unused(args, key, why)
    if base.experiment.split < 1:
        raise UsageError(f"--trials {base.experiment.trials}: structure learns from the trials "
                         f"up to improve_at = {base.experiment.split}, which makes no sample: "
                         "give at least 2 trials (improve_at >= 1)")
    configs = [with_task(base, t) for t in chosen(args, "task", Task.parse, [Task.A, Task.C])]
    with as_usage_error():
        structure_command(configs, args.seeds, args.out, workers=args.workers,
                          scheduler=args.scheduler, quiet=args.quiet,
                          seed_start=args.seed_start)


# -- the parser -------------------------------------------------------------------------------

def _add_run_parsers(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser("run", help="run one task / method / seed and write its files",
                       description="Run one schedule (task, method, seed) and write "
                                   "trials.csv, run.json, strengths.csv, timing.json into "
                                   "OUT/<task>-<method>-s<seed>-<hash>/.")
    p.add_argument("--trials", type=int, help="number of trials (default: config, 2000)")
    p.add_argument("--out", type=path_arg, default=Path("results"),
                   help="folder for the run folder (default: results)")
    p.add_argument("--record", metavar="LIST",
                   help="also write MP4 videos of these trials into OUT/videos, from the "
                        "same pass (as record --trials, e.g. 1,last-success)")
    add_run_options(p)
    p.set_defaults(func=cmd_run)

    p = sub.add_parser("config", help="list every config key, or write the defaults",
                       description="Print every key with its default, allowed range and "
                                   "meaning; with --config or --set, print the config they "
                                   "resolve to, as TOML.")
    p.add_argument("--toml", type=path_arg, metavar="FILE",
                   help="write the defaults (or the resolved config) as a TOML file "
                        "('-' = stdout)")
    add_config_options(p)
    p.set_defaults(func=cmd_config)


def _add_batch_parsers(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser(
        "paper", help="the paper's experiment: tasks a, b, c x ps, ps+bn x seeds, and report",
        description="Run tasks a, b, c with ps and ps+bn for seeds S..S+N-1 (per task and "
                    "seed the shared prefix runs once, then ps and ps+bn continue as two "
                    "jobs), skip runs already complete in OUT, and write OUT/report.md, "
                    "OUT/sets.csv, OUT/figures/.")
    p.add_argument("--sample-rows", metavar="LIST",
                   help="run the improvement once per sample-row definition, e.g. "
                        "trial,episode_newest, beside the same runs without it: a family, "
                        "judged together in the report (default: learning.sample_rows)")
    p.add_argument("--learners", default="ps", metavar="LIST",
                   help="learners, each run without and with the improvement, e.g. ps,q,sarsa "
                        "or mymod:MyLearner (default ps: the paper's PM and PM1)")
    p.add_argument("--videos", action="store_true",
                   help="also replay the first and last successful trial of each task x "
                        "method (lowest seed) into OUT/videos, shown in OUT/report.html")
    add_batch_options(p, "paper", seeds=2)
    p.set_defaults(func=cmd_paper)

    p = sub.add_parser(
        "report", help="rebuild report.md, sets.csv and the figures from run folders",
        description="Rebuild DIR/report.md, DIR/sets.csv and DIR/figures/ from the complete "
                    "run folders in DIR (as `pursuit-bn paper` writes them).")
    p.add_argument("dir", type=path_arg, metavar="DIR", help="a folder of run folders")
    p.add_argument("--no-figures", action="store_true", help="tables only")
    p.set_defaults(func=cmd_report)

    p = sub.add_parser(
        "sweep", help="run a grid of config values x methods x seeds, CSV and plots",
        description="Run every combination of the --sweep values for each task, method and "
                    "seed, skip runs already complete in OUT, and write OUT/sweep.csv (one "
                    "row per run x set, swept keys as columns), OUT/sweep.md and "
                    "OUT/figures/ (--metric against each key; a heatmap when two are "
                    "swept). OUT/sweep.json records the swept keys and the fixed config: "
                    "more values, seeds or methods extend the sweep, and a sweep of other "
                    "keys or another fixed config into the same OUT is refused.")
    p.add_argument("--task", help="task(s), e.g. b or a,b,c (default: the config's, else b)")
    p.add_argument("--method", help="method(s), e.g. ps,ps+bn or q,q+bn (any of run's; "
                                    "default: the config's, else ps,ps+bn)")
    p.add_argument("--sweep", action="append", default=[], dest="sweeps",
                   metavar="KEY=TOML_ARRAY",
                   help="values to try, e.g. --sweep sim.vr=[60,100,140] (repeatable; keys as "
                        "in --set)")
    p.add_argument("--metric", choices=["success", "steps", "edges"], default="success",
                   help="what the plots show: success rate (default), mean steps of the "
                        "successful trials (both after improve_at), or edges at R")
    add_batch_options(p, "sweep", seeds=2)
    p.set_defaults(func=cmd_sweep)

    p = sub.add_parser(
        "structure", help="compare the sample-row definitions on ps data (edges at R)",
        description="Run ps (or --method's learner) up to improve_at for each task and "
                    "seed, learn the network from "
                    "the same episodes under every sample-row definition, and write "
                    "OUT/structure.csv and OUT/structure.md (edges at R beside the paper's "
                    "Table 4). Nothing after improve_at is run.")
    p.add_argument("--task", help="task(s), e.g. a,c (default: the config's, else a,c: "
                                  "Table 4's tasks)")
    p.add_argument("--method", help="the learner whose trials give the samples: ps (default), "
                                    "q, sarsa or package.module:Class (no +bn: the "
                                    "improvement acts only after improve_at)")
    add_batch_options(p, "structure", seeds=5)
    p.set_defaults(func=cmd_structure)


def build_parser() -> argparse.ArgumentParser:
    """The parser of every command."""
    parser = argparse.ArgumentParser(
        prog="pursuit-bn",
        description="Profit sharing supported by an MDL Bayesian network (Kitakoshi et al.) "
                    "in a pymunk pursuit world.",
    )
    parser.add_argument("--traceback", action="store_true",
                        help=f"when your own code (a learner, an objective) fails, also print "
                             f"its traceback (or set {TRACEBACK_ENV}=1)")
    parser.add_argument("--version", action="version",
                        version=f"pursuit-bn {package_version()} (code {code_fingerprint()})")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    _add_run_parsers(sub)
    _add_batch_parsers(sub)
    add_inspect_parsers(sub)
    add_tune_parser(sub)
    add_study_parser(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit code."""
    from experiments.util.interrupts import Interrupted, check, handle_signals

    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        with handle_signals():
            args.func(args)
            check()  # an interrupt Python swallowed on the way still counts
    except UsageError as exc:
        print(f"pursuit-bn {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except UserCodeError as exc:  # the user's learner or objective: their bug, one line
        if args.traceback or os.environ.get(TRACEBACK_ENV, "") not in ("", "0"):
            print(exc.detail, end="", file=sys.stderr)
        print(f"pursuit-bn {args.command}: error: {exc}", file=sys.stderr)
        return 1
    except OSError as exc:  # a file that cannot be written or read, after the checks
        shown = f"{exc.filename}: {exc.strerror}" if exc.filename and exc.strerror else exc
        print(f"pursuit-bn {args.command}: error: {shown}", file=sys.stderr)
        return 1
    except KeyboardInterrupt as exc:
        code = exc.exit_code if isinstance(exc, Interrupted) else 130
        print(f"pursuit-bn {args.command}: interrupted; nothing incomplete was kept",
              file=sys.stderr)
        return code
    return 0

