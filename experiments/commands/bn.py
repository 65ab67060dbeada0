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
from experiments.atomic import atomic_path
from experiments.workspace import output_folder

__all__ = ["CsvNetwork", "bn_command", "learn_csv"]


@dataclass(frozen=True)
class CsvNetwork:
    """A CSV's table, its learned network, the MDL score, and the best values (with a
    target)."""

    data: DiscreteData
    dag: Any
    mdl: float
    best: list[BestValue]


def learn_csv(path: Path, search: SearchParams, *, target: str | None = None,
              positive: str | None = None, missing: Missing = "error",
              max_states: int | None = 100) -> CsvNetwork:
    """Read ``path`` (``DiscreteData.from_csv``), learn its network, and with ``target``
    the value of each neighbour that most raises p(target = positive). ValueError with one
    line for a bad CSV, an unknown target or a value the target never takes."""
    if (target is None) != (positive is None):
        raise ValueError("--target and --positive go together")
    data = DiscreteData.from_csv(path, missing=missing, max_states=max_states)
    if target is not None:
        if target not in data.names:
            raise ValueError(f"--target {target!r}: {path} has no such column (columns: "
                             f"{', '.join(data.names)})")
        states = data.states[data.names.index(target)]
        if positive not in states:
            raise ValueError(f"--positive {positive!r}: column {target!r} takes "
                             f"{', '.join(map(str, states))}")
    dag = learn_structure(data, max_parents=search.max_parents or None,
                          tabu_length=search.tabu_length, max_iter=search.max_iter,
                          seed=0)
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


def bn_command(path: Path, out: Path, search: SearchParams | None = None, *,
               target: str | None = None, positive: str | None = None,
               missing: Missing = "error", max_states: int | None = 100) -> list[Path]:
    """Learn the network of the CSV at ``path``; write ``<stem>.bif``, ``.json``, ``.png``
    and ``<stem>.summary.json`` into ``out``; print the score, edges and best values."""
    net = learn_csv(path, search or SearchParams(), target=target, positive=positive,
                    missing=missing, max_states=max_states)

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
    from experiments.figures import draw_network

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
