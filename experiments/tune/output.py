"""What ``pursuit-bn tune`` writes from its study: ``points.csv`` (one row per evaluated
point), ``best.toml`` (a config file that ``run --config`` takes as it is) and ``tune.md``
(the best points with their values and CIs over seeds, the space, the objective). No timings,
so the same uninterrupted command gives the same bytes."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from experiments.config import SECTIONS, Config, plain, to_dict, toml_value
from experiments.stats.intervals import format_estimate, mean_ci
from experiments.tune.objectives import Objective
from experiments.tune.space import SearchSpace
from experiments.util.text_tables import csv_text, markdown_table

__all__ = ["StudySummary", "best_toml", "points_csv", "ranked", "state_text", "tune_md"]

#: Keys best.toml leaves to the command that runs it.
LEFT_OUT = ("experiment.task", "experiment.method")


@dataclass(frozen=True)
class StudySummary:
    """What the outputs say about the study's setup."""

    objective: Objective
    doc: str
    space: SearchSpace
    tasks: tuple[str, ...]
    seeds: tuple[int, ...]
    base: Config
    budget: int
    pruning: str
    sampler: str
    notes: tuple[str, ...] = ()


def state_text(trial: Any, retried: dict[int, int]) -> str:
    """``complete``, ``pruned after set j``, ``refused: ...``, ``failed ...``."""
    attrs = trial.user_attrs
    state = trial.state.name
    if state == "COMPLETE":
        return "complete"
    if state == "PRUNED":
        return f"pruned after set {attrs.get('result', {}).get('pruned_after_set', '?')}"
    if state == "FAIL":
        if "invalid" in attrs:
            return f"refused: {attrs['invalid']}"
        if "objective_error" in attrs:
            return f"objective failed: {attrs['objective_error']}"
        if "error" in attrs:
            return f"failed: {attrs['error']}"
        again = retried.get(trial.number)
        return "failed (interrupted)" + (f"; proposed again as trial {again}" if again else "")
    return state.lower()


def _shown(value: Any) -> Any:
    return toml_value(value) if isinstance(value, list) else value


def points_csv(trials: Sequence[Any], space: SearchSpace) -> str:
    """One row per trial: number, point, state, value, the searched values, each seed's
    value and the earlier trial of the same point."""
    retried = {t.user_attrs["retry_of"]: t.number for t in trials if "retry_of" in t.user_attrs}
    header = ["trial", "point", "state", "value", *space.keys, "seed_values", "same_as"]
    rows = []
    for t in trials:
        result = t.user_attrs.get("result", {})
        values = space.values(t.params) if set(t.params) == set(space.keys) else {}
        seeds = "; ".join(f"{k}={v!r}" for k, v in result.get("per_seed", {}).items())
        rows.append([t.number, t.user_attrs.get("point"), state_text(t, retried),
                     t.value if t.state.name == "COMPLETE" else None,
                     *(_shown(values.get(k)) for k in space.keys), seeds or None,
                     result.get("same_as")])
    return csv_text(header, rows)


def ranked(trials: Sequence[Any], direction: str) -> list[Any]:
    """The complete trials, best first, one per point (its first trial)."""
    seen: set[str] = set()
    first = []
    for t in trials:
        if t.state.name == "COMPLETE" and t.user_attrs.get("point") not in seen:
            seen.add(t.user_attrs.get("point"))
            first.append(t)
    sign = -1.0 if direction == "maximize" else 1.0
    return sorted(first, key=lambda t: (sign * t.value if math.isfinite(t.value)
                                        else math.inf, t.number))


def _changed(config: Config, keep: Sequence[str]) -> dict[str, dict[str, Any]]:
    """The keys of ``config`` that differ from the defaults (improve_at only when it is not
    trials // 2), and every key of ``keep``; never task and method."""
    ours, defaults = to_dict(config), to_dict(Config())
    exp = config.experiment
    out: dict[str, dict[str, Any]] = {}
    for section, table in ours.items():
        for key, value in table.items():
            dotted = f"{section}.{key}"
            if dotted in LEFT_OUT or value is None:
                continue
            if dotted == "experiment.improve_at" and exp.split == exp.trials // 2:
                continue
            if dotted in keep or value != defaults[section][key]:
                out.setdefault(section, {})[key] = value
    return out


def best_toml(config: Config, keys: Sequence[str], header: Sequence[str]) -> str:
    """A config file with the searched ``keys`` and whatever else differs from the defaults,
    each with its meaning; ``header`` lines become comments at the top."""
    docs = {f"{s}.{f.name}": f.metadata["doc"] for s, cls in SECTIONS.items()
            for f in dataclasses.fields(cls)}
    lines = [f"# {line}" for line in header]
    for section, table in _changed(config, keys).items():
        lines.append(f"\n[{section}]")
        for key, value in table.items():
            tuned = " (tuned)" if f"{section}.{key}" in keys else ""
            lines.append(f"# {docs[f'{section}.{key}']}{tuned}")
            lines.append(f"{key} = {toml_value(plain(value))}")
    return "\n".join(lines) + "\n"


def _counts(trials: Sequence[Any]) -> str:
    states = [t.state.name for t in trials]
    refused = sum(1 for t in trials if "invalid" in t.user_attrs)
    return (f"{states.count('COMPLETE')} complete, {states.count('PRUNED')} pruned, "
            f"{refused} refused by the config, {states.count('FAIL') - refused} failed "
            "(interrupted or an error; an interrupted point is proposed again)")


def _best_rows(best: Sequence[Any], space: SearchSpace) -> list[list[Any]]:
    rows = []
    for rank, t in enumerate(best, start=1):
        seeds = list(t.user_attrs.get("result", {}).get("per_seed", {}).values())
        finite = [v if math.isfinite(v) else None for v in seeds]
        values = space.values(t.params)
        rows.append([rank, t.number, f"{t.value:.4g}", format_estimate(mean_ci(finite), 3),
                     *(_shown(values[k]) for k in space.keys), f"`points/{t.user_attrs['point']}`"])
    return rows


def tune_md(trials: Sequence[Any], summary: StudySummary, top: int = 5) -> str:
    """The study in Markdown: objective, setup, best points, space, fixed config."""
    obj, space = summary.objective, summary.space
    best = ranked(trials, obj.direction)[:top]
    lines = [f"# pursuit-bn tune: {obj.name} over {', '.join(space.keys)}", "",
             f"Objective `{obj.name}` ({obj.direction}): {summary.doc}", "",
             f"Each point runs task{'s' if len(summary.tasks) > 1 else ''} "
             f"{', '.join(summary.tasks)} × seeds {', '.join(map(str, summary.seeds))} with "
             f"{summary.base.experiment.method}, {summary.base.experiment.trials} trials per "
             f"run. Sampler: {summary.sampler}. Pruning: {summary.pruning}.",
             *(f"\n{n}" for n in summary.notes), "",
             f"Points: {len(trials)} trial{'s' if len(trials) != 1 else ''} of a budget of "
             f"{summary.budget}: {_counts(trials)}.",
             "", "## Best points", ""]
    if best:
        header = ["rank", "trial", "value", "per-seed mean ± 95% CI (n)", *space.keys, "runs"]
        lines += markdown_table(header, _best_rows(best, space))
        terms = best[0].user_attrs.get("result", {}).get("terms")
        if terms:
            lines += ["", "Terms of the best point:", "",
                      *markdown_table(["term", "value"],
                                      [[k, f"{v:.4f}"] for k, v in terms.items()])]
        lines += ["", "The value is the objective over all the point's runs; the per-seed "
                      "column is the objective of each seed's runs alone, mean ± 95% "
                      "t-interval (for a mean such as `success` the two agree). "
                      "`best.toml` holds the best point: `pursuit-bn run --config best.toml "
                      "--seed 0` reruns it; `pursuit-bn report points/<id>` tabulates a "
                      "point's runs."]
    else:
        lines.append("No point is complete yet.")
    lines += ["", "## Search space", "", *(f"- {d.describe()}" for d in space.dimensions),
              "", "## Fixed config", "",
              "Keys the study fixed that differ from the defaults (from --config, --set, "
              "--trials), besides task and method:", ""]
    fixed = _changed(summary.base, ())
    lines += [f"- `{s}.{k}` = `{toml_value(plain(v))}`" for s, t in fixed.items()
              for k, v in t.items()] or ["- none"]
    return "\n".join(lines) + "\n"
