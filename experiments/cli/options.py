"""The options several ``pursuit-bn`` commands share: the config (``--config``, ``--set``),
one run's task, method and seed, and a batch's seeds, trials, workers and output folder; and
how they become a config. A value the user wrote (a config file, ``--set``, an option) always
beats a default they did not; an option and a --set that disagree are refused."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable, Iterator, Mapping, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import Any, TypeVar

from experiments.config import (
    Config,
    config_paths,
    load_config,
    parse_assignment,
    plain,
    read_toml,
)
from experiments.config.methods import MethodSpec, Task
from experiments.util.errors import ArgumentError
from learning import SampleRows

__all__ = ["BATCH_TRIALS", "MAX_SEEDS", "UsageError", "add_batch_options",
           "add_config_options", "add_run_options", "as_usage_error", "batch_config",
           "check_seed", "chosen", "config_files", "config_from_args", "given_options",
           "given_trials", "learner_arg", "note_unused", "path_arg", "refuse_written",
           "sample_rows_arg", "scenario_arg", "single_run_config", "split_list",
           "written_value"]

T = TypeVar("T")

#: Trials when neither --trials nor a config sets them: the paper's schedule (2000, the
#: improvement after 1000) for ``paper`` and ``structure``, a quick look for ``sweep``.
BATCH_TRIALS = {"paper": 2000, "sweep": 600, "structure": 2000}
#: The most seeds one command may run (each is a job held in memory until it runs).
MAX_SEEDS = 100_000


def path_arg(text: str) -> Path:
    """An option's path; an empty one is refused (``Path("")`` would silently be the
    current folder)."""
    if not text.strip():
        raise argparse.ArgumentTypeError(f"{text!r} is an empty path: give a file or folder "
                                         "(. for the current folder)")
    return Path(text)


class UsageError(Exception):
    """A problem with what the user asked for: printed as one line, exit code 2."""


#: The library's arguments the command line spells otherwise than ``--name``.
SPELLINGS = {"overrides": "--set"}


@contextmanager
def as_usage_error(spellings: Mapping[str, str] | None = None) -> Iterator[None]:
    """A ValueError raised while checking what the user asked for is a usage error; a
    library function's ``ArgumentError`` is spelled as its option (``--name``, or as
    ``SPELLINGS`` and ``spellings`` give it, e.g. ``{"folder": "DIR"}``)."""
    try:
        yield
    except ArgumentError as exc:  # a library function's argument, as its option
        spelling = {**SPELLINGS, **(spellings or {})}.get(exc.name)
        raise UsageError(exc.as_option(spelling)) from None
    except ValueError as exc:
        raise UsageError(str(exc)) from None


def config_from_args(args: argparse.Namespace, defaults: dict[str, Any] | None = None,
                     options: dict[str, tuple[str, Any]] | None = None) -> Config:
    """Config from --config and --set, the command's ``defaults`` under them and its
    explicit options (dotted key -> (option text, value)) over them."""
    with as_usage_error():
        return load_config(config_files(args), args.overrides, defaults=defaults,
                           options=options)


def given_options(**options: tuple[str, Any] | None) -> dict[str, tuple[str, Any]]:
    """The options the user gave, by dotted key (``experiment__task`` = experiment.task)."""
    return {key.replace("__", "."): value for key, value in options.items()
            if value is not None}


def single_run_config(args: argparse.Namespace, trials: int | None = None) -> Config:
    """The config of one run from --task, --method, --config, --set (and a --trials)."""
    return config_from_args(args, options=given_options(
        experiment__task=None if args.task is None else ("--task", args.task),
        experiment__method=None if args.method is None else ("--method", args.method),
        experiment__trials=None if trials is None else (f"--trials {trials}", trials)))


def check_seed(value: int, option: str = "--seed") -> int:
    """``value`` when it is a valid seed (>= 0), else a UsageError."""
    if value < 0:
        raise UsageError(f"{option} {value}: must be an integer >= 0")
    return value


def given_trials(args: argparse.Namespace) -> dict[str, tuple[str, Any]]:
    """--trials as an explicit option, when given."""
    return given_options(experiment__trials=None if args.trials is None
                         else (f"--trials {args.trials}", args.trials))


def batch_config(args: argparse.Namespace) -> Config:
    """A batch command's config (its trials default under the user's values), after checking
    --seeds, --seed-start and --workers."""
    from experiments.execute.executors import max_workers

    if not 1 <= args.seeds <= MAX_SEEDS:
        raise UsageError(f"--seeds {args.seeds}: must be an integer in 1..{MAX_SEEDS}")
    check_seed(args.seed_start, "--seed-start")
    if args.workers < 1:
        raise UsageError(f"--workers {args.workers}: must be an integer >= 1")
    if args.scheduler is None and args.workers > max_workers():
        raise UsageError(f"--workers {args.workers}: at most {max_workers()} here (4 per "
                         "core: more only slow the runs down and each takes memory)")
    return config_from_args(args, {"experiment.trials": BATCH_TRIALS[args.command]},
                            given_trials(args))


def written_value(args: argparse.Namespace, key: str, *, file: bool = True,
                  ) -> tuple[str, Any] | None:
    """(where, value) of ``key`` as the user wrote it: the last --set of it, else (with
    ``file``) the config file's; None when neither sets it."""
    for text in reversed(args.overrides):
        name, value = parse_assignment(text)
        if name == key:
            return f"--set {text.strip()}", value
    if file:
        section, _, name = key.partition(".")
        for path in reversed(config_paths(config_files(args))):  # the last file wins
            table = read_toml(path).get(section)
            if isinstance(table, dict) and name in table:
                return f"{key} = {table[name]!r} of {path}", table[name]
    return None


def refuse_written(args: argparse.Namespace, key: str, why: str,
                   allowed: Any = None) -> None:
    """ValueError when a --set gives ``key`` (other than ``allowed``) to a command that sets
    it itself (a config file's value, like any default, gives way to the command's)."""
    written = written_value(args, key, file=False)
    if written is not None and (allowed is None or plain(written[1]) != allowed):
        raise ValueError(f"{written[0]} cannot apply: {why} (leave {key} out)")


def note_unused(args: argparse.Namespace, key: str, why: str) -> None:
    """Say on stderr that the config file's ``key`` is not used (the command sets it; a
    file's value gives way, as a default does, but never without a word)."""
    written = written_value(args, key)
    if written is not None and written[0].startswith(key):
        print(f"pursuit-bn {args.command}: note: {written[0]} is not used: {why}",
              file=sys.stderr)


def chosen(args: argparse.Namespace, option: str, parse: Callable[[str, str], T],
           default: Sequence[T]) -> list[T]:
    """A comma-separated --task or --method list; when not given, the value the user wrote
    (--set, else the config file), else ``default``. An option and a --set that disagree are
    refused; an option beats the file."""
    key = f"experiment.{option}"
    with as_usage_error():
        text = getattr(args, option)
        if text is None:
            written = written_value(args, key)
            return [parse(str(written[1]), key)] if written else list(default)
        values = split_list(text, parse, f"--{option}")
        fixed = written_value(args, key, file=False)
        if fixed is not None and [parse(str(fixed[1]), key)] != values:
            raise ValueError(f"--{option} {text} and {fixed[0]} disagree; give one of them")
    return values


def split_list(text: str, parse: Callable[[str, str], T], option: str) -> list[T]:
    """A comma-separated option's values, each parsed and each once (ValueError else)."""
    items = [t.strip() for t in text.split(",") if t.strip()]
    if not items:
        raise ValueError(f"{option} {text!r}: give a comma-separated list")
    parsed = [parse(t, option) for t in items]
    if len(set(parsed)) != len(parsed):
        raise ValueError(f"{option} {text!r}: each value once")
    return parsed


def scenario_arg(name: str) -> Path:
    """``--scenario NAME``: the named world's config file (an unknown name is refused,
    naming the known ones)."""
    from experiments.config.scenarios import scenario_file

    try:
        return scenario_file(name)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def config_files(args: argparse.Namespace) -> list[Path] | None:
    """The config files in the order they merge: ``--scenario``'s first (a scenario's keys
    sit above the defaults and below every config file, ``--set`` and option the user
    gives), then the ``--config`` files; None when there are none."""
    files = [*([args.scenario] if getattr(args, "scenario", None) else []), *(args.config or [])]
    return files or None


def add_config_options(parser: argparse.ArgumentParser) -> None:
    from experiments.config.scenarios import scenario_names

    parser.add_argument("--scenario", type=scenario_arg, metavar="NAME",
                        help="a named world (docs/worlds.md): "
                             f"{', '.join(scenario_names())}; its keys sit below --config "
                             "files and --set (default: none, the paper's world)")
    parser.add_argument("--config", type=path_arg, action="append", metavar="FILE.toml",
                        help="a TOML config file (see `pursuit-bn config --toml`; "
                             "repeatable: the files merge in order, a later one's keys "
                             "winning)")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                        dest="overrides",
                        help="override one key with a TOML value, e.g. --set sim.vr=100 "
                             "(repeatable; keys as in run.json's config; an option such as "
                             "--trials that disagrees with it is refused)")


def add_run_options(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--task", choices=[t.value for t in Task],
                        help="a = static EA, b = fleeing EA, c = random EA (default: config)")
    parser.add_argument("--method",
                        help="ps = profit sharing (PM), ps+bn = with the BN (PM1); q, q+bn "
                             "(Q-learning), sarsa, sarsa+bn, or package.module:Class[+bn] "
                             "for your own learner (docs/learners.md); default: config")
    parser.add_argument("--seed", type=int, default=0, help="the run's seed (default 0)")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    add_config_options(parser)


def add_batch_options(parser: argparse.ArgumentParser, command: str, seeds: int) -> None:
    from experiments.execute.executors import default_workers

    parser.add_argument("--seeds", type=int, default=seeds,
                        help=f"seeds per task and method (default {seeds}): S..S+N-1")
    parser.add_argument("--seed-start", type=int, default=0, metavar="S",
                        help="the first seed (default 0), so array jobs can split the seeds")
    parser.add_argument("--trials", type=int,
                        help=f"trials per run (default: the config's, else "
                             f"{BATCH_TRIALS[command]}; the paper: 2000)")
    parser.add_argument("--workers", type=int, default=default_workers(),
                        help="local worker processes (default: all cores, here "
                             f"{default_workers()}); 1 = in this process, with a progress "
                             "bar over trials")
    parser.add_argument("--scheduler", metavar="ADDR",
                        help="run on an existing Dask cluster, e.g. tcp://host:8786 "
                             "(needs pip install 'pursuit-bn[cluster]')")
    parser.add_argument("--quiet", action="store_true", help="no progress bars")
    parser.add_argument("--out", type=path_arg, default=Path(command),
                        help=f"output folder (default: {command})")
    add_config_options(parser)


def sample_rows_arg(text: str | None) -> tuple[SampleRows, ...]:
    """--sample-rows: the definitions the runs with the improvement use (a family)."""
    if text is None:
        return ()

    def parse(item: str, option: str) -> SampleRows:
        try:
            return SampleRows(item)
        except ValueError:
            raise ValueError(f"{option} {item!r}: must be one of "
                             f"{', '.join(r.value for r in SampleRows)}") from None

    return tuple(split_list(text, parse, "--sample-rows"))


def learner_arg(text: str, option: str) -> str:
    """A learner's name (built-in or package.module:Class), checked."""
    return MethodSpec.parse(text, option).learner
