"""A study file (``pursuit-bn study STUDY.toml``; docs/study-command.md): the rungs, learners,
seeds, improve_at values, windows and margins of one registered family, read and checked
whole before anything runs; every refusal is one line naming the file, the table and the key,
and what to fix. The configs of the study's runs are built here too, so a bad value of a
learner's ``set`` table or of the study's config file is refused with the rest."""

from __future__ import annotations

import difflib
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from experiments.config.loading import load_config, read_toml
from experiments.config.methods import MethodSpec, Task
from experiments.config.scenarios import scenario_file, scenario_names
from experiments.config.settings import Config, known_keys, with_improve_at, with_method
from experiments.config.study_spec import StudyLearner, StudyRung, StudySpec

__all__ = ["FIXED", "StudyFileError", "read_study"]

#: The keys a study fixes itself: neither its config file nor a learner's ``set`` may.
FIXED = ("experiment.task", "experiment.method", "experiment.trials", "experiment.improve_at")
TOP = ("trials", "seeds", "seed_start", "improve_at", "window", "margin", "learner", "rung",
       "config")


class StudyFileError(ValueError):
    """A study file that cannot be run, in one line: the file, the table, the key, the fix."""


def _fail(path: Path, table: str, key: str, fix: str) -> StudyFileError:
    return StudyFileError(f"{path}: {table}: {key}: {fix}")


def _int(path: Path, table: str, key: str, value: Any, low: int, high: int | None = None) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < low or (
            high is not None and value > high):
        span = f">= {low}" if high is None else f"in {low}..{high}"
        raise _fail(path, table, key, f"{value!r} must be an integer {span}")
    return value


def _fraction(path: Path, table: str, key: str, value: Any, *, zero: bool) -> float:
    ok = isinstance(value, int | float) and not isinstance(value, bool) and (
        0.0 <= value <= 1.0 if zero else 0.0 < value <= 1.0)
    if not ok:
        span = "in [0, 1]" if zero else "in (0, 1]"
        raise _fail(path, table, key, f"{value!r} must be a number {span}")
    return float(value)


def _table(path: Path, where: str, key: str, value: Any, keys: tuple[str, ...]) -> dict[str, Any]:
    if not isinstance(value, dict):
        raise _fail(path, where, key, f"must be a table with the keys {', '.join(keys)}")
    return value


def _unknown(path: Path, where: str, table: Mapping[str, Any], keys: tuple[str, ...]) -> None:
    for key in table:
        if key not in keys:
            close = difflib.get_close_matches(key, keys, n=1)
            hint = f"did you mean {close[0]}?" if close else f"the keys are {', '.join(keys)}"
            raise _fail(path, where, key, f"unknown key; {hint}")


def _required(path: Path, where: str, table: Mapping[str, Any], keys: tuple[str, ...]) -> None:
    for key in keys:
        if key not in table:
            raise _fail(path, where, key, "missing; every study file gives it")


def _settable(path: Path, where: str, key: str) -> None:
    if key not in known_keys():
        close = difflib.get_close_matches(key, known_keys(), n=1, cutoff=0.6)
        hint = f"did you mean {close[0]}?" if close else "`pursuit-bn config` lists every key"
        raise _fail(path, where, key, f"unknown config key; {hint}")
    if key in FIXED:
        raise _fail(path, where, key, "the study sets it (trials, improve_at, [[rung]] task, "
                                      "[[learner]] method); remove it here")


def _learner(path: Path, i: int, entry: Any) -> StudyLearner:
    where = f"[[learner]] {i}"
    entry = _table(path, "[[learner]]", str(i), entry, ("method", "set"))
    _unknown(path, where, entry, ("method", "set"))
    _required(path, where, entry, ("method",))
    try:
        method = MethodSpec.parse(entry["method"], "method")
    except ValueError as exc:
        raise StudyFileError(f"{path}: {where}: {exc}") from None
    if method.bn:
        raise _fail(path, where, "method", f"{method.name!r}: give the learner without "
                                           f"+bn ({method.learner}); the study adds it")
    return StudyLearner(method, _overrides(path, where, entry))


def _overrides(path: Path, where: str, entry: Mapping[str, Any]) -> tuple[tuple[str, Any], ...]:
    """An entry's optional ``set`` table of config keys, flattened: {"learning.alpha" = 0.3}
    and {learning.alpha = 0.3} (a nested table) alike."""
    given = _table(path, where, "set", entry.get("set", {}), ("section.key",))
    overrides = {}
    for key, value in given.items():
        nested = value.items() if isinstance(value, dict) else [("", value)]
        overrides.update({f"{key}.{sub}".rstrip("."): v for sub, v in nested})
    for key in overrides:
        _settable(path, f"{where} set", key)
    return tuple(overrides.items())


def _rung(path: Path, i: int, entry: Any, methods: list[str], n_at: int) -> StudyRung:
    where = f"[[rung]] {i}"
    keys = ("scenario", "task", "baseline")
    entry = _table(path, "[[rung]]", str(i), entry, keys)
    _unknown(path, where, entry, (*keys, "set"))
    _required(path, where, entry, keys)
    if entry["scenario"] not in scenario_names():
        raise _fail(path, where, "scenario", f"{entry['scenario']!r} is no scenario; the "
                                             f"scenarios are {', '.join(scenario_names())}")
    try:
        task = Task.parse(entry["task"], "task")
    except ValueError as exc:
        raise StudyFileError(f"{path}: {where}: {exc}") from None
    baseline = _table(path, where, "baseline", entry["baseline"], tuple(methods))
    _unknown(path, f"{where} baseline", baseline, tuple(methods))
    values = {}
    for method in methods:
        b = baseline.get(method)
        if not isinstance(b, list) or len(b) != n_at:
            raise _fail(path, f"{where} baseline", method,
                        f"{b!r}: give a list of {n_at} registered baseline successes, one "
                        "per improve_at")
        values[method] = tuple(_fraction(path, f"{where} baseline", f"{method}[{k}]", v,
                                         zero=True) for k, v in enumerate(b))
    return StudyRung(entry["scenario"], task, values, _overrides(path, where, entry))


def _config_file(path: Path, value: Any) -> tuple[Path, dict[str, Any]]:
    if not isinstance(value, str) or not value:
        raise _fail(path, "(top level)", "config", f"{value!r} must be the path of a TOML "
                                                   "config file, relative to the study file")
    file = (path.parent / value).resolve()
    try:
        tables = read_toml(file)
    except ValueError as exc:
        raise _fail(path, "(top level)", "config", str(exc)) from None
    for section, table in tables.items():
        for key in table if isinstance(table, dict) else [""]:
            _settable(path, f"config {value}", f"{section}.{key}".rstrip("."))
    return file, tables


def read_study(path: Path) -> StudySpec:
    """The study file at ``path``, checked whole, every run's config built; a
    ``StudyFileError`` (a ValueError) in one line otherwise."""
    path = Path(path)
    try:
        data = read_toml(path)
    except ValueError as exc:
        raise StudyFileError(str(exc).replace("config file", "study file", 1)) from None
    top = "(top level)"
    _unknown(path, top, data, TOP)
    _required(path, top, data, ("trials", "seeds", "seed_start", "improve_at", "window",
                                "margin", "learner", "rung"))
    trials = _int(path, top, "trials", data["trials"], 3)
    seeds = _int(path, top, "seeds", data["seeds"], 2)
    seed_start = _int(path, top, "seed_start", data["seed_start"], 0)
    window = _int(path, top, "window", data["window"], 1)
    if window > trials - 2:  # an improve_at >= 1 and a second window >= 1 trial
        raise _fail(path, top, "window", f"{window} leaves no room in {trials} trials; at "
                                         f"most trials - 2 = {trials - 2}")
    at = data["improve_at"]
    if not isinstance(at, list) or not at:
        raise _fail(path, top, "improve_at", f"{at!r} must be a list of trials, e.g. [300, "
                                             "1000]")
    improve_at = tuple(_int(path, top, f"improve_at[{k}]", v, 1, trials - window - 1)
                       for k, v in enumerate(at))
    if list(improve_at) != sorted(set(improve_at)):
        raise _fail(path, top, "improve_at", f"{at!r} must be increasing, without repeats")
    margin = _table(path, top, "margin", data["margin"], ("relative", "floor"))
    _unknown(path, "[margin]", margin, ("relative", "floor"))
    _required(path, "[margin]", margin, ("relative", "floor"))
    relative = _fraction(path, "[margin]", "relative", margin["relative"], zero=False)
    floor = _fraction(path, "[margin]", "floor", margin["floor"], zero=False)
    if not isinstance(data["learner"], list) or not data["learner"]:
        raise _fail(path, top, "learner", "give one [[learner]] table per learner")
    learners = tuple(_learner(path, i, e) for i, e in enumerate(data["learner"], start=1))
    methods = [learner.method.name for learner in learners]
    if len(set(methods)) != len(methods):
        raise _fail(path, "[[learner]]", "method", f"{methods}: each learner once")
    if not isinstance(data["rung"], list) or not data["rung"]:
        raise _fail(path, top, "rung", "give one [[rung]] table per scenario × task")
    rungs = tuple(_rung(path, i, e, methods, len(improve_at))
                  for i, e in enumerate(data["rung"], start=1))
    labels = [r.label for r in rungs]
    if len(set(labels)) != len(labels):
        raise _fail(path, "[[rung]]", "scenario, task", f"{labels}: each rung once")
    config, tables = (None, {}) if "config" not in data else _config_file(path, data["config"])
    baselines = {}
    for i, rung in enumerate(rungs, start=1):
        for j, learner in enumerate(learners, start=1):
            baselines[(i - 1, learner.method.name)] = _baseline_config(
                path, (i, rung), (j, learner), tables, trials, improve_at)
    return StudySpec(path, trials, seeds, seed_start, improve_at, window, relative, floor,
                     learners, rungs, config, baselines)


def _baseline_config(path: Path, rung: tuple[int, StudyRung],
                     learner: tuple[int, StudyLearner], tables: Mapping[str, Any],
                     trials: int, improve_at: tuple[int, ...]) -> Config:
    """The learner alone on the rung: the config file, under the scenario, under the
    learner's ``set``, under the study's keys; its shadow network at the last improve_at
    (so it continues from the prefix up to there, which the last run with the improvement
    shares)."""
    (i, r), (j, entry) = rung, learner
    options = {key: (f"[[rung]] {i} set", value) for key, value in r.overrides}
    for key, value in entry.overrides:
        if key in options:
            raise _fail(path, f"[[learner]] {j} set", key, f"[[rung]] {i} sets it too; set "
                        "a key in one of them")
        options[key] = (f"[[learner]] {j} set", value)
    options.update({"experiment.task": ("task", r.task.value),
                    "experiment.method": ("method", entry.method.name),
                    "experiment.trials": ("trials", trials),
                    "experiment.improve_at": ("improve_at", improve_at[-1])})
    try:
        base = load_config([scenario_file(r.scenario)], base=tables, options=options)
        for at in improve_at:  # the runs with the improvement are valid too
            with_improve_at(with_method(base, entry.method.with_bn(True)), at)
    except ValueError as exc:
        raise StudyFileError(f"{path}: [[rung]] {i} ({r.label}) × [[learner]] {j} "
                             f"({entry.method}): {exc}") from None
    return base
