"""The options several ``pursuit-bn`` commands share: the config (``--config``, ``--set``),
one run's task, method and seed, and a batch's seeds, trials, workers and output folder."""

from __future__ import annotations

import argparse
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from experiments.methods import PAPER_METHODS, Task

__all__ = ["BATCH_TRIALS", "UsageError", "add_batch_options", "add_config_options",
           "add_run_options", "as_usage_error"]

#: Trials when neither --trials nor a config sets them: a quick look by default (the
#: paper's 2000 for ``structure``, whose point is Table 4).
BATCH_TRIALS = {"paper": 600, "sweep": 600, "structure": 2000}


class UsageError(Exception):
    """A problem with what the user asked for: printed as one line, exit code 2."""


@contextmanager
def as_usage_error() -> Iterator[None]:
    """A ValueError raised while checking what the user asked for is a usage error."""
    try:
        yield
    except ValueError as exc:
        raise UsageError(str(exc)) from None


def add_config_options(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--config", type=Path, metavar="FILE.toml",
                        help="a TOML config file (see `pursuit-bn config --toml`)")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                        dest="overrides",
                        help="override one key with a TOML value, e.g. --set sim.vr=100 "
                             "(repeatable; keys as in run.json's config; an option such as "
                             "--trials that disagrees with it is refused)")


def add_run_options(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--task", choices=[t.value for t in Task],
                        help="a = static EA, b = fleeing EA, c = random EA (default: config)")
    parser.add_argument("--method", choices=[m.name for m in PAPER_METHODS],
                        help="ps = profit sharing (PM), ps+bn = with the BN (PM1)")
    parser.add_argument("--seed", type=int, default=0, help="the run's seed (default 0)")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    add_config_options(parser)


def add_batch_options(parser: argparse.ArgumentParser, command: str, seeds: int) -> None:
    from experiments.executors import default_workers

    parser.add_argument("--seeds", type=int, default=seeds,
                        help=f"seeds 0..N-1 per task and method (default {seeds})")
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
    parser.add_argument("--out", type=Path, default=Path(command),
                        help=f"output folder (default: {command})")
    add_config_options(parser)
