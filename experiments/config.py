"""A run's configuration: the packages' parameter dataclasses composed into sections
(``sim``, ``learning``, ``bayes``, ``experiment``; DESIGN §5b), read from TOML files and
``--set KEY=VALUE`` overrides, and written back as TOML or JSON."""

from __future__ import annotations

import dataclasses
import hashlib
import json
import tomllib
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from enum import Enum
from pathlib import Path
from typing import Any

from bayes.params import SearchParams
from learning import LearningParams
from sim import WorldParams
from sim.params import param
from sim.validation import check_int

__all__ = [
    "METHODS",
    "TASKS",
    "Config",
    "ExperimentParams",
    "config_hash",
    "describe_keys",
    "load_config",
    "parse_assignment",
    "to_dict",
    "to_toml",
]

#: Task name -> the EA strategy it uses (paper §3).
TASKS: dict[str, str] = {"a": "static", "b": "flee", "c": "random"}
#: ps = the paper's PM (profit sharing only); ps+bn = PM1 (plus the BN improvement).
METHODS: tuple[str, ...] = ("ps", "ps+bn")


@dataclass(frozen=True)
class ExperimentParams:
    """What a run does: which task, which method, how many trials."""

    task: str = param("a", "a = static EA, b = fleeing EA, c = random EA (paper)", "a, b, c")
    method: str = param("ps", "ps = profit sharing (PM), ps+bn = with the BN (PM1)",
                        "ps, ps+bn")
    trials: int = param(2000, "trials per run (paper: 2000)", "integer >= 1")
    improve_at: int | None = param(
        None, "the BN improvement after this trial; default trials // 2 (paper: 1000)",
        "1..trials-1",
    )

    def __post_init__(self) -> None:
        if self.task not in TASKS:
            raise ValueError(f"experiment.task = {self.task!r}: must be one of "
                             f"{', '.join(TASKS)}")
        if self.method not in METHODS:
            raise ValueError(f"experiment.method = {self.method!r}: must be one of "
                             f"{', '.join(METHODS)}")
        check_int("experiment.trials", self.trials, low=1)
        if self.improve_at is None:
            object.__setattr__(self, "improve_at", self.trials // 2)
        low = 1 if self.method == "ps+bn" else 0
        high = self.trials - 1 if self.method == "ps+bn" else self.trials
        if self.method == "ps+bn" and self.trials < 2:
            raise ValueError(f"experiment.trials = {self.trials}: ps+bn needs at least 2 "
                             "trials (the improvement happens between two)")
        check_int("experiment.improve_at", self.improve_at, low=low, high=high)

    @property
    def escape(self) -> str:
        """The EA strategy of the task."""
        return TASKS[self.task]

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


def _plain(value: Any) -> Any:
    if isinstance(value, Enum):
        return value.value
    if isinstance(value, tuple):
        return [_plain(v) for v in value]
    return value


def to_dict(config: Config) -> dict[str, dict[str, Any]]:
    """The resolved config as plain sections of JSON/TOML values."""
    return {
        name: {f.name: _plain(getattr(getattr(config, name), f.name))
               for f in dataclasses.fields(cls)}
        for name, cls in SECTIONS.items()
    }


def config_hash(config: Config, version: str) -> str:
    """A short hash of the resolved config and the package version (names run folders)."""
    blob = json.dumps({"config": to_dict(config), "version": version}, sort_keys=True)
    return hashlib.sha256(blob.encode()).hexdigest()[:10]


def _known_keys() -> list[str]:
    return [f"{s}.{f.name}" for s, cls in SECTIONS.items() for f in dataclasses.fields(cls)]


def _toml_value(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float)):
        return repr(value)
    if isinstance(value, str):
        return json.dumps(value)  # a JSON string is a valid TOML basic string
    if isinstance(value, list):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    raise TypeError(f"cannot write {value!r} as TOML")


def to_toml(config: Config | None = None, *, comments: bool = True) -> str:
    """The config as a TOML document (defaults when ``config`` is None), one key per line,
    each with its meaning and allowed range as a comment."""
    defaults = config is None
    values = to_dict(config or Config())
    lines = ["# pursuit-bn configuration; `pursuit-bn config` explains every key."]
    for name, cls in SECTIONS.items():
        lines.append(f"\n[{name}]")
        for f in dataclasses.fields(cls):
            if comments:
                lines.append(f"# {f.metadata['doc']} (allowed: {f.metadata['allowed']})")
            line = f"{f.name} = {_toml_value(values[name][f.name])}"
            if defaults and (name, f.name) == ("experiment", "improve_at"):
                line = "# " + line + "  (unset: trials // 2)"
            lines.append(line)
    return "\n".join(lines) + "\n"


def parse_assignment(text: str) -> tuple[str, str, Any]:
    """Split ``section.key=TOML_VALUE`` into (section, key, value); ValueError says what is
    wrong.

    >>> parse_assignment('sim.vr=100')
    ('sim', 'vr', 100)
    >>> parse_assignment('experiment.task="b"')
    ('experiment', 'task', 'b')
    """
    key, sep, raw = text.partition("=")
    key = key.strip()
    if not sep:
        raise ValueError(f"{text!r}: expected KEY=VALUE, e.g. sim.vr=100")
    section, _, field_name = key.partition(".")
    if key not in _known_keys():
        raise ValueError(f"unknown key {key!r}: known keys are {', '.join(_known_keys())}")
    try:
        value = tomllib.loads(f"v = {raw.strip()}")["v"]
    except tomllib.TOMLDecodeError:
        raise ValueError(
            f"{key} = {raw.strip()!r} is not a TOML value (numbers as 100, booleans as "
            'true, strings in quotes as "b", lists as [150, 250])'
        ) from None
    return section, field_name, value


def _merge(raw: dict[str, dict[str, Any]], data: Mapping[str, Any], source: str) -> None:
    for section, table in data.items():
        if section not in SECTIONS:
            raise ValueError(f"{source}: unknown section [{section}]; sections are "
                             f"{', '.join(SECTIONS)}")
        if not isinstance(table, Mapping):
            raise ValueError(f"{source}: {section} must be a table [{section}]")
        for key, value in table.items():
            if f"{section}.{key}" not in _known_keys():
                raise ValueError(f"{source}: unknown key {section}.{key}; known keys are "
                                 f"{', '.join(_known_keys())}")
            raw[section][key] = value


def load_config(
    path: Path | None = None,
    overrides: Iterable[str] = (),
    *,
    base: Mapping[str, Mapping[str, Any]] | None = None,
) -> Config:
    """Build a validated Config: defaults, then ``base`` (e.g. a run.json's config), then the
    TOML file at ``path``, then each ``KEY=VALUE`` override in order."""
    raw: dict[str, dict[str, Any]] = {name: {} for name in SECTIONS}
    if base is not None:
        _merge(raw, base, "base config")
    if path is not None:
        try:
            data = tomllib.loads(Path(path).read_text())
        except OSError as exc:
            raise ValueError(f"cannot read config file {path}: {exc.strerror}") from None
        except tomllib.TOMLDecodeError as exc:
            raise ValueError(f"config file {path} is not valid TOML: {exc}") from None
        _merge(raw, data, str(path))
    for text in overrides:
        section, key, value = parse_assignment(text)
        raw[section][key] = value
    return build_config(raw)


def build_config(raw: Mapping[str, Mapping[str, Any]]) -> Config:
    """Construct the dataclasses from plain sections (every value is validated there)."""
    return Config(**{name: SECTIONS[name](**raw.get(name, {})) for name in SECTIONS})


def describe_keys() -> list[tuple[str, str, str, str]]:
    """(key, default, allowed, meaning) of every config key, for ``pursuit-bn config``."""
    defaults = to_dict(Config())
    rows = []
    for name, cls in SECTIONS.items():
        for f in dataclasses.fields(cls):
            value = defaults[name][f.name]
            shown = "trials // 2" if (name, f.name) == ("experiment", "improve_at") else \
                _toml_value(value)
            rows.append((f"{name}.{f.name}", shown, f.metadata["allowed"], f.metadata["doc"]))
    return rows
