"""A run's configuration: the packages' parameter dataclasses composed into sections
(``sim``, ``learning``, ``bayes``, ``experiment``; docs/design.md §5b) and written back as
plain values, TOML values or the config hash (``loading`` builds one). Values stay typed end
to end: overrides are applied to the parsed tables, never written as TOML text."""

from __future__ import annotations

import dataclasses
import hashlib
import json
from dataclasses import dataclass
from enum import Enum
from typing import Any

from bayes.params import SearchParams
from experiments.config.methods import PS, MethodSpec, Task
from learning import LearningParams, SampleRows
from sim import WorldParams
from sim.obstacles import Obstacle
from sim.params import param
from sim.validation import Choice, Flag, Interval, check_declared, check_int

__all__ = ["MAX_TRIALS", "SECTIONS", "Config", "ExperimentParams", "config_hash", "known_keys",
           "plain", "to_dict", "to_record", "toml_value", "with_improve_at", "with_method",
           "with_sample_rows", "with_task"]


#: The most trials of a run: 10^7 short ones take a day on one core; more is surely a typo.
MAX_TRIALS = 10_000_000


@dataclass(frozen=True)
class ExperimentParams:
    """What a run does: which task, which method, how many trials."""

    task: Task = param(Task.A, "a = static EA, b = fleeing EA, c = random EA (paper)",
                       Choice(tuple(t.value for t in Task)))
    method: MethodSpec = param(PS, "ps = profit sharing (PM), ps+bn = with the BN (PM1)",
                               "ps, ps+bn")
    trials: int = param(2000, "trials per run (paper: 2000)",
                        Interval(1, MAX_TRIALS, integer=True))
    improve_at: int | None = param(
        None, "the BN improvement after this trial; default trials // 2 (paper: 1000)",
        "1..trials-1",
    )
    shadow_bn: bool = param(
        True, "without the BN: still learn the network at improve_at, but never apply it "
        "(run.json's shadow_bn block and samples.csv: what the BN would have boosted)",
        Flag(),
    )

    def __post_init__(self) -> None:
        check_declared(self, "experiment")  # every field declared with a constraint
        set_ = object.__setattr__
        set_(self, "task", Task(self.task))  # the declared choice passed: store the enum
        # Not a fixed choice: a built-in learner or any package.module:Class, imported here.
        set_(self, "method", MethodSpec.parse(self.method))
        # Cross-field: optional, its range set by trials and the method.
        if self.improve_at is None:
            set_(self, "improve_at", self.trials // 2)
        if self.method.bn and self.trials < 2:
            raise ValueError(f"experiment.trials = {self.trials}: {self.method} needs at least "
                             "2 trials (the improvement happens between two)")
        low, high = (1, self.trials - 1) if self.method.bn else (0, self.trials)
        check_int("experiment.improve_at", self.improve_at, low=low, high=high)

    @property
    def escape(self) -> str:
        """The EA strategy of the task."""
        return self.task.escape

    @property
    def split(self) -> int:
        """``improve_at`` as a resolved int (tables are split there)."""
        assert self.improve_at is not None  # resolved in __post_init__
        return self.improve_at


@dataclass(frozen=True)
class Config:
    """The full configuration of a run (the seed comes separately)."""

    sim: WorldParams = dataclasses.field(default_factory=WorldParams)
    learning: LearningParams = dataclasses.field(default_factory=LearningParams)
    bayes: SearchParams = dataclasses.field(default_factory=SearchParams)
    experiment: ExperimentParams = dataclasses.field(default_factory=ExperimentParams)


SECTIONS: dict[str, type[Any]] = {
    "sim": WorldParams,
    "learning": LearningParams,
    "bayes": SearchParams,
    "experiment": ExperimentParams,
}


def with_task(config: Config, task: Task | str) -> Config:
    """``config`` with ``experiment.task`` set (validated)."""
    return dataclasses.replace(
        config, experiment=dataclasses.replace(config.experiment, task=Task.parse(task)))


def with_method(config: Config, method: MethodSpec | str) -> Config:
    """``config`` with ``experiment.method`` set (validated)."""
    return dataclasses.replace(
        config, experiment=dataclasses.replace(config.experiment,
                                               method=MethodSpec.parse(method)))


def with_sample_rows(config: Config, rows: SampleRows | str) -> Config:
    """``config`` with ``learning.sample_rows`` set (validated)."""
    return dataclasses.replace(
        config, learning=dataclasses.replace(config.learning, sample_rows=SampleRows(rows)))


def with_improve_at(config: Config, improve_at: int) -> Config:
    """``config`` with ``experiment.improve_at`` set (validated)."""
    return dataclasses.replace(
        config, experiment=dataclasses.replace(config.experiment, improve_at=improve_at))


def plain(value: Any) -> Any:
    """A config value as a plain JSON/TOML value (enums and methods by name, lists)."""
    if isinstance(value, Enum):
        return value.value
    if isinstance(value, MethodSpec):
        return value.name
    if isinstance(value, Obstacle):
        return value.to_table()
    if isinstance(value, tuple | list):
        return [plain(v) for v in value]
    return value


def to_dict(config: Config) -> dict[str, dict[str, Any]]:
    """The resolved config as plain sections of JSON values (None where a key is unset)."""
    return {
        name: {f.name: plain(getattr(getattr(config, name), f.name))
               for f in dataclasses.fields(cls)}
        for name, cls in SECTIONS.items()
    }


def to_record(config: Config) -> dict[str, dict[str, Any]]:
    """``to_dict`` as a run folder records it (run.json, the folder's hash): a key whose field
    says ``omit_default`` (``sim.params.param``: issue 26's readings) is left out while it has
    its default, so the runs at the defaults keep their run.json and hash (the golden
    digests); ``build_config`` fills it back in."""
    return {
        name: {f.name: plain(getattr(getattr(config, name), f.name))
               for f in dataclasses.fields(cls)
               if not (f.metadata.get("omit_default")
                       and getattr(getattr(config, name), f.name) == f.default)}
        for name, cls in SECTIONS.items()
    }


def config_hash(config: Config, version: str) -> str:
    """A short hash of the resolved config and ``version`` (names run folders)."""
    blob = json.dumps({"config": to_record(config), "version": version}, sort_keys=True)
    return hashlib.sha256(blob.encode()).hexdigest()[:10]


def known_keys() -> list[str]:
    """Every dotted config key, section by section."""
    return [f"{s}.{f.name}" for s, cls in SECTIONS.items() for f in dataclasses.fields(cls)]


def toml_value(value: Any) -> str:
    """A plain value as TOML text (for writing config files).

    >>> toml_value([150.0, 250]), toml_value("b"), toml_value(True)
    ('[150.0, 250]', '"b"', 'true')
    """
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int | float):
        return repr(value)
    if isinstance(value, str):
        return json.dumps(value)  # a JSON string is a valid TOML basic string
    if isinstance(value, list):
        return "[" + ", ".join(toml_value(v) for v in value) + "]"
    if isinstance(value, dict):  # an inline table (an obstacle)
        return "{" + ", ".join(f"{k} = {toml_value(v)}" for k, v in value.items()) + "}"
    raise TypeError(f"cannot write {value!r} as TOML")
