"""``pursuit-bn structure``: the structure side on its own. Run profit sharing (ps), or another
learner, up to ``improve_at`` and learn the network from the same episodes under every
sample-row definition, so the definitions can be compared on the learner's data alone
(Table 4's edges at R are a property of the data, not of the ps+bn effect)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import astuple, dataclass, fields
from pathlib import Path

from experiments.config import Config, with_method
from experiments.config.methods import MethodSpec, Task
from experiments.config.paper_reference import PAPER_EDGES_AT_R
from experiments.execute.backends import open_backend
from experiments.run.runner import Runner, learn_network
from experiments.run.samples import sample_data
from experiments.stats.intervals import format_estimate, mean_ci
from experiments.store.workspace import output_folder
from experiments.util.atomic import write_atomic
from experiments.util.text_tables import csv_text, markdown_table
from learning import REWARD_NODE, SampleMemory, SampleRows

__all__ = ["StructureRow", "memory_study", "structure_command", "structure_csv",
           "structure_study", "summarize"]


@dataclass(frozen=True)
class StructureRow:
    """The network one row definition gives on one task and seed's prefix of a learner."""

    task: str
    learner: str
    seed: int
    sample_rows: str
    n_samples: int
    edges: int
    edges_at_r: int
    boosted: int
    boosted_on_le2_samples: int
    boosted_p1: int


def memory_study(memory: SampleMemory, config: Config, seed: int,
                 search_seed: int) -> list[StructureRow]:
    """One row per sample-row definition, from the episodes in ``memory``: samples, edges,
    edges at R, boosted pairs, how many rest on at most two samples or have p = 1."""
    rows = []
    for definition in SampleRows:
        data = sample_data(memory, definition)
        dag, best = learn_network(data, config.bayes, search_seed,
                                  boost_p0=config.learning.boost_p0)
        rows.append(StructureRow(
            task=str(config.experiment.task), learner=config.experiment.method.learner,
            seed=seed, sample_rows=definition.value,
            n_samples=data.n_rows, edges=dag.number_of_edges(),
            edges_at_r=dag.degree(REWARD_NODE), boosted=len(best),
            boosted_on_le2_samples=sum(1 for b in best if b.n_samples <= 2),
            boosted_p1=sum(1 for b in best if b.probability >= 1.0 - 1e-12),
        ))
    return rows


def structure_study(config: Config, seed: int) -> list[StructureRow]:
    """``memory_study`` of the prefix of ``config``'s learner with ``seed`` (without the
    improvement; nothing after ``improve_at`` is run). A top-level function, so an executor
    can take it."""
    runner = Runner(with_method(config, MethodSpec(config.experiment.method.learner, False)),
                    seed)
    runner.run_trials(config.experiment.split)
    return memory_study(runner.recorder.memory, config, seed, runner.search_seed)


def structure_csv(rows: Sequence[StructureRow]) -> str:
    """All rows as CSV (one per task x seed x definition)."""
    return csv_text([f.name for f in fields(StructureRow)], [astuple(r) for r in rows])


def summarize(rows: Sequence[StructureRow], paper: Mapping[Task, int]) -> str:
    """A Markdown table: per definition and task, edges at R, samples and boosted pairs on
    at most 2 samples as mean ± 95% CI over seeds, beside the paper's Table 4."""
    tasks = sorted({r.task for r in rows})
    learners = ", ".join(sorted({r.learner for r in rows}))
    header = [f"sample rows ({learners})",
              *(f"edges at R ({t}; paper {paper.get(Task(t), '-')})" for t in tasks),
              *(f"samples ({t})" for t in tasks),
              *(f"boosted on <= 2 samples ({t})" for t in tasks)]
    table = []
    for definition in SampleRows:
        cells = [definition.value]
        for key in ("edges_at_r", "n_samples", "boosted_on_le2_samples"):
            for task in tasks:
                values = [float(getattr(r, key)) for r in rows
                          if r.task == task and r.sample_rows == definition.value]
                cells.append(format_estimate(mean_ci(values), digits=1))
        table.append(cells)
    return "\n".join(markdown_table(header, table)) + "\n"


def structure_command(configs: Sequence[Config], seeds: int, out: Path, *, workers: int,
                      scheduler: str | None = None, quiet: bool = False,
                      seed_start: int = 0) -> None:
    """The study for every config (one per task) and seed; writes structure.csv and
    structure.md into ``out`` and prints the table."""
    jobs = [(config, seed) for config in configs
            for seed in range(seed_start, seed_start + seeds)]
    with open_backend(workers, scheduler) as backend, output_folder(out):
        results = backend.run_jobs(structure_study, jobs, desc="structure", quiet=quiet)
        rows = [row for result in results for row in result]
        table = summarize(rows, paper=PAPER_EDGES_AT_R)
        write_atomic(out / "structure.csv", structure_csv(rows))
        write_atomic(out / "structure.md", table)
    print(table, end="")
    print(f"wrote {out / 'structure.csv'} and {out / 'structure.md'}")
