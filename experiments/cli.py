"""The ``pursuit-bn`` command line: it parses the options, builds the typed arguments and
calls one function per command (``experiments.commands``). Bad options or values end with a
one-line message naming what to fix, exit code 2, and nothing written."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path

from experiments.cli_options import (
    BATCH_TRIALS,
    UsageError,
    add_batch_options,
    add_run_options,
    as_usage_error,
    batch_config,
    chosen,
    given_trials,
    refuse_written,
    seed_of,
    single_run_config,
)
from experiments.config import with_method, with_task
from experiments.methods import PAPER_METHODS, MethodSpec, Task

__all__ = ["build_parser", "main"]

def cmd_run(args: argparse.Namespace) -> None:
    from experiments.commands.run import run_command

    config = single_run_config(args, trials=args.trials)
    with as_usage_error():
        run_command(config, seed_of(args.seed), args.out, quiet=args.quiet)


def cmd_record(args: argparse.Namespace) -> None:
    from experiments.commands.record import record_command
    from renderers import VideoOptions

    config = single_run_config(args)
    seed = seed_of(args.seed)
    with as_usage_error():
        options = VideoOptions(fps=args.fps, frame_skip=args.frame_skip, scale=args.scale)
        record_command(config, seed, args.trials, args.out, suffix=f".{args.format}",
                       options=options, quiet=args.quiet)


def cmd_config(args: argparse.Namespace) -> None:
    from experiments.commands.config import config_command

    with as_usage_error():
        config_command(args.toml)


def cmd_paper(args: argparse.Namespace) -> None:
    from experiments.commands.paper import paper_command

    with as_usage_error():
        for key in ("experiment.task", "experiment.method"):
            refuse_written(args, key, "paper runs every task with ps and ps+bn")
    config = batch_config(args)
    with as_usage_error():
        paper_command(config, args.seeds, args.out, workers=args.workers,
                      scheduler=args.scheduler, quiet=args.quiet)


def cmd_report(args: argparse.Namespace) -> None:
    from experiments.commands.report import REPORT_FILE, report_command

    with as_usage_error():
        written = report_command(args.dir, figures=not args.no_figures)
    print(f"wrote {len(written)} files; {args.dir / REPORT_FILE}")


def cmd_sweep(args: argparse.Namespace) -> None:
    from experiments.commands.sweep import parse_sweeps, sweep_command, sweep_points

    batch_config(args)  # the options and the fixed config are valid
    tasks = chosen(args, "task", Task.parse, [Task.B])
    methods = chosen(args, "method", MethodSpec.parse, list(PAPER_METHODS))
    if not args.sweeps:
        raise UsageError("give at least one --sweep KEY=[V1, V2, ...]")
    with as_usage_error():
        sweeps = parse_sweeps(args.sweeps, args.overrides)
        points = sweep_points(sweeps, tasks, args.config, args.overrides,
                              defaults={"experiment.trials": BATCH_TRIALS["sweep"]},
                              options=given_trials(args))
        sweep_command(points, methods, args.seeds, args.out, workers=args.workers,
                      scheduler=args.scheduler, quiet=args.quiet)


def cmd_structure(args: argparse.Namespace) -> None:
    from experiments.commands.structure import structure_command

    with as_usage_error():
        refuse_written(args, "experiment.method", "structure compares the row definitions "
                       "on ps data only", allowed=PAPER_METHODS[0].name)
    base = with_method(batch_config(args), PAPER_METHODS[0])
    configs = [with_task(base, t) for t in chosen(args, "task", Task.parse, [Task.A, Task.C])]
    with as_usage_error():
        structure_command(configs, args.seeds, args.out, workers=args.workers,
                          scheduler=args.scheduler, quiet=args.quiet)


# -- the parser -------------------------------------------------------------------------------

def _add_run_parsers(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser("run", help="run one task / method / seed and write its files",
                       description="Run one schedule (task, method, seed) and write "
                                   "trials.csv, run.json, strengths.csv, timing.json into "
                                   "OUT/<task>-<method>-s<seed>-<hash>/.")
    p.add_argument("--trials", type=int, help="number of trials (default: config, 2000)")
    p.add_argument("--out", type=Path, default=Path("results"),
                   help="folder for the run folder (default: results)")
    add_run_options(p)
    p.set_defaults(func=cmd_run)

    p = sub.add_parser("record", help="write videos of chosen trials of a run",
                       description="Replay a run's schedule headless (only the chosen trials "
                                   "record a trajectory) and write one video per chosen "
                                   "trial into OUT, named <task>-<method>-s<seed>-<config "
                                   "hash>-t<trial>.")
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
    p.set_defaults(func=cmd_record)

    p = sub.add_parser("config", help="list every config key, or write the defaults",
                       description="Print every key with its default, allowed range and "
                                   "meaning.")
    p.add_argument("--toml", type=Path, metavar="FILE",
                   help="write the defaults as a TOML file to start from ('-' = stdout)")
    p.set_defaults(func=cmd_config)


def _add_batch_parsers(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser(
        "paper", help="the paper's experiment: tasks a, b, c x ps, ps+bn x seeds, and report",
        description="Run tasks a, b, c with ps and ps+bn for seeds 0..N-1 (per task and "
                    "seed the shared prefix runs once, then ps and ps+bn continue as two "
                    "jobs), skip runs already complete in OUT, and write OUT/report.md, "
                    "OUT/sets.csv, OUT/figures/.")
    add_batch_options(p, "paper", seeds=2)
    p.set_defaults(func=cmd_paper)

    p = sub.add_parser(
        "report", help="rebuild report.md, sets.csv and the figures from run folders",
        description="Rebuild DIR/report.md, DIR/sets.csv and DIR/figures/ from the complete "
                    "run folders in DIR (as `pursuit-bn paper` writes them).")
    p.add_argument("dir", type=Path, metavar="DIR", help="a folder of run folders")
    p.add_argument("--no-figures", action="store_true", help="tables only")
    p.set_defaults(func=cmd_report)

    p = sub.add_parser(
        "sweep", help="run a grid of config values x methods x seeds, CSV and plots",
        description="Run every combination of the --sweep values for each task, method and "
                    "seed, skip runs already complete in OUT, and write OUT/sweep.csv (one "
                    "row per run x set, swept keys as columns), OUT/sweep.md and "
                    "OUT/figures/ (success rate after improve_at vs each key; a heatmap "
                    "when two are swept).")
    p.add_argument("--task", help="task(s), e.g. b or a,b,c (default: the config's, else b)")
    p.add_argument("--method", help="method(s): ps, ps+bn or ps,ps+bn (default: the "
                                    "config's, else ps,ps+bn)")
    p.add_argument("--sweep", action="append", default=[], dest="sweeps",
                   metavar="KEY=TOML_ARRAY",
                   help="values to try, e.g. --sweep sim.vr=[60,100,140] (repeatable; keys as "
                        "in --set)")
    add_batch_options(p, "sweep", seeds=2)
    p.set_defaults(func=cmd_sweep)

    p = sub.add_parser(
        "structure", help="compare the sample-row definitions on ps data (edges at R)",
        description="Run ps up to improve_at for each task and seed, learn the network from "
                    "the same episodes under every sample-row definition, and write "
                    "OUT/structure.csv and OUT/structure.md (edges at R beside the paper's "
                    "Table 4). Nothing after improve_at is run.")
    p.add_argument("--task", help="task(s), e.g. a,c (default: the config's, else a,c: "
                                  "Table 4's tasks)")
    add_batch_options(p, "structure", seeds=5)
    p.set_defaults(func=cmd_structure)


def build_parser() -> argparse.ArgumentParser:
    """The parser of every command."""
    parser = argparse.ArgumentParser(
        prog="pursuit-bn",
        description="Profit sharing supported by an MDL Bayesian network (Kitakoshi et al.) "
                    "in a pymunk pursuit world.",
    )
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    _add_run_parsers(sub)
    _add_batch_parsers(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit code."""
    from experiments.interrupts import Interrupted, check, handle_signals

    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        with handle_signals():
            args.func(args)
            check()  # an interrupt Python swallowed on the way still counts
    except UsageError as exc:
        print(f"pursuit-bn {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except OSError as exc:  # a file that cannot be written or read, after the checks
        print(f"pursuit-bn {args.command}: error: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt as exc:
        code = exc.exit_code if isinstance(exc, Interrupted) else 130
        print(f"pursuit-bn {args.command}: interrupted; nothing incomplete was kept",
              file=sys.stderr)
        return code
    return 0


if __name__ == "__main__":
    sys.exit(main())
