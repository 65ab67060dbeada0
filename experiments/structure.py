"""The structure side on its own: run profit sharing (ps) up to ``improve_at`` and learn the
network from the same episodes under every sample-row definition, so the definitions can be
compared on ps data only (issue 7: Table 4's edges at R are a property of the data, not of
the ps+bn effect)."""

from __future__ import annotations

from typing import Any

from experiments.batch import with_method
from experiments.config import Config, build_config
from experiments.run import Runner, learn_network
from experiments.stats import format_estimate, mean_ci
from learning import SampleRows

__all__ = ["structure_csv", "structure_study", "summarize"]


def structure_study(config: Config | dict[str, Any], seed: int) -> list[dict[str, Any]]:
    """One row per sample-row definition: samples, edges, edges at R, boosted pairs and how
    many of them rest on at most two samples, for the ps prefix of ``config`` and ``seed``.
    The method is forced to ``ps``, so nothing after ``improve_at`` is run. A top-level
    function of plain arguments, so an executor can take it."""
    if not isinstance(config, Config):
        config = build_config(config)
    runner = Runner(with_method(config, "ps"), seed)
    runner.run_trials(config.experiment.split)
    memory = runner.learner.memory
    rows = []
    for definition in SampleRows:
        data, dag, best = learn_network(memory.columns(definition), config.bayes,
                                        runner.search_seed)
        rows.append({
            "task": config.experiment.task,
            "seed": seed,
            "sample_rows": definition.value,
            "n_samples": data.n_rows,
            "edges": dag.number_of_edges(),
            "edges_at_r": dag.degree("R"),
            "boosted": len(best),
            "boosted_on_le2_samples": sum(1 for b in best if b.n_samples <= 2),
            "boosted_p1": sum(1 for b in best if b.probability >= 1.0 - 1e-12),
        })
    return rows


COLUMNS = ("task", "seed", "sample_rows", "n_samples", "edges", "edges_at_r", "boosted",
           "boosted_on_le2_samples", "boosted_p1")


def structure_csv(rows: list[dict[str, Any]]) -> str:
    """All rows as CSV (one per task x seed x definition)."""
    lines = [",".join(COLUMNS)]
    lines += [",".join(str(row[c]) for c in COLUMNS) for row in rows]
    return "\n".join(lines) + "\n"


def summarize(rows: list[dict[str, Any]], paper: dict[str, int]) -> str:
    """A Markdown table: per definition and task, edges at R and samples as mean ± 95% CI
    over seeds, beside the paper's Table 4."""
    tasks = sorted({r["task"] for r in rows})
    header = ["sample rows", *(f"edges at R ({t}; paper {paper.get(t, '-')})" for t in tasks),
              *(f"samples ({t})" for t in tasks), *(f"boosted on <= 2 samples ({t})"
                                                    for t in tasks)]
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for definition in SampleRows:
        cells = [definition.value]
        for key in ("edges_at_r", "n_samples", "boosted_on_le2_samples"):
            for task in tasks:
                values = [float(r[key]) for r in rows
                          if r["task"] == task and r["sample_rows"] == definition.value]
                cells.append(format_estimate(mean_ci(values), digits=1))
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"
