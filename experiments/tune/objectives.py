"""The objectives of ``pursuit-bn tune``: one number per point from its runs (every task and
seed of the point, read back as ``RunData``), to maximise or minimise. ``partial``
objectives can also be computed on a point's first sets, which pruning needs.

- ``success``: the mean over runs of the success rate over the last half of the trials.
- ``steps``: per task the mean over seeds of each seed's mean steps of its successful
  trials, then the mean over tasks; a task with no success in any seed is worst
  (``WORST_STEPS``).
- ``paper-pm``: the distance of the baseline (ps) to what the paper reports of its PM
  (``paper_pm_terms``).
- ``package.module:function``: a user's ``function(runs) -> float``; its ``direction``
  attribute says "maximize" or "minimize" (default), ``partial = True`` allows pruning."""

from __future__ import annotations

import dataclasses
import importlib
import math
import numbers
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from experiments.config import Config
from experiments.config.methods import PS, Task
from experiments.config.paper_reference import PAPER_EDGES_AT_R, PAPER_STEPS
from experiments.run.metrics import after, before, mean_steps_success, success_rate
from experiments.store.rundata import RunData
from experiments.util.errors import ArgumentError
from learning import UserCodeError, call_user

__all__ = [
    "BUILTIN",
    "OBJECTIVE_DOCS",
    "PAPER_PM_WEIGHTS",
    "WORST_STEPS",
    "Objective",
    "finite_value",
    "last_half_success",
    "make_objective",
    "mean_steps",
    "paper_pm_terms",
    "per_seed",
    "truncated",
]

Runs = Sequence[RunData]
#: paper-pm's weights (the space file's [objective] table) and their defaults.
PAPER_PM_WEIGHTS = {"w_s": 1.0, "w_a": 1.0, "w_t": 1.0, "w_b": 1.0}
PAPER_TRIALS, PAPER_SPLIT, PAPER_SET_10 = 2000, 1000, (901, 1000)
#: ``steps`` of a task that never succeeded: more than any trial can last (a trial ends when
#: the energy is gone). Finite, because the median pruner's percentile of an infinity is NaN.
WORST_STEPS = 1e9
#: Task (a) learnt well before improve_at: the set-10 success rate asked of it.
TARGET_SET_10 = 0.7


@dataclass(frozen=True)
class Objective:
    """A named objective: its value over a point's runs, direction, and whether it can be
    computed on the first sets of the runs (intermediate values for pruning)."""

    name: str
    direction: str
    value: Callable[[Runs], float]
    partial: bool
    tasks: tuple[Task, ...] = ()  # the tasks it runs unless --task says otherwise
    check: Callable[[Config], None] = lambda config: None  # refuses a config it cannot use
    terms: Callable[[Runs], dict[str, float]] | None = None  # parts shown in tune.md


def last_half_success(runs: Runs) -> float:
    """Mean over runs of the success rate of the last half of each run's trials."""
    rates = [success_rate(r.records[len(r.records) // 2:]) for r in runs]
    present = [x for x in rates if x is not None]
    return math.fsum(present) / len(present) if present else 0.0


def _mean(values: Sequence[float | None]) -> float | None:
    present = [v for v in values if v is not None]
    return math.fsum(present) / len(present) if present else None


def mean_steps(runs: Runs) -> float:
    """Per task, the mean over seeds of each seed's mean steps of its successful trials
    (seeds without one left out); the mean over tasks; ``WORST_STEPS`` when a task has no
    success in any seed."""
    per_task = []
    for task in sorted({r.task for r in runs}):
        steps = _mean([mean_steps_success(r.records) for r in runs if r.task == task])
        if steps is None:
            return WORST_STEPS
        per_task.append(steps)
    return math.fsum(per_task) / len(per_task) if per_task else WORST_STEPS


def _edges(runs: Runs, task: Task) -> float | None:
    """ē: the mean over seeds of the shadow network's edges at R."""
    found = [r.shadow_bn.edges_at_r for r in runs if r.task == task and r.shadow_bn]
    return math.fsum(found) / len(found) if found else None


def paper_pm_terms(runs: Runs, weights: Mapping[str, float],
                   edges_c: float | None = None) -> dict[str, float]:
    """paper-pm's weighted terms, over the tasks that ``runs`` hold (ps, 2000 trials):
    ``steps`` w_s Σ |m̄ − p| / p over each task's two halves (a half with no success in any
    seed counts 1), ``set 10`` w_a max(0, 0.7 − s̄ₐ) / 0.7, ``table 4`` w_t (|ē_a − 8| / 8 +
    |ē_c − 1|), ``(b) represented`` w_b max(0, 2 − ē_b, ē_c − ē_b), with ``edges_c`` for ē_c
    when (c) is not among the runs."""
    tasks = {r.task for r in runs}
    terms = {"steps": 0.0}
    for task in sorted(tasks):
        for half, cut in enumerate((before, after)):
            paper = PAPER_STEPS[task][PS][half]
            m = _mean([mean_steps_success(cut(r.records, r.split)) for r in runs
                       if r.task == task])
            terms["steps"] += 1.0 if m is None else abs(m - paper) / paper
    terms["steps"] *= weights["w_s"]
    if Task.A in tasks:
        first, last = PAPER_SET_10
        s_a = _mean([success_rate([t for t in r.records if first <= t.trial <= last])
                     for r in runs if r.task == Task.A]) or 0.0
        terms["set 10"] = weights["w_a"] * max(0.0, TARGET_SET_10 - s_a) / TARGET_SET_10
    e = {t: _edges(runs, t) for t in tasks}
    if Task.C in tasks:
        edges_c = e[Task.C]
    if tasks & {Task.A, Task.C}:
        table4 = 0.0
        if Task.A in tasks:
            table4 += abs((e[Task.A] or 0.0) - PAPER_EDGES_AT_R[Task.A]) / PAPER_EDGES_AT_R[Task.A]
        if Task.C in tasks:
            table4 += abs((e[Task.C] or 0.0) - PAPER_EDGES_AT_R[Task.C])
        terms["table 4"] = weights["w_t"] * table4
    if Task.B in tasks:
        e_b = e[Task.B] or 0.0
        terms["(b) represented"] = weights["w_b"] * max(0.0, 2.0 - e_b, (edges_c or 0.0) - e_b)
    return terms


def _check_paper(config: Config) -> None:
    exp = config.experiment
    if exp.method != PS:
        raise ValueError(f"objective paper-pm measures the baseline (ps) against the paper's "
                         f"PM, never the improvement: use the method ps, not {exp.method}")
    if (exp.trials, exp.split) != (PAPER_TRIALS, PAPER_SPLIT):
        raise ValueError(f"objective paper-pm compares with the paper's {PAPER_TRIALS} trials "
                         f"split at {PAPER_SPLIT}; these runs have {exp.trials} split at "
                         f"{exp.split} (use {PAPER_TRIALS} trials)")
    if not exp.shadow_bn:
        raise ValueError("objective paper-pm needs experiment.shadow_bn = true (Table 4's "
                         "edges at R come from the network a ps run learns at improve_at)")


def _weights(table: Mapping[str, Any]) -> dict[str, float]:
    unknown = sorted(set(table) - set(PAPER_PM_WEIGHTS))
    if unknown:
        raise ValueError(f"[objective] {', '.join(unknown)}: paper-pm's weights are "
                         f"{', '.join(PAPER_PM_WEIGHTS)}")
    weights = {**PAPER_PM_WEIGHTS, **table}
    for name, w in weights.items():
        if isinstance(w, bool) or not isinstance(w, int | float) or not 0 <= w < math.inf:
            raise ValueError(f"[objective] {name} = {w!r}: must be a number >= 0")
    return {k: float(v) for k, v in weights.items()}


def _user(name: str) -> Objective:
    module_name, _, attr = name.partition(":")
    try:
        fn = getattr(importlib.import_module(module_name), attr)
    except Exception as exc:  # the user's module: any failure to load it is one line
        raise ArgumentError("objective", name, f"cannot load it ({type(exc).__name__}: "
                            f"{exc})") from None
    direction = getattr(fn, "direction", "minimize")
    if not callable(fn) or direction not in ("minimize", "maximize"):
        raise ArgumentError("objective", name, "must be a function of the runs with "
                            "direction = 'minimize' or 'maximize'")

    def value(runs: Runs) -> float:
        return finite_value(f"objective {name}", call_user(f"objective {name}", fn, runs))

    return Objective(name, direction, value, partial=bool(getattr(fn, "partial", False)))


def finite_value(name: str, value: Any) -> float:
    """``value`` as a float when it is a finite real number (numpy's too), else a
    ``UserCodeError`` naming ``name`` and the value.

    >>> finite_value("f", 3), finite_value("f", np.float32(0.5))
    (3.0, 0.5)
    >>> finite_value("f", float("nan"))
    Traceback (most recent call last):
    ...
    learning.user_code.UserCodeError: f returned nan: must be a finite number (fix the function)
    """
    if (isinstance(value, numbers.Real) and not isinstance(value, bool | np.bool_)
            and math.isfinite(value)):
        return float(value)
    raise UserCodeError(f"{name} returned {value!r}: must be a finite number (fix the function)")


BUILTIN = ("success", "steps", "paper-pm")
#: What each objective measures (for --help and tune.md).
OBJECTIVE_DOCS = {
    "success": "the mean over the point's runs (tasks x seeds) of the success rate over the "
               "last half of each run's trials (higher is better); after set j, the same over the "
               "first j sets",
    "steps": "per task, the mean over seeds of each seed's mean steps of its successful "
             "trials, then the mean over tasks (lower is better; a task with no success "
             "in any seed is worst: 1e9); after set j, the same over the first j sets",
    "paper-pm": "the distance of ps to the paper's PM at 2000 trials (lower is better): w_s * sum "
                "over each task's two halves of |m - p| / p (m: mean over seeds of each "
                "seed's mean steps of successful trials; p: Tables 2-3; no success in any "
                "seed: 1) + w_a * max(0, 0.7 - s_a) / 0.7 (s_a: task (a)'s set-10 success) "
                "+ w_t * (|e_a - 8| / 8 + |e_c - 1|) + w_b * max(0, 2 - e_b, e_c - e_b) "
                "(e: mean edges at R of the shadow network at improve_at, Table 4); only "
                "the terms of the tasks run, e_c from the fixed config when (c) is not; "
                "weights in the space file's [objective] table (default 1); never pruned",
    "user": "package.module:function, called with the point's runs (a list of "
            "experiments.store.rundir.RunData) and returning a float; its attribute direction = "
            "'maximize' or 'minimize' (default), partial = True to allow pruning",
}


def make_objective(name: str, table: Mapping[str, Any] | None = None,
                   edges_c: float | None = None) -> Objective:
    """The objective called ``name`` (``BUILTIN`` or ``package.module:function``);
    ``table`` is the space file's [objective] table (paper-pm's weights; others take none),
    ``edges_c`` paper-pm's ē_c when task (c) is not run."""
    table = dict(table or {})
    if name != "paper-pm" and table:
        raise ValueError(f"[objective] holds paper-pm's weights; objective {name} takes none")
    if name == "success":
        return Objective(name, "maximize", last_half_success, partial=True)
    if name == "steps":
        return Objective(name, "minimize", mean_steps, partial=True)
    if name == "paper-pm":
        weights = _weights(table)
        return Objective(
            name, "minimize",
            lambda runs: math.fsum(paper_pm_terms(runs, weights, edges_c).values()),
            partial=False, tasks=(Task.A, Task.B, Task.C), check=_check_paper,
            terms=lambda runs: paper_pm_terms(runs, weights, edges_c))
    if ":" in name:
        return _user(name)
    raise ArgumentError("objective", name, f"must be one of {', '.join(BUILTIN)} or "
                        "package.module:function")


def truncated(runs: Runs, trials: int) -> list[RunData]:
    """The runs cut to their first ``trials`` trials (for intermediate values)."""
    return [dataclasses.replace(r, records=r.records[:trials]) for r in runs]


def per_seed(objective: Objective, runs: Runs) -> dict[int, float]:
    """The objective of each seed's runs alone (for a CI over seeds)."""
    return {s: objective.value([r for r in runs if r.seed == s])
            for s in sorted({r.seed for r in runs})}
