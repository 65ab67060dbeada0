"""The search space of ``pursuit-bn tune``: a TOML file with one table per config key
(``[sim.vr]`` with ``choices = [...]``, or ``low``/``high`` with optional ``log`` and
``step``) and an optional ``[objective]`` table of weights, read and checked whole before
anything runs, and turned into Optuna distributions and back into config values."""

from __future__ import annotations

import dataclasses
import math
import tomllib
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from experiments.config import (
    SECTIONS,
    Config,
    known_keys,
    parse_assignment,
    read_toml,
    toml_value,
)
from sim.validation import Constraint, Interval

__all__ = ["OBJECTIVE_TABLE", "Dimension", "SearchSpace", "read_space"]

OBJECTIVE_TABLE = "objective"
RANGE_FIELDS = {"low", "high", "log", "step"}


@dataclass(frozen=True)
class Dimension:
    """One searched key: its choices (categorical), or an int or float range."""

    key: str
    kind: str  # "choices", "int" or "float"
    choices: tuple[Any, ...] = ()
    low: float = 0.0
    high: float = 0.0
    log: bool = False
    step: float | None = None

    def distribution(self) -> Any:
        """The Optuna distribution (lists, e.g. a start position, as their TOML text)."""
        from optuna.distributions import (
            CategoricalDistribution,
            FloatDistribution,
            IntDistribution,
        )

        if self.kind == "choices":
            return CategoricalDistribution([_encode(c) for c in self.choices])
        if self.kind == "int":
            return IntDistribution(int(self.low), int(self.high), log=self.log,
                                   step=int(self.step or 1))
        return FloatDistribution(self.low, self.high, log=self.log, step=self.step)

    def grid(self) -> list[Any] | None:
        """Every value the dimension can take, as Optuna values (None: a continuous range).

        >>> Dimension("sim.hold_limit", "int", low=5, high=15, step=5).grid()
        [5, 10, 15]
        """
        if self.kind == "choices":
            return [_encode(c) for c in self.choices]
        if self.kind == "float" and self.step is None:
            return None
        step = self.step or 1
        n = round((self.high - self.low) / step)
        if self.kind == "int":
            return [int(self.low + i * step) for i in range(n + 1)]
        return [self.low + i * step for i in range(n + 1)]

    def value(self, suggested: Any) -> Any:
        """The config value of an Optuna parameter value."""
        if self.kind == "choices" and isinstance(suggested, str) and suggested.startswith("["):
            return tomllib.loads(f"v = {suggested}")["v"]
        return suggested

    def describe(self) -> str:
        """One line for tune.md, e.g. ``sim.vr: low = 60, high = 180, step = 20``."""
        if self.kind == "choices":
            return f"{self.key}: choices = {toml_value(list(self.choices))}"
        text = f"{self.key} ({self.kind}): low = {_num(self.low)}, high = {_num(self.high)}"
        if self.log:
            text += ", log"
        if self.step is not None:
            text += f", step = {_num(self.step)}"
        return text

    def as_plain(self) -> dict[str, Any]:
        """The dimension as plain JSON values (the study's record of its space)."""
        return {k: list(v) if isinstance(v, tuple) else v
                for k, v in dataclasses.asdict(self).items()}


def _num(value: float) -> str:
    return str(int(value)) if float(value).is_integer() else repr(value)


def _encode(choice: Any) -> Any:
    return toml_value(choice) if isinstance(choice, list) else choice


@dataclass(frozen=True)
class SearchSpace:
    """The searched keys in file order, and the ``[objective]`` table as given."""

    dimensions: tuple[Dimension, ...]
    objective: dict[str, Any]

    @property
    def keys(self) -> list[str]:
        return [d.key for d in self.dimensions]

    def distributions(self) -> dict[str, Any]:
        """Key -> Optuna distribution, for ``study.ask``."""
        return {d.key: d.distribution() for d in self.dimensions}

    def grid(self) -> dict[str, list[Any]] | None:
        """Key -> every value, when every dimension is finite (for Optuna's GridSampler)."""
        grids = {d.key: d.grid() for d in self.dimensions}
        if any(g is None for g in grids.values()):
            return None
        return {k: g for k, g in grids.items() if g is not None}

    @property
    def all_choices(self) -> bool:
        return all(d.kind == "choices" for d in self.dimensions)

    def values(self, params: Mapping[str, Any]) -> dict[str, Any]:
        """Key -> config value of a trial's parameters."""
        return {d.key: d.value(params[d.key]) for d in self.dimensions}


def _constraint(key: str) -> Constraint | None:
    """The key's declared constraint (``sim.params.param``), or None (``bayes``' keys and the
    structured values declare none)."""
    section, _, name = key.partition(".")
    field = next(f for f in dataclasses.fields(SECTIONS[section]) if f.name == name)
    return field.metadata.get("constraint")


def _kind(key: str) -> str:
    """``int``, ``float`` or ``other``: from the key's declared constraint, else from the type
    of its default value. The ends' bounds are the constraint's too: ``read_space`` tries
    each end on the config, whose check is the declared one (and the cross-field rules)."""
    rule = _constraint(key)
    if rule is not None:
        return ("int" if rule.integer else "float") if isinstance(rule, Interval) else "other"
    section, _, name = key.partition(".")
    default = getattr(getattr(Config(), section), name)
    if isinstance(default, bool):
        return "other"
    if isinstance(default, int):
        return "int"
    return "float" if isinstance(default, float) else "other"


def _number(where: str, name: str, value: Any, kind: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise ValueError(f"{where} {name} = {value!r}: must be a number")
    if kind == "int" and not isinstance(value, int):
        raise ValueError(f"{where} {name} = {value!r}: the key takes integers")
    if not math.isfinite(value):
        raise ValueError(f"{where} {name} = {value!r}: must be finite")
    return value


def _choices(where: str, key: str, table: Mapping[str, Any]) -> Dimension:
    if set(table) != {"choices"}:
        raise ValueError(f"{where} choices cannot be combined with "
                         f"{', '.join(sorted(set(table) - {'choices'}))}")
    choices = table["choices"]
    if not isinstance(choices, list) or not choices:
        raise ValueError(f"{where} choices must be a non-empty array, e.g. [100.0, 140.0]")
    if len({toml_value(c) for c in choices}) != len(choices):
        raise ValueError(f"{where} choices repeat a value")
    return Dimension(key, "choices", choices=tuple(choices))


def _range(where: str, key: str, table: Mapping[str, Any]) -> Dimension:
    kind = _kind(key)
    if kind == "other":
        raise ValueError(f"{where} {key} is not a number: give choices = [...]")
    unknown = set(table) - RANGE_FIELDS
    if unknown or not {"low", "high"} <= set(table):
        extra = f"; unknown: {', '.join(sorted(unknown))}" if unknown else ""
        raise ValueError(f"{where} give choices = [...], or low and high (with optional log "
                         f"and step){extra}")
    low = _number(where, "low", table["low"], kind)
    high = _number(where, "high", table["high"], kind)
    if not low < high:
        raise ValueError(f"{where} low = {low} >= high = {high}: an empty range")
    log = table.get("log", False)
    if not isinstance(log, bool):
        raise ValueError(f"{where} log = {log!r}: must be true or false")
    if log and low <= 0:
        raise ValueError(f"{where} log = true needs low > 0, got {low}")
    step = table.get("step")
    if step is not None:
        step = _number(where, "step", step, kind)
        if log:
            raise ValueError(f"{where} give log or step, not both")
        n = (high - low) / step if step > 0 else -1.0
        if step <= 0 or abs(n - round(n)) > 1e-9:
            raise ValueError(f"{where} step = {step}: must be > 0 and divide high - low = "
                             f"{high - low}")
    return Dimension(key, kind, low=float(low) if kind == "float" else int(low),
                     high=float(high) if kind == "float" else int(high), log=log, step=step)


def _dimension(where: str, key: str, table: Any) -> Dimension:
    if key not in known_keys():
        try:  # the config's own message, with its "did you mean" hint
            parse_assignment(f"{key}=0")
        except ValueError as exc:
            raise ValueError(f"{where.rstrip(':')}: {exc}") from None
    if key.startswith("experiment."):
        raise ValueError(f"{where} experiment keys describe the schedule, not the world or "
                         "the learner: set them as the tasks, methods, trials or fixed overrides")
    if not isinstance(table, Mapping):
        raise ValueError(f"{where} must be a table: [{key}] with choices = [...] or low/high")
    return (_choices if "choices" in table else _range)(where, key, table)


def read_space(path: Path, check: Callable[[str, Any], None]) -> SearchSpace:
    """Read and check a space file; ``check(key, value)`` raises ValueError for a value the
    config would refuse (every choice and both ends of every range are tried). Raises a
    one-line ValueError naming the file and the table for anything wrong."""
    data = read_toml(path)
    dims: list[Dimension] = []
    objective: dict[str, Any] = {}
    for section, tables in data.items():
        if section == OBJECTIVE_TABLE:
            objective = dict(tables)
            continue
        if section not in SECTIONS:
            raise ValueError(f"{path}: unknown section [{section}]; give tables such as "
                             f"[sim.vr] (sections: {', '.join(SECTIONS)}) or [objective]")
        if not isinstance(tables, Mapping):
            raise ValueError(f"{path}: {section} must hold tables such as [{section}.KEY]")
        for name, table in tables.items():
            key = f"{section}.{name}"
            dims.append(_dimension(f"{path}: [{key}]", key, table))
    if not dims:
        raise ValueError(f"{path}: no key to search; add a table such as [sim.vr] with "
                         "choices = [100.0, 140.0]")
    for dim in dims:
        tried = ([("choice", c) for c in dim.choices] if dim.kind == "choices"
                 else [("low", dim.low), ("high", dim.high)])
        for what, value in tried:
            try:
                check(dim.key, value)
            except ValueError as exc:
                raise ValueError(f"{path}: [{dim.key}] {what} {toml_value(value)}: "
                                 f"{exc}") from None
    return SearchSpace(tuple(dims), objective)
