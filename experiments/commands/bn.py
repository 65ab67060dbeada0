"""``pursuit-bn bn``: the MDL network of any discrete CSV (one column per variable, a header
line), learned by the same search as the runs' (``bayes``), written as BIF (with its
maximum-likelihood CPTs), JSON and a PNG, with its MDL score; with a target column, eq. 4's
best value of each of the target's neighbours."""

from __future__ import annotations

import json
from collections.abc import Sequence
from contextlib import ExitStack
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from bayes import (
    BestValue,
    DiscreteData,
    Missing,
    SearchParams,
    best_values,
    learn_structure,
    mdl_score,
    to_bif,
    to_json,
)
from experiments.store.workspace import output_folder
from experiments.util.atomic import atomic_path
from experiments.util.errors import ArgumentError

__all__ = ["CsvNetwork", "RunSamples", "bn_command", "learn_csv", "run_samples"]


@dataclass(frozen=True)
class CsvNetwork:
    """A CSV's table, its learned network, the MDL score, and the best values (with a
    target)."""

    data: DiscreteData
    dag: Any
    mdl: float
    best: list[BestValue]


@dataclass(frozen=True)
class RunSamples:
    """What a run's search used beside its ``samples.csv``: every node's declared states
    (the run declares all 18 of every input, present in the rows or not), its ``bayes.*``
    settings and its search's seed (from the run's SeedSequence: it decides ties between
    equal-scoring moves)."""

    csv: Path
    states: dict[str, tuple[str, ...]]
    search: SearchParams
    seed: int


def run_samples(run_dir: Path) -> RunSamples:
    """The samples of the ps+bn run in ``run_dir`` with what its search used (run.json's
    config and seed); ValueError naming what is missing."""
    from experiments.run.runner import seed_streams
    from experiments.store.rundata import load_head
    from learning import SampleMemory
    from sim.sensing import state_names

    csv = run_dir / "samples.csv"
    if not csv.is_file():
        raise ArgumentError("from_run", str(run_dir), "no samples.csv (a ps+bn run folder, "
                            "or one with experiment.shadow_bn, has one)")
    head = load_head(run_dir)
    declared = SampleMemory.states(state_names(head.config.sim))
    states = {str(name): tuple(str(v) for v in values) for name, values in declared.items()}
    return RunSamples(csv, states, head.config.bayes, seed_streams(head.seed)[2])


def learn_csv(path: Path, search: SearchParams, *, target: str | None = None,
              positive: str | None = None, missing: Missing = "error",
              max_states: int | None = 100,
              states: dict[str, tuple[str, ...]] | None = None, seed: int = 0) -> CsvNetwork:
    """Read ``path`` (``DiscreteData.from_csv``, with the declared ``states`` of the columns
    that have them), learn its network (the search seeded with ``seed``), and with
    ``target`` the value of each neighbour that most raises p(target = positive).
    ValueError with one line for a bad CSV, an unknown target or a value the target never
    takes."""
    if (target is None) != (positive is None):
        raise ArgumentError("target", target, "and positive go together", show_value=False)
    data = DiscreteData.from_csv(path, states, missing=missing, max_states=max_states)
    if target is not None:
        if target not in data.names:
            raise ArgumentError("target", target, f"{path} has no such column (columns: "
                                f"{', '.join(data.names)})")
        values = data.states[data.names.index(target)]
        if positive not in values:
            raise ArgumentError("positive", positive, f"column {target!r} takes "
                                f"{', '.join(map(str, values))}")
    dag = learn_structure(data, max_parents=search.max_parents or None,
                          tabu_length=search.tabu_length, max_iter=search.max_iter,
                          seed=seed)
    best = [] if target is None else best_values(dag, data, target, positive)
    return CsvNetwork(data, dag, mdl_score(data, dag), best)


def _summary(net: CsvNetwork, path: Path, target: str | None,
             positive: str | None) -> dict[str, Any]:
    order = {name: i for i, name in enumerate(net.data.names)}
    return {
        "csv": str(path),
        "rows": net.data.n_rows,
        "columns": list(net.data.names),
        "mdl": net.mdl,
        "edges": sorted(([str(u), str(v)] for u, v in net.dag.edges()),
                        key=lambda e: (order[e[0]], order[e[1]])),
        "target": target,
        "positive": positive,
        "best_values": [{"node": b.node, "value": str(b.value), "probability": b.probability,
                         "n_samples": b.n_samples} for b in net.best],
    }


def bn_command(path: Path | None, out: Path, search: SearchParams | None = None, *,
               target: str | None = None, positive: str | None = None,
               missing: Missing = "error", max_states: int | None = 100,
               from_run: Path | None = None) -> list[Path]:
    """Learn the network of the CSV at ``path``, or of the run in ``from_run`` as the run
    learned it (its samples.csv, declared states, ``bayes.*`` settings and search seed;
    target R = positive unless given); write ``<stem>.bif``, ``.json``, ``.png`` and
    ``<stem>.summary.json`` into ``out``; print the score, edges and best values, and the
    states it inferred for each column without declared ones."""
    states: dict[str, tuple[str, ...]] | None = None
    seed = 0
    if from_run is not None:
        run = run_samples(from_run)
        path, states, search, seed = run.csv, run.states, run.search, run.seed
        if target is None:
            target, positive = "R", "positive"
    if path is None:
        raise ValueError("bn_command: give a CSV's path or from_run")
    net = learn_csv(path, search or SearchParams(), target=target, positive=positive,
                    missing=missing, max_states=max_states, states=states, seed=seed)
    inferred = [(n, s) for n, s in zip(net.data.names, net.data.states, strict=True)
                if states is None or n not in states]
    if inferred:
        print(f"{path}: no declared states for {len(inferred)} column(s); inferred from the "
              "values present (a state absent from the rows is not in the network; "
              "--from-run RUN_DIR declares a run's):")
        for name, found in inferred:
            print(f"  {name}: {len(found)} states ({', '.join(map(str, found))})")

    summary = _summary(net, path, target, positive)
    with output_folder(out):
        written = _write_all(net, summary, out / path.stem, f"{path.name}: "
                             f"{net.dag.number_of_edges()} edges, MDL {net.mdl:.1f}", target)
    print(f"{path}: {net.data.n_rows} rows, {len(net.data.names)} columns; "
          f"{net.dag.number_of_edges()} edges; MDL {net.mdl:.3f} (nats, lower is better)")
    for u, v in summary["edges"]:
        print(f"  {u} -> {v}")
    if target is not None:
        print(_best_table(net.best, target, str(positive)))
    for file in written:
        print(f"wrote {file}")
    return written


def _write_all(net: CsvNetwork, summary: dict[str, Any], stem: Path, title: str,
               target: str | None) -> list[Path]:
    """The four files, all or none: each made under a temporary name, then renamed in turn
    (a failure before the renames leaves none of them)."""
    from experiments.report.figures import draw_network

    names = [stem.with_suffix(s) for s in (".bif", ".json", ".summary.json", ".png")]
    with ExitStack() as stack:
        tmps = [stack.enter_context(atomic_path(p)) for p in names]
        tmps[0].write_text(to_bif(net.dag, net.data))
        tmps[1].write_text(to_json(net.dag, net.data))
        tmps[2].write_text(json.dumps(summary, indent=2) + "\n")
        draw_network(net.dag, target, title, tmps[3])
    return names


def _best_table(best: Sequence[BestValue], target: str, positive: str) -> str:
    if not best:
        return f"{target} has no neighbours: no value to raise p({target} = {positive})"
    rows = [(b.node, str(b.value), f"{b.probability:.4f}", str(b.n_samples)) for b in best]
    header = (f"neighbour of {target}", "best value", f"p({target} = {positive} | it)",
              "rows")
    widths = [max(len(r[i]) for r in [header, *rows]) for i in range(4)]
    return "\n".join(("  " + "  ".join(c.ljust(w) for c, w in zip(r, widths, strict=True)))
                     .rstrip() for r in [header, *rows])
