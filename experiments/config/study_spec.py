"""What a study is (``pursuit-bn study``; docs/study-command.md), once its file is read and
checked (``experiments.config.study_file``): its learners and rungs, the configs of its runs,
its windows and its family of comparisons, each with its registered baseline success and
its TOST margin."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from experiments.config.methods import MethodSpec, Task
from experiments.config.settings import Config, with_improve_at, with_method

__all__ = ["StudyLearner", "StudyMember", "StudyRung", "StudySpec"]


@dataclass(frozen=True)
class StudyLearner:
    """A ``[[learner]]``: a method without the improvement and its config overrides."""

    method: MethodSpec
    overrides: tuple[tuple[str, Any], ...] = ()


@dataclass(frozen=True)
class StudyRung:
    """A ``[[rung]]``: a scenario and task, per learner (by method) the registered baseline
    success b, one per improve_at, and optional config keys over the scenario's (a variant
    of it, e.g. less energy)."""

    scenario: str
    task: Task
    baseline: Mapping[str, tuple[float, ...]]
    overrides: tuple[tuple[str, Any], ...] = ()

    @property
    def label(self) -> str:
        variant = ", ".join(f"{key}={value}" for key, value in self.overrides)
        return f"{self.scenario}{f' [{variant}]' if variant else ''} ({self.task})"


@dataclass(frozen=True)
class StudyMember:
    """One comparison of the family: a rung, a learner, an improve_at and a window of trials
    ``first..last``, the registered b and the TOST margin max(floor, relative · (1 − b))."""

    name: str
    rung: StudyRung
    rung_index: int
    learner: MethodSpec
    improve_at: int
    window: tuple[int, int]
    baseline: float
    margin: float


@dataclass(frozen=True)
class StudySpec:
    """A whole study file, checked; ``configs`` holds every run's config."""

    path: Path
    trials: int
    seeds: int
    seed_start: int
    improve_at: tuple[int, ...]
    window: int
    relative: float
    floor: float
    learners: tuple[StudyLearner, ...]
    rungs: tuple[StudyRung, ...]
    config: Path | None
    baselines: Mapping[tuple[int, str], Config]

    @property
    def seed_range(self) -> range:
        return range(self.seed_start, self.seed_start + self.seeds)

    def windows(self, at: int) -> tuple[tuple[int, int], tuple[int, int]]:
        """The two windows after ``at``: its ``window`` trials, then the rest of the run."""
        return (at + 1, at + self.window), (at + self.window + 1, self.trials)

    def run_configs(self, rung: int, learner: MethodSpec) -> list[Config]:
        """The baseline's config, then per improve_at the run with the improvement there."""
        base = self.baselines[(rung, learner.name)]
        boosted = with_method(base, learner.with_bn(True))
        return [base, *(with_improve_at(boosted, at) for at in self.improve_at)]

    def members(self) -> list[StudyMember]:
        """The family in order: every rung × learner × improve_at × window."""
        found = []
        for i, rung in enumerate(self.rungs):
            for learner in self.learners:
                for k, at in enumerate(self.improve_at):
                    b = rung.baseline[learner.method.name][k]
                    margin = max(self.floor, self.relative * (1.0 - b))
                    for first, last in self.windows(at):
                        found.append(StudyMember(
                            f"{rung.label} {learner.method} @{at} t{first}-{last}", rung, i,
                            learner.method, at, (first, last), b, margin))
        return found
