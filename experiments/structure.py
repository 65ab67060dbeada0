"""The structure side on its own: run profit sharing (ps) up to ``improve_at`` and learn the
network from the same episodes under every sample-row definition, so the definitions can be
compared on ps data only (issue 7: Table 4's edges at R are a property of the data, not of
the ps+bn effect)."""

from __future__ import annotations

import dataclasses
from typing import Any

from bayes import DiscreteData, best_values, learn_structure
from experiments.config import Config
from experiments.run import Runner
from learning import NONE, SampleMemory, SampleRows

__all__ = ["structure_study"]


def structure_study(config: Config, seed: int) -> list[dict[str, Any]]:
    """One row per sample-row definition: samples, edges, edges at R, boosted pairs and how
    many of them rest on at most two samples, for the ps prefix of ``config`` and ``seed``.
    The method is forced to ``ps``, so nothing after ``improve_at`` is run."""
    ps = dataclasses.replace(config, experiment=dataclasses.replace(
        config.experiment, method="ps"))
    runner = Runner(ps, seed)
    runner.run_trials(config.experiment.split)
    memory = runner.learner.memory
    search = config.bayes
    rows = []
    for definition in SampleRows:
        data = DiscreteData.from_columns(memory.columns(definition),
                                         states=SampleMemory.states())
        dag = learn_structure(data, max_parents=search.max_parents or None,
                              tabu_length=search.tabu_length, max_iter=search.max_iter,
                              seed=runner.search_seed)
        best = best_values(dag, data, "R", "positive", exclude=(NONE,))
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
