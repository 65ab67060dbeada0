"""The Optuna study of ``pursuit-bn tune``, kept in its output folder so that a killed tune
resumes: a journal file (Optuna's ``JournalFileBackend``), written by one command at a time
(the folder's lock, ``experiments.store.workspace.output_folder``), the study's setup recorded
and checked on every resume, and trials left running by a kill marked failed and proposed again."""

from __future__ import annotations

import json
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

from experiments.util.errors import ArgumentError

__all__ = ["JOURNAL_FILE", "PRUNE_AFTER_POINTS", "counts_toward_budget", "first_prunable_set",
           "make_sampler", "open_study", "recover_running"]

JOURNAL_FILE = "study.journal"
STUDY_NAME = "tune"
#: The setup attribute of the study: what must be the same for a rerun to resume it.
SETUP_ATTR = "setup"
#: Complete points before the pruner compares with their median.
PRUNE_AFTER_POINTS = 5


def first_prunable_set(n_sets: int) -> int:
    """The first set after which a point may be pruned: a quarter of the way, and never
    after the first set alone (its success rate is mostly luck).

    >>> first_prunable_set(6), first_prunable_set(20)
    (2, 5)
    """
    return max(2, -(-n_sets // 4))


def _repair(journal: Path) -> None:
    """A kill in the middle of an append can leave a last line without its newline, which
    Optuna would read together with the next append, and the journal's lock link. Under the
    folder's lock nobody else writes: cut the line, drop the link."""
    if journal.exists():
        data = journal.read_bytes()
        if data and not data.endswith(b"\n"):
            with open(journal, "r+b") as handle:
                handle.truncate(data.rfind(b"\n") + 1)
    link = journal.with_name(journal.name + ".lock")
    if link.is_symlink() or link.exists():
        link.unlink()


def _differences(stored: Mapping[str, Any], setup: Mapping[str, Any]) -> list[str]:
    return sorted(k for k in set(stored) | set(setup)
                  if json.dumps(stored.get(k), sort_keys=True)
                  != json.dumps(setup.get(k), sort_keys=True))


def make_sampler(name: str, grid: Mapping[str, list[Any]] | None, seed: int) -> Any:
    """Optuna's sampler: ``grid`` (every point of the finite space ``grid`` once, in an
    order shuffled by ``seed``) or ``tpe`` (seeded)."""
    import optuna

    if name == "grid":
        if grid is None:
            raise ArgumentError("sampler", name, "needs a finite space: choices, int "
                                "ranges or ranges with a step")

        class Grid(optuna.samplers.GridSampler):
            def after_trial(self, *args: Any, **kwargs: Any) -> None:
                """Nothing: the loop's budget ends a grid study (GridSampler would call
                study.stop(), which raises outside study.optimize)."""

        return Grid(dict(grid), seed=seed)
    if name == "tpe":
        return optuna.samplers.TPESampler(seed=seed)
    raise ArgumentError("sampler", name, "must be grid or tpe")


def open_study(out: Path, direction: Any, setup: Mapping[str, Any], *, sampler: Any,
               prune: bool, n_sets: int) -> Any:
    """Create the study in ``out`` or load it (call while holding the folder). ``setup`` (plain
    JSON: objective, space, tasks, seeds, trials, config, code version) must equal the
    stored one: ValueError naming what differs. The pruner is the median rule from set
    ``first_prunable_set`` on, once ``PRUNE_AFTER_POINTS`` points are complete; or none."""
    import optuna
    from optuna.storages import JournalStorage
    from optuna.storages.journal import JournalFileBackend

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    journal = out / JOURNAL_FILE
    if journal.is_symlink() or (journal.exists() and not journal.is_file()):
        what = "a symbolic link" if journal.is_symlink() else "not a file"
        raise ArgumentError("out", str(out), f"{journal} is {what}, not this program's study "
                            "journal: remove it, or give another folder")
    _repair(journal)
    pruner: optuna.pruners.BasePruner = (
        optuna.pruners.MedianPruner(n_startup_trials=PRUNE_AFTER_POINTS,
                                    n_warmup_steps=first_prunable_set(n_sets))
        if prune else optuna.pruners.NopPruner())
    try:
        study = optuna.create_study(
            storage=JournalStorage(JournalFileBackend(str(journal))), study_name=STUDY_NAME,
            direction=direction, sampler=sampler, pruner=pruner,
            load_if_exists=True)
    except (ValueError, KeyError, TypeError) as exc:  # a damaged line inside the journal
        if isinstance(exc, optuna.exceptions.DuplicatedStudyError):
            raise
        raise ArgumentError("out", str(out), f"{journal} is damaged ({type(exc).__name__}: "
                            f"{exc}); it cannot be resumed: move it away to start the study "
                            "afresh (its points' runs are reused), or give another "
                            "folder") from None
    plain = json.loads(json.dumps(setup))
    stored = study.user_attrs.get(SETUP_ATTR)
    if stored is None:
        study.set_user_attr(SETUP_ATTR, plain)
    elif stored != plain:
        differ = ", ".join(_differences(stored, plain))
        raise ArgumentError("out", str(out), f"holds a study with another {differ}; give a "
                            "new folder, or the settings it was started with")
    return study


def recover_running(study: Any, keys: Iterable[str]) -> list[int]:
    """Trials a killed tune left running: each is marked failed and, when its point was
    fully proposed (a parameter for each of ``keys``), the point is queued to be proposed
    again. Returns their numbers."""
    from optuna.trial import TrialState

    keys = set(keys)
    found = []
    for trial in study.get_trials(deepcopy=False, states=(TrialState.RUNNING,)):
        study.tell(trial.number, state=TrialState.FAIL)
        if set(trial.params) == keys:
            study.enqueue_trial(dict(trial.params), user_attrs={"retry_of": trial.number})
        found.append(trial.number)
    return found


def counts_toward_budget(trial: Any) -> bool:
    """Complete and pruned points count, and points whose config was refused or whose user
    objective failed (they were evaluated: the answer is no); failures of a killed run do
    not."""
    from optuna.trial import TrialState

    return bool(trial.state in (TrialState.COMPLETE, TrialState.PRUNED)
                or (trial.state == TrialState.FAIL
                    and ("invalid" in trial.user_attrs or "objective_error" in trial.user_attrs)))
