"""A run's configuration: the packages' parameter dataclasses composed into sections
(``sim``, ``learning``, ``bayes``, ``experiment``; docs/design.md §5b), built from TOML files,
``--set KEY=VALUE`` overrides and typed values, and written back as TOML or JSON. Values stay
typed end to end: overrides are applied to the parsed tables, never written as TOML text."""

from __future__ import annotations

import dataclasses
import difflib
import hashlib
import json
import tomllib
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from enum import Enum
from pathlib import Path
from typing import Any

import numpy as np

from bayes.params import SearchParams
from experiments.methods import PS, MethodSpec, Task
from learning import LearningParams, SampleRows
from sim import WorldParams
from sim.obstacles import Obstacle
from sim.params import param
from sim.validation import check_bool, check_int

__all__ = ["MAX_TRIALS", "SECTIONS", "Config", "ConfigPaths", "ExperimentParams",
           "config_hash", "config_paths", "known_keys", "load_config", "parse_assignment",
           "plain", "read_toml", "to_dict", "to_record", "toml_value", "with_method",
           "with_sample_rows", "with_task"]


#: The most trials of a run: 10^7 short ones take a day on one core; more is surely a typo.
MAX_TRIALS = 10_000_000


@dataclass(frozen=True)
class ExperimentParams:
    """What a run does: which task, which method, how many trials."""

    task: Task = param(Task.A, "a = static EA, b = fleeing EA, c = random EA (paper)",
                       "a, b, c")
    method: MethodSpec = param(PS, "ps = profit sharing (PM), ps+bn = with the BN (PM1)",
                               "ps, ps+bn")
    trials: int = param(2000, "trials per run (paper: 2000)", f"1..{MAX_TRIALS}")
    improve_at: int | None = param(
        None, "the BN improvement after this trial; default trials // 2 (paper: 1000)",
        "1..trials-1",
    )
    shadow_bn: bool = param(
        True, "without the BN: still learn the network at improve_at, but never apply it "
        "(run.json's shadow_bn block and samples.csv: what the BN would have boosted)",
        "true/false",
    )

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        set_(self, "task", Task.parse(self.task))
        set_(self, "method", MethodSpec.parse(self.method))
        check_bool("experiment.shadow_bn", self.shadow_bn)
        if check_int("experiment.trials", self.trials, low=1) > MAX_TRIALS:
            raise ValueError(f"experiment.trials = {self.trials}: at most {MAX_TRIALS} a run")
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


def _unknown_key(key: str, source: str = "") -> ValueError:
    close = difflib.get_close_matches(key, known_keys(), n=1, cutoff=0.6)
    if not close:  # "vr" -> "sim.vr": match on the part after the section too
        short = {k.partition(".")[2]: k for k in known_keys()}
        close = [short[m] for m in difflib.get_close_matches(key.rpartition(".")[2], short,
                                                            n=1, cutoff=0.8)]
    hint = f"did you mean {close[0]}?" if close else "`pursuit-bn config` lists every key"
    return ValueError(f"{source}unknown key {key!r}; {hint}")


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


def parse_assignment(text: str) -> tuple[str, Any]:
    """Split ``section.key=TOML_VALUE`` into (key, value); exactly one TOML value. A
    ValueError says what is wrong.

    >>> parse_assignment('sim.vr=100'), parse_assignment('experiment.task="b"')
    (('sim.vr', 100), ('experiment.task', 'b'))
    """
    key, sep, raw = text.partition("=")
    key = key.strip()
    if not sep:
        raise ValueError(f"{text!r}: expected KEY=VALUE, e.g. sim.vr=100")
    if key not in known_keys():
        raise _unknown_key(key)
    try:
        document = tomllib.loads(f"v = {raw.strip()}")
    except tomllib.TOMLDecodeError:
        raise ValueError(
            f"{key} = {raw.strip()!r} is not a TOML value (numbers as 100, booleans as "
            'true, strings in quotes as "b", lists as [150, 250])'
        ) from None
    if list(document) != ["v"]:  # e.g. "100\n[sim]\nradius = 1": never drop the rest
        raise ValueError(f"{key} = {raw.strip()!r} holds more than one TOML value; give "
                         "exactly one")
    return key, document["v"]


def _merge(raw: dict[str, dict[str, Any]], data: Mapping[str, Any], source: str) -> None:
    for section, table in data.items():
        if not isinstance(table, Mapping) and section not in SECTIONS:
            raise _unknown_key(section, f"{source}: {section} = {table!r} is a key outside any "
                                        "table [section]: ")
        if section not in SECTIONS:
            raise ValueError(f"{source}: unknown section [{section}]; sections are "
                             f"{', '.join(SECTIONS)}")
        if not isinstance(table, Mapping):
            raise ValueError(f"{source}: {section} must be a table [{section}]")
        for key, value in table.items():
            if f"{section}.{key}" not in known_keys():
                raise _unknown_key(f"{section}.{key}", f"{source}: ")
            if value is not None:  # None = unset: the key keeps its default
                raw[section][key] = value


def _nest(values: Mapping[str, Any]) -> dict[str, dict[str, Any]]:
    nested: dict[str, dict[str, Any]] = {}
    for key, value in values.items():
        if key not in known_keys():
            raise _unknown_key(key)
        section, _, name = key.partition(".")
        nested.setdefault(section, {})[name] = plain(value)
    return nested


def read_toml(path: Path) -> dict[str, Any]:
    """A TOML file's tables; ValueError naming the file when it cannot be read or parsed."""
    try:
        # utf-8-sig: a byte-order mark, which some editors write, is no TOML statement.
        return tomllib.loads(Path(path).read_bytes().decode("utf-8-sig"))
    except OSError as exc:
        raise ValueError(f"cannot read config file {path}: {exc.strerror}") from None
    except UnicodeDecodeError as exc:
        raise ValueError(f"config file {path} is not UTF-8 text ({exc.reason} at byte "
                         f"{exc.start})") from None
    except tomllib.TOMLDecodeError as exc:
        raise ValueError(f"config file {path} is not valid TOML: {exc}") from None


#: One config file, several (merged in order, later ones winning), or none.
ConfigPaths = Path | Sequence[Path] | None


def config_paths(path: ConfigPaths) -> list[Path]:
    """``load_config``'s ``path`` as a list of files, in order."""
    if path is None:
        return []
    if isinstance(path, str | Path):
        return [Path(path)]
    return [Path(p) for p in path]


def load_config(
    path: ConfigPaths = None,
    overrides: Sequence[str] = (),
    *,
    base: Mapping[str, Mapping[str, Any]] | None = None,
    defaults: Mapping[str, Any] | None = None,
    options: Mapping[str, tuple[str, Any]] | None = None,
) -> Config:
    """Build a validated Config. Later sources win: the packages' defaults, a command's
    ``defaults`` (dotted key -> value), ``base`` (e.g. a run.json's config), the TOML file at
    ``path`` (or each of several, in order), then each ``KEY=VALUE`` override, then the
    command's explicit ``options`` (dotted key -> (option text, value), e.g.
    ``{"experiment.trials": ("--trials 100", 100)}``). Two overrides, or an option and an
    override, that set one key to different values are refused: neither silently loses."""
    raw: dict[str, dict[str, Any]] = {name: {} for name in SECTIONS}
    _merge(raw, _nest(defaults or {}), "defaults")
    if base is not None:
        _merge(raw, base, "base config")
    for file in config_paths(path):
        _merge(raw, read_toml(file), str(file))
    assigned: dict[str, Any] = {}
    for text in overrides:
        key, value = parse_assignment(text)
        if key in assigned and plain(assigned[key]) != plain(value):
            raise ValueError(f"--set {key}={toml_value(assigned[key])} and --set "
                             f"{key}={toml_value(value)} disagree; give one of them")
        assigned[key] = value
        _merge(raw, _nest({key: value}), "--set")
    for key, (option, value) in (options or {}).items():
        if key in assigned and assigned[key] != plain(value):
            raise ValueError(f"{option} and --set {key}={toml_value(assigned[key])} disagree; "
                             "give one of them")
        _merge(raw, _nest({key: value}), option)
    return build_config(raw)


def build_config(raw: Mapping[str, Mapping[str, Any]]) -> Config:
    """Construct the dataclasses from plain sections (every value is validated there; a
    numpy number or array is taken as the Python number or list it holds)."""
    return Config(**{name: SECTIONS[name](**{k: _python(v) for k, v in raw.get(name, {}).items()})
                     for name in SECTIONS})


def _python(value: Any) -> Any:
    """``value`` with numpy scalars and arrays as Python numbers and lists (np.float32(0.5)
    is 0.5), so that run.json and the config hash see plain values."""
    if isinstance(value, np.generic | np.ndarray):
        return value.tolist()
    if isinstance(value, list | tuple):
        return type(value)(_python(v) for v in value)
    return value
