"""The study loop of ``pursuit-bn tune`` (Optuna's ask-and-tell): propose a point, run its
task x seed runs on the executor, report the objective after each set of 100 trials and
prune a hopeless point (``trial.report`` / ``trial.should_prune``), tell the outcome. A fixed
number of points is in flight; one, with one worker, so that a seed gives the same points.
A point proposed again replays its earlier outcome (its runs are never run twice)."""

from __future__ import annotations

import functools
import math
from collections.abc import Callable
from concurrent.futures import FIRST_COMPLETED, Executor, Future, wait
from dataclasses import dataclass, field
from typing import Any

from experiments.run.metrics import SET_SIZE
from experiments.store.rundata import load_run
from experiments.tune.objectives import Objective, per_seed, truncated
from experiments.tune.points import Plan, Point, RunSlot, advance_job, slots_of
from experiments.tune.space import SearchSpace
from experiments.tune.study import counts_toward_budget
from learning import UserCodeError

__all__ = ["Outcome", "StudyLoop"]


@dataclass
class Outcome:
    """What a point gave: its id, trial number, state name, value, intermediate values and
    result attributes."""

    point: str
    number: int
    state: str  # "COMPLETE" or "PRUNED"
    value: float | None
    intermediate: dict[int, float]
    result: dict[str, Any]


@dataclass
class Evaluation:
    """A point in flight: its trial, runs, the trial its runs are brought to, the sets
    reported, and trials that proposed the same point meanwhile."""

    trial: Any
    point: Point
    slots: list[RunSlot]
    target: int = 0
    reported: int = 0
    pending: int = 0
    intermediate: dict[int, float] = field(default_factory=dict)
    followers: list[Any] = field(default_factory=list)


class StudyLoop:
    """Runs a study to its budget on an executor; counts the runs computed and reused, and
    the trials run and their trial-loop seconds in this session (pruned runs included)."""

    def __init__(self, study: Any, space: SearchSpace, objective: Objective, plan: Plan,
                 executor: Executor, *, in_flight: int, prune: bool,
                 on_told: Callable[[], None] = lambda: None) -> None:
        from optuna.trial import TrialState

        self.study, self.space, self.objective, self.plan = study, space, objective, plan
        self.executor, self.in_flight, self.on_told = executor, in_flight, on_told
        self.prunable = prune and objective.partial
        self.distributions = space.distributions()
        trials = study.get_trials(deepcopy=False)
        self.known: dict[str, Outcome] = {}
        for t in trials:
            if t.state in (TrialState.COMPLETE, TrialState.PRUNED) and "point" in t.user_attrs:
                pid = t.user_attrs["point"]
                self.known.setdefault(pid, Outcome(
                    pid, t.number, t.state.name, t.value, dict(t.intermediate_values),
                    dict(t.user_attrs.get("result", {}))))
        self.done = sum(counts_toward_budget(t) for t in trials)
        self.active: dict[str, Evaluation] = {}
        self.futures: dict[Future[Any], tuple[Evaluation, RunSlot]] = {}
        self.open = 0
        self.computed = self.reused = self.trials_run = 0
        self.loop_seconds = 0.0

    def run(self, budget: int) -> None:
        """Propose and evaluate points until ``budget`` count (complete, pruned, refused)."""
        while True:
            while len(self.active) < self.in_flight and self.done + self.open < budget:
                self._propose()
            if not self.futures:
                return
            finished, _ = wait(list(self.futures), return_when=FIRST_COMPLETED)
            # In trial order, so that the order the tells happen in is the same each time.
            for future in sorted(finished, key=lambda f: (self.futures[f][0].trial.number,
                                                          self.futures[f][0].slots.index(
                                                              self.futures[f][1]))):
                self._collect(future)

    # -- one point --------------------------------------------------------------------------

    def _propose(self) -> None:
        from optuna.trial import TrialState

        trial = self.study.ask(self.distributions)
        self.open += 1
        try:
            point = self.plan.point(self.space.values(trial.params))
        except ValueError as exc:
            trial.set_user_attr("invalid", str(exc))
            self._tell(trial, state=TrialState.FAIL)
            return
        if point.id in self.known:
            self._replay(trial, self.known[point.id])
        elif point.id in self.active:
            self.active[point.id].followers.append(trial)
        else:
            ev = Evaluation(trial, point, slots_of(point, self.plan.seeds))
            self.reused += sum(s.data is not None for s in ev.slots)
            self.active[point.id] = ev
            self._step(ev)

    def _step(self, ev: Evaluation) -> None:
        """Submit the next step of every unfinished run, or finish the point."""
        if all(s.data is not None for s in ev.slots):
            self._finish(ev)
            return
        trials = ev.point.configs[0].experiment.trials
        ev.target = min(trials, (ev.reported + 1) * SET_SIZE) if self.prunable else trials
        for slot in ev.slots:
            if slot.data is None:
                runner, slot.runner = slot.runner, None  # it travels to the worker
                future = self.executor.submit(advance_job, slot.config, slot.seed, runner,
                                              ev.target, ev.point.folder)
                self.futures[future] = (ev, slot)
                ev.pending += 1

    def _collect(self, future: Future[Any]) -> None:
        from optuna.trial import TrialState

        ev, slot = self.futures.pop(future)
        ev.pending -= 1
        try:
            result = future.result()
        except Exception as exc:  # a bug: record it on the trial, then stop the command
            ev.trial.set_user_attr("error", f"{type(exc).__name__}: {exc}")
            self._tell(ev.trial, state=TrialState.FAIL)
            raise
        self.loop_seconds += result.trial_seconds - slot.seconds
        self.trials_run += result.ran
        slot.runner, slot.seconds, slot.computed = result.runner, result.trial_seconds, True
        if result.folder is not None:
            slot.data = load_run(ev.point.folder / result.folder)
            self.computed += 1
        if ev.pending == 0:
            self._after_step(ev)

    def _after_step(self, ev: Evaluation) -> None:
        """Report the sets every run of the point now has; prune, or go on."""
        if self.objective.partial:
            reached = min(s.done for s in ev.slots) // SET_SIZE
            unfinished = any(s.data is None for s in ev.slots)
            for j in range(ev.reported + 1, reached + 1):
                runs = truncated([s.partial() for s in ev.slots], j * SET_SIZE)
                value = self._value(ev, functools.partial(self.objective.value, runs))
                ev.trial.report(value, j)
                ev.intermediate[j], ev.reported = value, j
                if self.prunable and unfinished and ev.trial.should_prune():
                    self._prune(ev, j)
                    return
        self._step(ev)

    def _seconds(self, ev: Evaluation) -> float:
        return math.fsum(s.seconds for s in ev.slots if s.computed)

    def _value(self, ev: Evaluation, compute: Callable[[], Any]) -> Any:
        """``compute()``; when the user's objective fails, the point fails (it counts toward
        the budget: its answer is known) and the study ends with the error's one line."""
        from optuna.trial import TrialState

        try:
            return compute()
        except UserCodeError as exc:
            ev.trial.set_user_attr("objective_error", str(exc))
            self._tell(ev.trial, state=TrialState.FAIL)
            del self.active[ev.point.id]
            for follower in ev.followers:
                follower.set_user_attr("objective_error", str(exc))
                self._tell(follower, state=TrialState.FAIL)
            raise

    def _finish(self, ev: Evaluation) -> None:
        runs = [s.data for s in ev.slots if s.data is not None]
        value = self._value(ev, lambda: self.objective.value(runs))
        result: dict[str, Any] = {
            "runs": [r.name for r in runs],
            "per_seed": {f"s{s}": v for s, v in
                         self._value(ev, lambda: per_seed(self.objective, runs)).items()},
            "trial_loop_seconds": self._seconds(ev),
        }
        terms = self.objective.terms
        if terms is not None:
            result["terms"] = self._value(ev, lambda: terms(runs))
        self._close(ev, Outcome(ev.point.id, ev.trial.number, "COMPLETE", value,
                                ev.intermediate, result))

    def _prune(self, ev: Evaluation, j: int) -> None:
        result = {"pruned_after_set": j, "trial_loop_seconds": self._seconds(ev)}
        self._close(ev, Outcome(ev.point.id, ev.trial.number, "PRUNED", None,
                                ev.intermediate, result))

    def _close(self, ev: Evaluation, outcome: Outcome) -> None:
        self._record(ev.trial, ev.point.id, outcome.result)
        self._tell_outcome(ev.trial, outcome)
        self.known[ev.point.id] = outcome
        del self.active[ev.point.id]
        for follower in ev.followers:
            self._replay(follower, outcome)

    def _replay(self, trial: Any, outcome: Outcome) -> None:
        """Tell ``trial`` what its point gave before (trial ``outcome.number``)."""
        for step, value in sorted(outcome.intermediate.items()):
            trial.report(value, int(step))
        self._record(trial, outcome.point, {
            **outcome.result, "same_as": outcome.number, "trial_loop_seconds": 0.0})
        self._tell_outcome(trial, outcome)

    def _record(self, trial: Any, pid: str, result: dict[str, Any]) -> None:
        trial.set_user_attr("point", pid)
        trial.set_user_attr("result", result)

    def _tell_outcome(self, trial: Any, outcome: Outcome) -> None:
        from optuna.trial import TrialState

        if outcome.state == "COMPLETE":
            self._tell(trial, value=outcome.value)
        else:
            self._tell(trial, state=TrialState.PRUNED)

    def _tell(self, trial: Any, value: float | None = None, state: Any = None) -> None:
        frozen = self.study.tell(trial, value, state=state)
        self.open -= 1
        if counts_toward_budget(frozen):
            self.done += 1
        self.on_told()
