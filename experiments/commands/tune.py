"""``pursuit-bn tune``: search config keys for an objective with Optuna. Everything the user
gave (space file, objective, tasks, config) is checked before anything runs; the study, its
points' run folders and its outputs live in one folder, so a killed tune resumes."""

from __future__ import annotations

import json
import math
import sys
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from experiments.config import Config, ConfigPaths, load_config, parse_assignment, to_dict
from experiments.config.methods import Task
from experiments.execute.backends import open_backend
from experiments.store.provenance import result_version
from experiments.store.workspace import clean_stray_temp, output_folder
from experiments.tune.figures import TUNE_FIGURES, tune_figures
from experiments.tune.loop import StudyLoop
from experiments.tune.objectives import OBJECTIVE_DOCS, Objective, make_objective
from experiments.tune.output import StudySummary, best_toml, points_csv, ranked, tune_md
from experiments.tune.points import POINTS, Plan, advance_job, slots_of
from experiments.tune.space import SearchSpace, read_space
from experiments.tune.study import (
    PRUNE_AFTER_POINTS,
    first_prunable_set,
    make_sampler,
    open_study,
    recover_running,
)
from experiments.util.atomic import write_atomic

__all__ = ["TuneSetup", "prepare_tune", "run_tune", "tune_command"]


@dataclass(frozen=True)
class TuneSetup:
    """A checked tune: the space, objective, what each point runs, the fixed config."""

    space: SearchSpace
    objective: Objective
    plan: Plan
    base: Config
    objective_name: str

    def setup(self) -> dict[str, Any]:
        """What a resumed study must share (stored in the study)."""
        config = to_dict(self.base)
        del config["experiment"]["task"]
        return {"objective": self.objective_name, "weights": self.space.objective,
                "space": [d.as_plain() for d in self.space.dimensions],
                "tasks": [str(t) for t in self.plan.tasks], "seeds": list(self.plan.seeds),
                "config": config, "version": result_version()}


def prepare_tune(space_path: Path, objective_name: str, seeds: Sequence[int],
                 tasks: Sequence[Task] | None, out: Path, *, config_path: ConfigPaths = None,
                 overrides: Sequence[str] = (), defaults: Mapping[str, Any] | None = None,
                 options: Mapping[str, tuple[str, Any]] | None = None) -> TuneSetup:
    """Check everything and return the setup; ValueError (one line) for anything wrong.
    ``defaults`` and ``options`` are load_config's (e.g. --trials and --method)."""
    fixed = {parse_assignment(t)[0] for t in overrides}

    def raw(values: Mapping[str, Any], task: Task) -> Config:
        given = {k: (f"space {k}", v) for k, v in values.items()}
        return load_config(config_path, overrides, defaults=defaults, options={
            **(options or {}), **given, "experiment.task": (f"task {task}", task)})

    def build(values: Mapping[str, Any], task: Task) -> Config:
        try:
            return raw(values, task)
        except ValueError as exc:
            shown = ", ".join(f"{k}={v!r}" for k, v in values.items())
            raise ValueError(f"point {shown}: {exc}" if values else str(exc)) from None

    base = load_config(config_path, overrides, defaults=defaults, options=options)
    first = tasks[0] if tasks else base.experiment.task

    def check(key: str, value: Any) -> None:
        if key in fixed:
            raise ValueError(f"{key} is both fixed by an override and searched")
        raw({key: value}, first)

    space = read_space(space_path, check)
    objective = make_objective(objective_name, space.objective)
    chosen = tuple(tasks) if tasks else (objective.tasks or (base.experiment.task,))
    for task in chosen:
        objective.check(build({}, task))
    plan = Plan(chosen, tuple(seeds), build, out)
    return TuneSetup(space, objective, plan, base, objective_name)


@dataclass(frozen=True)
class Reference:
    """paper-pm's ē_c from task (c) under the fixed config, and where its runs are."""

    edges_c: float | None = None
    point: str | None = None
    computed: int = 0


def _reference(tune: TuneSetup, executor: Any) -> Reference:
    """paper-pm's ē_c when task (b) runs without (c): the shadow networks of task (c) under
    the fixed config, on the same seeds (run once, kept as a point of their own)."""
    tasks = tune.plan.tasks
    if tune.objective_name != "paper-pm" or Task.B not in tasks or Task.C in tasks:
        return Reference()
    point = tune.plan.point({}, tasks=(Task.C,))
    futures = [executor.submit(advance_job, s.config, s.seed, None,
                               s.config.experiment.trials, point.folder)
               for s in slots_of(point, tune.plan.seeds) if s.data is None]
    for future in futures:
        future.result()
    runs = slots_of(point, tune.plan.seeds)
    edges = [s.data.shadow_bn.edges_at_r for s in runs if s.data and s.data.shadow_bn]
    return Reference(math.fsum(edges) / len(edges) if edges else None, point.id,
                     len(futures))


def _in_flight(workers: int, scheduler: str | None, runs_per_point: int) -> int:
    """Points in flight: one with one local worker (a seed then gives the same points);
    else enough to keep every worker busy while a point waits for its slowest run."""
    if workers == 1 and scheduler is None:
        return 1
    return -(-workers // runs_per_point) + 1


def run_tune(tune: TuneSetup, budget: int, *, seed: int = 0, sampler: str = "auto",
             workers: int = 1, scheduler: str | None = None, prune: bool = True,
             figures: bool = True, quiet: bool = False) -> dict[str, Any]:
    """Run (or resume) the study to ``budget`` points (a grid: at most its size) and write
    its outputs; returns the session's figures (runs computed and reused, seconds)."""
    from experiments.util.progress import tqdm_class

    tqdm = tqdm_class()

    start = time.perf_counter()
    out = tune.plan.out
    grid = tune.space.grid()
    use_grid = sampler == "grid" or (sampler == "auto" and tune.space.all_choices)
    chosen = make_sampler("grid" if use_grid else "tpe", grid, seed)
    if use_grid and grid is not None:
        budget = min(budget, math.prod(len(v) for v in grid.values()))
    described = (f"Optuna's grid over the {budget} points, each once, in an order "
                 f"shuffled by --seed {seed}" if use_grid else f"Optuna's TPE (--seed {seed})")
    # One command per folder, tune or not; every output place checked before the study.
    with output_folder(out, subfolders=[POINTS, *([TUNE_FIGURES] if figures else [])]):
        for folder in sorted((out / POINTS).glob("*")):
            clean_stray_temp(folder)  # run folders an interrupted tune left half-written
        study = open_study(out, tune.objective.direction, tune.setup(), sampler=chosen,
                           prune=prune, n_sets=tune.plan.n_sets)
        recovered = recover_running(study, tune.space.keys)
        with open_backend(workers, scheduler) as backend:
            reference = _reference(tune, backend.executor)
            objective = make_objective(tune.objective_name, tune.space.objective,
                                       reference.edges_c)
            runs_per_point = len(tune.plan.tasks) * len(tune.plan.seeds)
            slots = backend.slots  # a cluster's worker threads
            loop = StudyLoop(study, tune.space, objective, tune.plan, backend.executor,
                             in_flight=_in_flight(slots, scheduler, runs_per_point),
                             prune=prune)
            bar = tqdm(total=budget, initial=min(loop.done, budget), desc="tune points",
                       unit="point", file=sys.stderr, disable=quiet, dynamic_ncols=True)
            loop.on_told = lambda: bar.update(max(0, min(loop.done, budget) - bar.n))
            try:
                loop.run(budget)
            finally:
                bar.close()
        wall = time.perf_counter() - start
        written = _write_outputs(tune, study, objective, budget, prune, reference,
                                 described)
        figure_start = time.perf_counter()
        if figures:
            written += tune_figures(study, tune.space.keys, out / TUNE_FIGURES,
                                   tune.objective_name)
        timing = {"wall_seconds": wall, "figures_seconds": time.perf_counter() - figure_start,
                  "trial_loop_seconds": loop.loop_seconds, "trials_run": loop.trials_run,
                  "runs_computed": loop.computed + reference.computed,
                  "runs_reused": loop.reused, "recovered_trials": recovered,
                  "workers": workers, "points_in_flight": loop.in_flight}
        write_atomic(out / "timing.json", json.dumps(timing, indent=2) + "\n")
    return {**timing, "written": [str(p) for p in written], "done": loop.done,
            "budget": budget}


def _write_outputs(tune: TuneSetup, study: Any, objective: Objective, budget: int,
                   prune: bool, reference: Reference, sampler: str) -> list[Path]:
    out = tune.plan.out
    trials = study.get_trials(deepcopy=False)
    n_sets = tune.plan.n_sets
    pruning = ("off" if not prune else "not for this objective" if not objective.partial
               else f"the median rule after each set of 100 trials, from set "
                    f"{first_prunable_set(n_sets)} on, once {PRUNE_AFTER_POINTS} points are "
                    "complete")
    doc = OBJECTIVE_DOCS.get(tune.objective_name, OBJECTIVE_DOCS["user"])
    notes = [] if reference.point is None else [
        f"Task (c) is not run: ē_c = {reference.edges_c} is the mean edges at R of task (c) "
        f"under the fixed config, on the same seeds (`points/{reference.point}`)."]
    summary = StudySummary(objective, doc, tune.space, tuple(str(t) for t in tune.plan.tasks),
                           tune.plan.seeds, tune.base, budget, pruning, sampler, tuple(notes))
    written = [out / "points.csv", out / "tune.md"]
    write_atomic(written[0], points_csv(trials, tune.space))
    write_atomic(written[1], tune_md(trials, summary))
    best = ranked(trials, objective.direction)
    if best:
        values = tune.space.values(best[0].params)
        config = tune.plan.build(values, tune.plan.tasks[0])
        header = [f"pursuit-bn tune: the study's best point (trial {best[0].number}, "
                  f"point {best[0].user_attrs['point']})",
                  f"objective {tune.objective_name} = {best[0].value!r} ({objective.direction})",
                  "run it: pursuit-bn run --config best.toml --task TASK --seed SEED"
                  f" --method {config.experiment.method} (or another method)"]
        written.append(out / "best.toml")
        write_atomic(written[-1], best_toml(config, tune.space.keys, header))
    return written


def tune_command(tune: TuneSetup, budget: int, **options: Any) -> dict[str, Any]:
    """``run_tune`` and a summary on the terminal."""
    info = run_tune(tune, budget, **options)
    print(f"{info['done']} of {info['budget']} points; {info['runs_computed']} runs computed, "
          f"{info['runs_reused']} reused; wall {info['wall_seconds']:.1f} s (trial loops "
          f"{info['trial_loop_seconds']:.1f} s over {info['workers']} workers)")
    print(f"wrote {', '.join(Path(p).name for p in info['written'][:3])} and "
          f"{sum(p.endswith('.png') for p in info['written'])} figures in {tune.plan.out}")
    return info
