"""Which trials of a run to record, and their trajectories in one pass over the run: trial
numbers record as they run; a selector (``last-success``, ...) keeps a cheap copy of what
decides its current candidate's trial and replays only that trial at the end, so no trial
records that is not kept and the run is never replayed twice."""

from __future__ import annotations

import random
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

from experiments.config import Config
from experiments.run.runner import Runner, RunResult, TrialRecord
from experiments.util.errors import ArgumentError
from learning import make_learner
from sim import Trajectory, run_trial

__all__ = ["SELECTORS", "RecordedRun", "Selector", "TrialPicks", "parse_trials", "record_run",
           "resolve_trials", "verify_replay"]


@dataclass(frozen=True)
class Selector:
    """A trial chosen by outcome: the trials it ``matches``, and whether a later match
    ``replaces`` the candidate so far (the last, the fastest) or not (the first)."""

    matches: Callable[[TrialRecord], bool]
    replaces: Callable[[TrialRecord, TrialRecord], bool]
    outcome: str

    def pick(self, records: Sequence[TrialRecord]) -> int | None:
        """The chosen trial of a complete run, or None when no trial matches."""
        chosen: TrialRecord | None = None
        for record in records:
            if self.matches(record) and (chosen is None or self.replaces(chosen, record)):
                chosen = record
        return None if chosen is None else chosen.trial


def _success(r: TrialRecord) -> bool:
    return r.success


def _failure(r: TrialRecord) -> bool:
    return not r.success


def _never(old: TrialRecord, new: TrialRecord) -> bool:
    return False


def _always(old: TrialRecord, new: TrialRecord) -> bool:
    return True


def _faster(old: TrialRecord, new: TrialRecord) -> bool:
    return new.steps < old.steps  # ties: the earlier trial stays


#: Trials chosen by outcome.
SELECTORS: dict[str, Selector] = {
    "first-success": Selector(_success, _never, "success"),
    "last-success": Selector(_success, _always, "success"),
    "first-failure": Selector(_failure, _never, "failure"),
    "last-failure": Selector(_failure, _always, "failure"),
    "fastest-success": Selector(_success, _faster, "success"),
}


def parse_trials(text: str, trials: int, name: str = "trials") -> list[int | str]:
    """Parse ``1,1000,2000`` or selectors such as ``last-success`` (mixed freely); errors
    (``ArgumentError``) name the argument ``name`` (``run``'s ``record`` takes the same list
    as ``record``'s ``trials``).

    >>> parse_trials("1, 20,last-success", 100)
    [1, 20, 'last-success']
    """
    items: list[int | str] = []
    for part in (p.strip() for p in text.split(",")):
        if part in SELECTORS:
            items.append(part)
            continue
        try:
            number = int(part)
        except ValueError:
            raise ArgumentError(
                name, text, f"{text!r}: {part!r} is neither a trial number nor one of "
                f"{', '.join(SELECTORS)}", show_value=False
            ) from None
        if not 1 <= number <= trials:
            raise ArgumentError(name, text, f"{text!r}: trial {number} is outside 1..{trials} "
                                "(the run's trials)", show_value=False)
        items.append(number)
    if not items:
        raise ArgumentError(name, text, "name at least one trial")
    return items


def _no_match(item: str) -> ValueError:
    return ArgumentError("trials", item, f"no trial is a {SELECTORS[item].outcome} in this "
                         "run")


def resolve_trials(items: Sequence[int | str], records: Sequence[TrialRecord]) -> list[int]:
    """Trial numbers for ``items`` over a complete run's records, sorted, each once;
    ValueError when a selector matches no trial.

    >>> rs = [TrialRecord(t, t > 1, 9, 0.0, 0, 0, 0) for t in (1, 2, 3)]
    >>> resolve_trials(["last-success", 1, "first-success"], rs)
    [1, 2, 3]
    """
    found: set[int] = set()
    for item in items:
        trial = item if isinstance(item, int) else SELECTORS[item].pick(records)
        if trial is None:
            raise _no_match(str(item))
        found.add(trial)
    return sorted(found)


@dataclass
class _Snapshot:
    """The state before one trial: enough to replay that trial alone."""

    record: TrialRecord | None
    learner: dict[str, Any]  # the learner's to_state()
    ea_state: Any


class TrialPicks:
    """The trials to record of one run, driven trial by trial: ``before(runner)`` ahead of
    each trial, ``after(record)`` once it ran; ``trajectories(config)`` at the end."""

    def __init__(self, items: Sequence[int | str]) -> None:
        self.fixed = {i for i in items if isinstance(i, int)}
        self.selectors = sorted({i for i in items if isinstance(i, str)})
        self.candidates: dict[str, _Snapshot] = {}
        self._next: _Snapshot | None = None

    def _open(self) -> list[str]:
        """Selectors a later trial may still change (a found ``first-*`` is final)."""
        return [s for s in self.selectors if s not in self.candidates
                or SELECTORS[s].replaces is not _never]

    def before(self, runner: Runner) -> None:
        self._next = None
        if self._open():
            self._next = _Snapshot(None, runner.learner.to_state(), runner.ea_rng.getstate())

    def after(self, record: TrialRecord) -> None:
        snapshot, self._next = self._next, None
        if snapshot is None:
            return
        snapshot.record = record
        for name in self._open():
            old = self.candidates.get(name)
            selector = SELECTORS[name]
            if selector.matches(record) and (old is None or old.record is None
                                             or selector.replaces(old.record, record)):
                self.candidates[name] = snapshot

    def unmatched(self) -> list[str]:
        """The selectors no trial has matched."""
        return [s for s in self.selectors if s not in self.candidates]

    def chosen(self) -> list[int]:
        """The trials to record, sorted (a selector that matched no trial chooses none)."""
        picked = {c.record.trial for c in self.candidates.values() if c.record is not None}
        return sorted(self.fixed | picked)

    def trajectories(self, config: Config, recorded: dict[int, Trajectory],
                     escape: Any) -> dict[int, Trajectory]:
        """Every chosen trial's trajectory: those recorded as they ran, the selectors'
        replayed from their snapshots (each checked against the trial as it ran)."""
        found = {t: recorded[t] for t in self.fixed}
        for snapshot in self.candidates.values():
            record = snapshot.record
            assert record is not None
            if record.trial not in found:
                found[record.trial] = _replay(snapshot, record, config, escape)
        return {t: found[t] for t in self.chosen()}


def _replay(snapshot: _Snapshot, record: TrialRecord, config: Config,
            escape: Any) -> Trajectory:
    ea_rng = random.Random()
    ea_rng.setstate(snapshot.ea_state)
    # A new learner restored from the snapshot: it adds rows to no run's sample memory.
    learner = make_learner(config.experiment.method.learner, config.learning, random.Random())
    learner.from_state(snapshot.learner)
    learner.begin_trial()
    result = run_trial(config.sim, learner, escape, ea_rng, record=True, starts=record.starts)
    if (result.success, result.steps, result.energy_left) != (record.success, record.steps,
                                                               record.energy_left):
        raise RuntimeError(f"the replay of trial {record.trial} differs from the trial as it "
                           "ran: the learner keeps state its attributes do not show")
    assert result.trajectory is not None
    return result.trajectory


@dataclass
class RecordedRun:
    """A run, the trajectories of its chosen trials, and the selectors that matched none."""

    result: RunResult
    trajectories: dict[int, Trajectory]
    unmatched: list[str]

    def check(self) -> None:
        """ValueError when a selector matched no trial."""
        if self.unmatched:
            raise _no_match(self.unmatched[0])


def record_run(config: Config, seed: int, items: Sequence[int | str], *,
               progress: Callable[[int], None] | None = None) -> RecordedRun:
    """Run the schedule of ``config`` with ``seed`` once (all its trials when a selector is
    asked for, else up to the last trial named), with the trajectory of every chosen
    trial."""
    exp = config.experiment
    picks = TrialPicks(items)
    last = exp.trials if picks.selectors else max(picks.fixed)
    runner = Runner(config, seed)
    for trial in range(1, last + 1):
        if runner.learns_network and trial == exp.split + 1:
            runner.improve(apply=exp.method.bn)  # as Runner.advance does
        picks.before(runner)
        runner.run_trials(trial, record=picks.fixed.__contains__, progress=progress)
        record = runner.last_record
        assert record is not None  # a trial just ran
        picks.after(record)
    result = runner.result()
    return RecordedRun(result, picks.trajectories(config, result.trajectories, runner.escape),
                       picks.unmatched())


def verify_replay(replayed: Sequence[TrialRecord], stored: Sequence[TrialRecord],
                  where: str) -> None:
    """ValueError at the first trial where a replay differs from the stored trials."""
    for new, old in zip(replayed, stored, strict=False):
        if new != old:
            raise ValueError(f"{where}: trial {old.trial} replays differently from its "
                             "trials.csv (the run folder's files were changed?)")
