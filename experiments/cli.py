"""The ``pursuit-bn`` command: ``run`` one schedule, ``config`` to list or write the keys.
Bad options or values end with a one-line message naming what to fix, exit code 2, and
nothing written."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable, Sequence
from pathlib import Path

from experiments.config import Config, describe_keys, load_config, to_toml
from experiments.run import run, set_summary

__all__ = ["main"]


class UsageError(Exception):
    """A problem with what the user asked for: printed as one line, exit code 2."""


def _add_config_options(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--config", type=Path, metavar="FILE.toml",
                        help="a TOML config file (see `pursuit-bn config --toml`)")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                        dest="overrides",
                        help="override one key with a TOML value, e.g. --set sim.vr=100 "
                             "(repeatable; keys as in run.json's config)")


def _config_from(args: argparse.Namespace, *extra: str) -> Config:
    """Config from --config and --set, with the explicit options (``extra``) applied last."""
    try:
        return load_config(args.config, [*args.overrides, *extra])
    except ValueError as exc:
        raise UsageError(str(exc)) from None


def _progress(
    total: int, desc: str, quiet: bool
) -> tuple[Callable[[int], None], Callable[[], None]]:
    from tqdm import tqdm

    bar = tqdm(total=total, desc=desc, unit="trial", file=sys.stderr, disable=quiet,
               dynamic_ncols=True, leave=False)
    return bar.update, bar.close


def format_sets(sets: list[dict[str, object]]) -> str:
    """The per-set summary as an aligned text table."""
    lines = [f"{'set':>4} {'trials':>6} {'success':>8} {'steps(success)':>15} {'steps(all)':>11}"]
    for s in sets:
        mean_success = s["mean_steps_success"]
        shown = f"{mean_success:15.1f}" if isinstance(mean_success, float) else f"{'':>15}"
        lines.append(f"{s['set']:>4} {s['trials']:>6} {s['success_rate']:>8.2f} {shown} "
                     f"{s['mean_steps_all']:>11.1f}")
    return "\n".join(lines)


def _single_run_config(args: argparse.Namespace, trials: int | None = None) -> Config:
    """The config of ``run`` / ``record``: --config and --set, then --task, --method and
    ``trials`` when given; and a check of --seed."""
    extra = []
    if args.task is not None:
        extra.append(f'experiment.task="{args.task}"')
    if args.method is not None:
        extra.append(f'experiment.method="{args.method}"')
    if trials is not None:
        extra.append(f"experiment.trials={trials}")
    if args.seed < 0:
        raise UsageError(f"--seed {args.seed}: must be an integer >= 0")
    return _config_from(args, *extra)


def cmd_run(args: argparse.Namespace) -> int:
    from experiments.store import write_run

    config = _single_run_config(args, trials=args.trials)
    exp = config.experiment
    update, close = _progress(exp.trials, f"{exp.task} {exp.method} s{args.seed}", args.quiet)
    try:
        result = run(config, args.seed, progress=update)
    finally:
        close()
    folder = write_run(result, args.out)
    print(format_sets(set_summary(result.records)))
    if result.improvement is not None:
        imp = result.improvement
        print(f"BN after trial {exp.split}: {imp.n_samples} samples, {len(imp.edges)} edges, "
              f"{imp.edges_at_r} at R, {len(imp.boosted)} pairs boosted")
    print(f"wrote {folder}")
    return 0


def cmd_record(args: argparse.Namespace) -> int:
    from experiments.record import parse_trials, record_trials
    from renderers import VideoOptions

    config = _single_run_config(args)
    try:
        items = parse_trials(args.trials, config.experiment.trials)
        options = VideoOptions(fps=args.fps, frame_skip=args.frame_skip, scale=args.scale)
    except ValueError as exc:
        raise UsageError(str(exc)) from None
    exp = config.experiment
    passes = 2 if any(isinstance(i, str) for i in items) else 1
    update, close = _progress(passes * exp.trials, f"{exp.task} {exp.method} s{args.seed}",
                              args.quiet)
    try:
        paths = record_trials(config, args.seed, items, args.out, suffix=f".{args.format}",
                              options=options, progress=update)
    except ValueError as exc:  # a selector that matches no trial
        raise UsageError(str(exc)) from None
    finally:
        close()
    for path in paths:
        print(f"wrote {path}")
    return 0


def cmd_config(args: argparse.Namespace) -> int:
    if args.toml is not None:
        from experiments.store import write_atomic

        text = to_toml()
        if str(args.toml) == "-":
            sys.stdout.write(text)
        else:
            write_atomic(args.toml, text)
            print(f"wrote {args.toml}")
        return 0
    rows = describe_keys()
    width = max(len(r[0]) for r in rows)
    for key, default, allowed, meaning in rows:
        print(f"{key:<{width}}  = {default:<22} [{allowed}]\n{'':<{width}}    {meaning}")
    return 0


# --- paper, report, sweep (batches of runs on an executor) -------------------------------


def _add_batch_options(parser: argparse.ArgumentParser, seeds: int, trials: int) -> None:
    from experiments.executors import default_workers

    parser.add_argument("--seeds", type=int, default=seeds,
                        help=f"seeds 0..N-1 per task and method (default {seeds})")
    parser.add_argument("--trials", type=int, default=trials,
                        help=f"trials per run (default {trials}; the paper: 2000)")
    parser.add_argument("--workers", type=int, default=default_workers(),
                        help="local worker processes (default: all cores, here "
                             f"{default_workers()}); 1 = in this process, with a progress "
                             "bar over trials")
    parser.add_argument("--scheduler", metavar="ADDR",
                        help="run on an existing Dask cluster, e.g. tcp://host:8786 "
                             "(needs pip install 'pursuit-bn[cluster]')")
    parser.add_argument("--quiet", action="store_true", help="no progress bars")
    _add_config_options(parser)


def _check_batch(args: argparse.Namespace) -> None:
    if args.seeds < 1:
        raise UsageError(f"--seeds {args.seeds}: must be an integer >= 1")
    if args.workers < 1:
        raise UsageError(f"--workers {args.workers}: must be an integer >= 1")


def cmd_paper(args: argparse.Namespace) -> int:
    from experiments.paper import run_paper

    _check_batch(args)
    config = _config_from(args, f"experiment.trials={args.trials}")
    try:
        outcome = run_paper(config, args.seeds, args.out, workers=args.workers,
                            scheduler=args.scheduler, quiet=args.quiet)
    except ValueError as exc:
        raise UsageError(str(exc)) from None
    t = outcome.timing
    skipped = len(outcome.folders) - len(outcome.ran)
    print(f"{len(outcome.ran)} runs done, {skipped} already complete; wall "
          f"{t['wall_seconds']:.1f} s for the runs (trial loops {t['trial_loop_seconds']:.1f} s"
          f" over {t['workers']} workers), report {t['report_seconds']:.1f} s")
    print(f"wrote {args.out / 'report.md'}")
    return 0


def cmd_report(args: argparse.Namespace) -> int:
    from experiments.report import build_report

    try:
        written = build_report(args.dir, figures=not args.no_figures)
    except ValueError as exc:
        raise UsageError(str(exc)) from None
    print(f"wrote {len(written)} files; {args.dir / 'report.md'}")
    return 0


def _split_list(text: str, allowed: Sequence[str], option: str) -> list[str]:
    items = [t.strip() for t in text.split(",") if t.strip()]
    bad = [t for t in items if t not in allowed]
    if bad or not items or len(set(items)) != len(items):
        raise UsageError(f"{option} {text!r}: give a comma-separated list of "
                         f"{', '.join(allowed)} (each once)")
    return items


def cmd_sweep(args: argparse.Namespace) -> int:
    from experiments.config import METHODS, TASKS
    from experiments.sweep import parse_sweeps, run_sweep, sweep_points

    _check_batch(args)
    tasks = _split_list(args.task, list(TASKS), "--task")
    methods = _split_list(args.method, list(METHODS), "--method")
    if not args.sweeps:
        raise UsageError("give at least one --sweep KEY=[V1, V2, ...]")
    try:
        sweeps = parse_sweeps(args.sweeps, args.overrides)
        points = sweep_points(sweeps, tasks, args.config,
                              [*args.overrides, f"experiment.trials={args.trials}"])
        written = run_sweep(points, methods, args.seeds, args.out, workers=args.workers,
                            scheduler=args.scheduler, quiet=args.quiet)
    except ValueError as exc:
        raise UsageError(str(exc)) from None
    n_runs = len(points) * len(methods) * args.seeds
    print(f"{len(points)} grid points x tasks, {n_runs} runs; wrote {written[0]} and "
          f"{len(written) - 1} figures")
    return 0


def cmd_structure(args: argparse.Namespace) -> int:
    from experiments.config import TASKS, to_dict
    from experiments.executors import open_executor, run_jobs
    from experiments.store import write_atomic
    from experiments.structure import structure_csv, structure_study, summarize

    _check_batch(args)
    tasks = _split_list(args.task, list(TASKS), "--task")
    configs = {t: _config_from(args, f"experiment.trials={args.trials}",
                               f'experiment.task="{t}"', 'experiment.method="ps"')
               for t in tasks}
    jobs = [(to_dict(configs[t]), seed) for t in tasks for seed in range(args.seeds)]
    try:
        with open_executor(args.workers, args.scheduler) as executor:
            results = run_jobs(executor, structure_study, jobs, desc="structure",
                               quiet=args.quiet)
    except ValueError as exc:
        raise UsageError(str(exc)) from None
    rows = [row for result in results for row in result]
    table = summarize(rows, paper={"a": 8, "c": 1})
    write_atomic(args.out / "structure.csv", structure_csv(rows))
    write_atomic(args.out / "structure.md", table)
    print(table, end="")
    print(f"wrote {args.out / 'structure.csv'} and {args.out / 'structure.md'}")
    return 0


def _add_batch_parsers(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p_paper = sub.add_parser(
        "paper", help="the paper's experiment: tasks a, b, c x ps, ps+bn x seeds, and report",
        description="Run tasks a, b, c with ps and ps+bn for seeds 0..N-1 (per task and "
                    "seed the shared prefix runs once, then ps and ps+bn continue as two "
                    "jobs), skip runs already complete in OUT, and write OUT/report.md, "
                    "OUT/sets.csv, OUT/figures/.")
    _add_batch_options(p_paper, seeds=2, trials=600)
    p_paper.add_argument("--out", type=Path, default=Path("paper"),
                         help="output folder (default: paper)")
    p_paper.set_defaults(func=cmd_paper)

    p_report = sub.add_parser(
        "report", help="rebuild report.md, sets.csv and the figures from run folders",
        description="Rebuild DIR/report.md, DIR/sets.csv and DIR/figures/ from the complete "
                    "run folders in DIR (as `pursuit-bn paper` writes them).")
    p_report.add_argument("dir", type=Path, metavar="DIR", help="a folder of run folders")
    p_report.add_argument("--no-figures", action="store_true", help="tables only")
    p_report.set_defaults(func=cmd_report)

    p_sweep = sub.add_parser(
        "sweep", help="run a grid of config values x methods x seeds, CSV and plots",
        description="Run every combination of the --sweep values for each task, method and "
                    "seed, skip runs already complete in OUT, and write OUT/sweep.csv (one "
                    "row per run x set, swept keys as columns) and OUT/figures/ (success "
                    "rate after improve_at vs each key; a heatmap when two are swept).")
    p_sweep.add_argument("--task", default="b", help="task(s), e.g. b or a,b,c (default b)")
    p_sweep.add_argument("--method", default="ps,ps+bn",
                         help="method(s): ps, ps+bn or ps,ps+bn (default ps,ps+bn)")
    p_sweep.add_argument("--sweep", action="append", default=[], dest="sweeps",
                         metavar="KEY=TOML_ARRAY",
                         help="values to try, e.g. --sweep sim.vr=[60,100,140] (repeatable; "
                              "keys as in --set)")
    _add_batch_options(p_sweep, seeds=2, trials=600)
    p_sweep.add_argument("--out", type=Path, default=Path("sweep"),
                         help="output folder (default: sweep)")
    p_sweep.set_defaults(func=cmd_sweep)

    p_structure = sub.add_parser(
        "structure", help="compare the sample-row definitions on ps data (edges at R)",
        description="Run ps up to improve_at for each task and seed, learn the network from "
                    "the same episodes under every sample-row definition, and write "
                    "OUT/structure.csv and OUT/structure.md (edges at R beside the paper's "
                    "Table 4). Nothing after improve_at is run.")
    p_structure.add_argument("--task", default="a,c",
                             help="task(s), e.g. a,c (default a,c: Table 4's tasks)")
    _add_batch_options(p_structure, seeds=5, trials=2000)
    p_structure.add_argument("--out", type=Path, default=Path("structure"),
                             help="output folder (default: structure)")
    p_structure.set_defaults(func=cmd_structure)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="pursuit-bn",
        description="Profit sharing supported by an MDL Bayesian network (Kitakoshi et al.) "
                    "in a pymunk pursuit world.",
    )
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    p_run = sub.add_parser("run", help="run one task / method / seed and write its files",
                           description="Run one schedule (task, method, seed) and write "
                                       "trials.csv, run.json, strengths.csv, timing.json "
                                       "into OUT/<task>-<method>-s<seed>-<hash>/.")
    p_run.add_argument("--task", choices=["a", "b", "c"],
                       help="a = static EA, b = fleeing EA, c = random EA (default: config)")
    p_run.add_argument("--method", choices=["ps", "ps+bn"],
                       help="ps = profit sharing (PM), ps+bn = with the BN (PM1)")
    p_run.add_argument("--seed", type=int, default=0, help="the run's seed (default 0)")
    p_run.add_argument("--trials", type=int, help="number of trials (default: config, 2000)")
    p_run.add_argument("--out", type=Path, default=Path("results"),
                       help="folder for the run folder (default: results)")
    p_run.add_argument("--quiet", action="store_true", help="no progress bar")
    _add_config_options(p_run)
    p_run.set_defaults(func=cmd_run)

    p_record = sub.add_parser(
        "record", help="write videos of chosen trials of a run",
        description="Replay a run's schedule headless (only the chosen trials record a "
                    "trajectory) and write one video per chosen trial into OUT, named "
                    "<task>-<method>-s<seed>-<config hash>-t<trial>.",
    )
    p_record.add_argument("--task", choices=["a", "b", "c"], help="the task (default: config)")
    p_record.add_argument("--method", choices=["ps", "ps+bn"], help="the method")
    p_record.add_argument("--seed", type=int, default=0, help="the run's seed (default 0)")
    p_record.add_argument("--trials", required=True, metavar="LIST",
                          help="trial numbers and/or selectors, comma-separated, e.g. "
                               "1,1000,2000 or last-success (selectors: first-success, "
                               "last-success, first-failure, last-failure, fastest-success)")
    p_record.add_argument("--out", type=Path, default=Path("videos"),
                          help="folder for the videos (default: videos)")
    p_record.add_argument("--format", choices=["mp4", "gif"], default="mp4",
                          help="video format (default mp4)")
    p_record.add_argument("--fps", type=float, default=30.0, help="frames per second (30)")
    p_record.add_argument("--frame-skip", type=int, default=1,
                          help="draw every k-th step (1); first and last always drawn")
    p_record.add_argument("--scale", type=float, default=1.0,
                          help="pixels per world unit (1.0 gives 500 px of arena)")
    p_record.add_argument("--quiet", action="store_true", help="no progress bar")
    _add_config_options(p_record)
    p_record.set_defaults(func=cmd_record)

    p_config = sub.add_parser("config", help="list every config key, or write the defaults",
                              description="Print every key with its default, allowed range "
                                          "and meaning.")
    p_config.add_argument("--toml", type=Path, metavar="FILE",
                          help="write the defaults as a TOML file to start from ('-' = stdout)")
    p_config.set_defaults(func=cmd_config)

    _add_batch_parsers(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        code: int = args.func(args)
    except UsageError as exc:
        print(f"pursuit-bn {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"pursuit-bn {args.command}: interrupted; nothing incomplete was kept",
              file=sys.stderr)
        return 130
    return code


if __name__ == "__main__":
    sys.exit(main())
