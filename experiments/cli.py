"""The ``pursuit-bn`` command line: it parses the options, builds the typed arguments and
calls one function per command (``experiments.commands``). Bad options or values end with a
one-line message naming what to fix, exit code 2, and nothing written."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import Any, TypeVar

from experiments.cli_options import (
    BATCH_TRIALS,
    add_batch_options,
    add_run_options,
)
from experiments.config import Config, load_config, with_method, with_task
from experiments.methods import PAPER_METHODS, MethodSpec, Task

__all__ = ["build_parser", "main"]

T = TypeVar("T")


class UsageError(Exception):
    """A problem with what the user asked for: printed as one line, exit code 2."""


@contextmanager
def _as_usage_error() -> Iterator[None]:
    """A ValueError raised while checking what the user asked for is a usage error."""
    try:
        yield
    except ValueError as exc:
        raise UsageError(str(exc)) from None


def _config(args: argparse.Namespace, defaults: dict[str, Any] | None = None,
            options: dict[str, tuple[str, Any]] | None = None) -> Config:
    """Config from --config and --set, the command's ``defaults`` under them and its
    explicit options (dotted key -> (option text, value)) over them."""
    with _as_usage_error():
        return load_config(args.config, args.overrides, defaults=defaults, options=options)


def _given(**options: tuple[str, Any] | None) -> dict[str, tuple[str, Any]]:
    """The options the user gave, by dotted key (``experiment__task`` = experiment.task)."""
    return {key.replace("__", "."): value for key, value in options.items()
            if value is not None}


def _seed(value: int) -> int:
    if value < 0:
        raise UsageError(f"--seed {value}: must be an integer >= 0")
    return value


def _split_list(text: str, parse: Callable[[str, str], T], option: str) -> list[T]:
    items = [t.strip() for t in text.split(",") if t.strip()]
    if not items:
        raise UsageError(f"{option} {text!r}: give a comma-separated list")
    with _as_usage_error():
        parsed = [parse(t, option) for t in items]
    if len(set(parsed)) != len(parsed):
        raise UsageError(f"{option} {text!r}: each value once")
    return parsed


def _single_run_config(args: argparse.Namespace, trials: int | None = None) -> Config:
    return _config(args, options=_given(
        experiment__task=None if args.task is None else ("--task", args.task),
        experiment__method=None if args.method is None else ("--method", args.method),
        experiment__trials=None if trials is None else (f"--trials {trials}", trials)))


def cmd_run(args: argparse.Namespace) -> None:
    from experiments.commands.run import run_command

    config = _single_run_config(args, trials=args.trials)
    with _as_usage_error():
        run_command(config, _seed(args.seed), args.out, quiet=args.quiet)


def cmd_record(args: argparse.Namespace) -> None:
    from experiments.commands.record import record_command
    from renderers import VideoOptions

    config = _single_run_config(args)
    seed = _seed(args.seed)
    with _as_usage_error():
        options = VideoOptions(fps=args.fps, frame_skip=args.frame_skip, scale=args.scale)
        record_command(config, seed, args.trials, args.out, suffix=f".{args.format}",
                       options=options, quiet=args.quiet)


def cmd_config(args: argparse.Namespace) -> None:
    from experiments.commands.config import config_command

    with _as_usage_error():
        config_command(args.toml)


#: The most seeds one command may run (each is a job held in memory until it runs).
MAX_SEEDS = 100_000


def _batch_config(args: argparse.Namespace) -> Config:
    from experiments.executors import max_workers

    if not 1 <= args.seeds <= MAX_SEEDS:
        raise UsageError(f"--seeds {args.seeds}: must be an integer in 1..{MAX_SEEDS}")
    if args.workers < 1:
        raise UsageError(f"--workers {args.workers}: must be an integer >= 1")
    if args.scheduler is None and args.workers > max_workers():
        raise UsageError(f"--workers {args.workers}: at most {max_workers()} here (4 per "
                         "core: more only slow the runs down and each takes memory)")
    return _config(args, {"experiment.trials": BATCH_TRIALS[args.command]}, _trials(args))


def _trials(args: argparse.Namespace) -> dict[str, tuple[str, Any]]:
    return _given(experiment__trials=None if args.trials is None
                  else (f"--trials {args.trials}", args.trials))


def cmd_paper(args: argparse.Namespace) -> None:
    from experiments.commands.paper import paper_command

    config = _batch_config(args)
    with _as_usage_error():
        paper_command(config, args.seeds, args.out, workers=args.workers,
                      scheduler=args.scheduler, quiet=args.quiet)


def cmd_report(args: argparse.Namespace) -> None:
    from experiments.commands.report import REPORT_FILE, report_command

    with _as_usage_error():
        written = report_command(args.dir, figures=not args.no_figures)
    print(f"wrote {len(written)} files; {args.dir / REPORT_FILE}")


def cmd_sweep(args: argparse.Namespace) -> None:
    from experiments.commands.sweep import parse_sweeps, sweep_command, sweep_points

    _batch_config(args)  # the options and the fixed config are valid
    tasks = _split_list(args.task, Task.parse, "--task")
    methods = _split_list(args.method, MethodSpec.parse, "--method")
    if not args.sweeps:
        raise UsageError("give at least one --sweep KEY=[V1, V2, ...]")
    with _as_usage_error():
        sweeps = parse_sweeps(args.sweeps, args.overrides)
        points = sweep_points(sweeps, tasks, args.config, args.overrides,
                              defaults={"experiment.trials": BATCH_TRIALS["sweep"]},
                              options=_trials(args))
        sweep_command(points, methods, args.seeds, args.out, workers=args.workers,
                      scheduler=args.scheduler, quiet=args.quiet)


def cmd_structure(args: argparse.Namespace) -> None:
    from experiments.commands.structure import structure_command

    base = with_method(_batch_config(args), PAPER_METHODS[0])
    configs = [with_task(base, t) for t in _split_list(args.task, Task.parse, "--task")]
    with _as_usage_error():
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
    p.add_argument("--task", default="b", help="task(s), e.g. b or a,b,c (default b)")
    p.add_argument("--method", default="ps,ps+bn",
                   help="method(s): ps, ps+bn or ps,ps+bn (default ps,ps+bn)")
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
    p.add_argument("--task", default="a,c",
                   help="task(s), e.g. a,c (default a,c: Table 4's tasks)")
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
