"""Benchmark of the `bayes` structure search and queries on data shaped like the agent's samples.

Synthetic table: ``--nodes`` state nodes with 18 declared values (17 actions "a0".."a16" and
"none", about 40% "none") and the reward node R in {"positive", "negative"}; ``--planted`` of
the state nodes have an action distribution that depends on R. Prints the median time of
``learn_structure``, the edges at R, the time of ``best_values`` over R's neighbours (all
p(R | X = x) queries), and whether the planted neighbours were found.

Run: ``python benchmarks/bn_speed.py`` (``--help`` for the options).
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from collections.abc import Sequence
from pathlib import Path

import numpy as np

# Run as a script, Python puts benchmarks/ first on the path; put the checkout's root before
# any installed copy so the benchmark measures the code beside it.
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from bayes import DiscreteData, best_values, learn_structure

ACTIONS = tuple(f"a{k}" for k in range(17))
STATES = (*ACTIONS, "none")


def synthetic_data(
    n_rows: int, n_nodes: int, n_planted: int, none_rate: float, seed: int
) -> DiscreteData:
    """Return the benchmark table; nodes X0..X{n_planted-1} depend on R."""
    rng = np.random.default_rng(seed)
    reward = np.where(rng.random(n_rows) < 0.4, "positive", "negative")
    positive = reward == "positive"
    columns: dict[str, Sequence[str]] = {}
    for i in range(n_nodes):
        base = rng.dirichlet(np.ones(len(ACTIONS)))
        actions = rng.choice(len(ACTIONS), size=n_rows, p=base)
        if i < n_planted:
            # After a positive reward this node mostly shows one action: a strong R dependency.
            favourite = int(rng.integers(len(ACTIONS)))
            boosted = positive & (rng.random(n_rows) < 0.6)
            actions = np.where(boosted, favourite, actions)
        values = np.array(ACTIONS, dtype=object)[actions]
        values[rng.random(n_rows) < none_rate] = "none"
        columns[f"X{i}"] = values.tolist()
    columns["R"] = reward.tolist()
    states = {name: STATES for name in columns if name != "R"}
    states["R"] = ("negative", "positive")
    return DiscreteData.from_columns(columns, states=states)


def main(argv: Sequence[str] | None = None) -> None:
    """Parse the options, run the benchmark and print the figures."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rows", type=int, default=3000, help="number of rows (default 3000)")
    parser.add_argument("--nodes", type=int, default=25, help="state nodes (default 25)")
    parser.add_argument("--planted", type=int, default=4, help="nodes depending on R (default 4)")
    parser.add_argument("--none-rate", type=float, default=0.4, help="share of 'none' (0.4)")
    parser.add_argument("--repeats", type=int, default=5, help="timing repeats (default 5)")
    parser.add_argument("--seed", type=int, default=0, help="data and search seed (default 0)")
    args = parser.parse_args(argv)
    if args.repeats < 1 or args.rows < 1 or not 0 <= args.planted <= args.nodes:
        parser.error("need --repeats >= 1, --rows >= 1 and 0 <= --planted <= --nodes")

    t0 = time.perf_counter()
    data = synthetic_data(args.rows, args.nodes, args.planted, args.none_rate, args.seed)
    t_data = time.perf_counter() - t0
    print(f"data: {data.n_rows} rows x {len(data.names)} nodes, coded in {t_data:.3f} s")

    search_times: list[float] = []
    query_times: list[float] = []
    for _ in range(args.repeats):
        t0 = time.perf_counter()
        dag = learn_structure(data, seed=args.seed)
        search_times.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        found = best_values(dag, data, "R", "positive", exclude=("none",))
        query_times.append(time.perf_counter() - t0)

    def column_order(node: str) -> int:
        return data.index(node)

    neighbours = sorted(set(dag.predecessors("R")) | set(dag.successors("R")), key=column_order)
    at_r = [(u, "R") if dag.has_edge(u, "R") else ("R", u) for u in neighbours]
    # The p(R | X = x) values best_values compares: the observed, non-"none" values of each X.
    n_values = sum(len(set(data.column(x).tolist()) - {data.code(x, "none")}) for x in neighbours)
    print(
        f"learn_structure: median {statistics.median(search_times):.4f} s "
        f"(min {min(search_times):.4f}, max {max(search_times):.4f}) over {args.repeats} runs; "
        f"{dag.number_of_edges()} edges"
    )
    print(f"edges at R ({len(at_r)}): {at_r}")
    print(
        f"best_values over R's {len(neighbours)} neighbours ({n_values} values of X): median "
        f"{statistics.median(query_times) * 1000:.2f} ms over {args.repeats} runs"
    )
    for b in found:
        print(
            f"  {b.node}: p(R=positive | {b.node}={b.value!r}) = {b.probability:.3f} "
            f"from {b.n_samples} rows"
        )
    planted = [f"X{i}" for i in range(args.planted)]
    missed = [x for x in planted if x not in neighbours]
    extra = [x for x in neighbours if x not in planted]
    print(
        f"planted neighbours found: {len(planted) - len(missed)} of {len(planted)}"
        f" (missed {missed}, extra {extra}); all found: {not missed}"
    )


if __name__ == "__main__":
    main()
