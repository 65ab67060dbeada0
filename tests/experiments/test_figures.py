"""What the figures plot, read back from the matplotlib figures (``save_figure`` is caught):
numeric sweep axes at their values, the sweep's metric, whole-number set ticks, and one
relation per node joined to R whichever way its edge points."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest

from experiments.config import load_config, with_method
from experiments.report import figures
from experiments.report.sweep_tables import METRICS
from experiments.run.runner import TrialRecord
from experiments.store.rundata import BnSummary, RunData


@pytest.fixture
def drawn(monkeypatch: pytest.MonkeyPatch) -> dict[str, Any]:
    """The figures drawn, by file name, instead of written."""
    found: dict[str, Any] = {}

    def keep(fig: Any, path: Path) -> Path:
        found[path.name] = fig
        return path

    monkeypatch.setattr(figures, "save_figure", keep)
    return found


def _run(name: str, method: str, seed: int, outcomes: list[tuple[bool, int]],
         edges: list[tuple[str, str]] | None = None, trials: int = 4) -> RunData:
    config = with_method(load_config(overrides=[f"experiment.trials={trials}"]), method)
    records = [TrialRecord(t, ok, steps, 0.0, 0, 0, 0)
               for t, (ok, steps) in enumerate(outcomes, start=1)]
    bn = None if edges is None else BnSummary(1, edges, [])
    return RunData(name, config, seed, records, bn)


def test_a_numeric_sweep_axis_is_placed_at_the_values_and_plots_the_metric(
        drawn: dict[str, Any]) -> None:
    runs, params = [], {}
    for vr, steps in ((60, 100), (100, 80), (180, 40)):
        for seed in (0, 1):
            name = f"a-ps-s{seed}-{vr}"
            # trials 3-4 are after improve_at = 2: one success of `steps` + seed steps.
            runs.append(_run(name, "ps", seed, [(False, 9), (False, 9),
                                                (True, steps + seed), (False, 9)]))
            params[name] = {"sim.vr": vr}
    figures.sweep_figures(runs, params, ["sim.vr"], Path("f"), *METRICS["steps"])
    ax = drawn["sweep_sim.vr.png"].axes[0]
    (line,) = ax.lines
    assert list(line.get_xdata()) == [60.0, 100.0, 180.0]  # not 0, 1, 2
    assert list(line.get_ydata()) == [100.5, 80.5, 40.5]
    assert ax.get_ylabel() == METRICS["steps"][1]
    figures.sweep_figures(runs, params, ["sim.vr"], Path("f"), *METRICS["success"])
    assert list(drawn["sweep_sim.vr.png"].axes[0].lines[0].get_ydata()) == [0.5] * 3


def test_the_edges_metric_leaves_out_runs_without_the_network(drawn: dict[str, Any]) -> None:
    runs = [_run("a-ps-s0-x", "ps", 0, [(True, 5)] * 4),
            _run("a-ps+bn-s0-x", "ps+bn", 0, [(True, 5)] * 4, [("R", "nothing")])]
    params = {r.name: {"sim.vr": 100} for r in runs}
    figures.sweep_figures(runs, params, ["sim.vr"], Path("f"), *METRICS["edges"])
    (line,) = drawn["sweep_sim.vr.png"].axes[0].lines
    assert "ps+bn" in str(line.get_label()) and list(line.get_ydata()) == [1.0]


def test_success_curves_have_whole_number_set_ticks(drawn: dict[str, Any]) -> None:
    runs = [_run(f"a-ps-s{s}-x", "ps", s, [(t % 3 == 0, 5) for t in range(1, 2001)],
                 trials=2000) for s in (0, 1)]
    figures.success_curves(runs, runs[0].task, Path("fig2.png"))
    ax = drawn["fig2.png"].axes[0]
    ticks = [t for t in ax.get_xticks() if ax.get_xlim()[0] <= t <= ax.get_xlim()[1]]
    assert len(ticks) >= 3 and all(float(t).is_integer() for t in ticks)


def test_edges_at_r_count_each_relation_once_whichever_way_it_points(
        drawn: dict[str, Any]) -> None:
    runs = [_run("b-ps+bn-s0-x", "ps+bn", 0, [(True, 5)] * 4,
                 [("R", "nothing"), ("wall_far_N", "R"), ("nothing", "wall_far_N")]),
            _run("b-ps+bn-s1-x", "ps+bn", 1, [(True, 5)] * 4, [("nothing", "R")])]
    assert figures.relations_at_r(runs[0].edges) == {"nothing", "wall_far_N"}
    figures.edges_at_r_figure(runs, Path("edges.png"))
    ax = drawn["edges.png"].axes[0]
    bars = {tick.get_text(): patch.get_width()
            for tick, patch in zip(ax.get_yticklabels(), ax.patches, strict=True)}
    assert bars == {"R–nothing": 2, "R–wall_far_N": 1}
    assert all(float(t).is_integer() for t in ax.get_xticks())
