"""The figures of ``pursuit-bn tune``: Optuna's matplotlib visualisations of the study, the
optimisation history, the parameter importances (PED-ANOVA, which needs no scikit-learn) and
a slice and a contour plot of the two most important keys, written atomically."""

from __future__ import annotations

import math
import warnings
from pathlib import Path
from typing import Any

from experiments.report.figures import save_figure
from experiments.tune.objectives import WORST_STEPS

__all__ = ["TUNE_FIGURES", "tune_figures"]

TUNE_FIGURES = "figures"


def _shown(value: float) -> bool:
    """False for a value that stands for "never succeeded" (it would flatten the axes)."""
    return math.isfinite(value) and abs(value) < WORST_STEPS


def _target(trial: Any) -> float:
    """A trial's value, with a point that never succeeded left out."""
    value = float(trial.value)
    return value if _shown(value) else math.nan


def _save(ax: Any, path: Path, size: tuple[float, float]) -> Path:
    import matplotlib.pyplot as plt

    first = ax.flat[0] if hasattr(ax, "flat") else ax
    fig = first.figure
    fig.set_size_inches(*size)
    fig.tight_layout()
    try:
        return save_figure(fig, path)
    finally:
        plt.close(fig)


def tune_figures(study: Any, keys: list[str], folder: Path, name: str = "objective",
                 ) -> list[Path]:
    """Write history.png, importances.png, slice.png and (two keys or more) contour.png
    into ``folder``; a figure the study cannot give yet (too few complete points) is left
    out. Returns the paths written."""
    import matplotlib.pyplot as plt
    import optuna
    from optuna.importance import PedAnovaImportanceEvaluator, get_param_importances
    from optuna.visualization import matplotlib as ovm

    plt.switch_backend("agg")  # off-screen, whatever backend the user's setup names
    complete = study.get_trials(deepcopy=False, states=(optuna.trial.TrialState.COMPLETE,))
    if not complete:
        return []
    written = []
    # The best-so-far line is drawn only without a target: give one only when needed.
    target = None if all(_shown(t.value) for t in complete) else _target
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # Optuna's "experimental" warnings
        written.append(_save(ovm.plot_optimization_history(study, target=target,
                                                           target_name=name),
                             folder / "history.png", (6.4, 4.0)))
        top = list(keys)
        if len(keys) > 1 and len(complete) >= 2:
            try:
                importances = get_param_importances(
                    study, evaluator=PedAnovaImportanceEvaluator(), target=_signed(study))
                top = list(importances)
                written.append(_save(ovm.plot_param_importances(
                    study, evaluator=PedAnovaImportanceEvaluator(), target=_signed(study),
                    target_name="importance"), folder / "importances.png", (6.4, 4.0)))
            except (ValueError, RuntimeError, ZeroDivisionError):
                pass  # too few distinct points for PED-ANOVA
        top = top[:2]
        written.append(_save(ovm.plot_slice(study, params=top, target=target,
                                            target_name=name),
                             folder / "slice.png", (4.0 * len(top), 4.0)))
        if len(top) == 2 and len(complete) >= 2:
            written.append(_save(ovm.plot_contour(study, params=top, target=target,
                                                  target_name=name),
                                 folder / "contour.png", (6.4, 5.0)))
    return written


def _signed(study: Any) -> Any:
    """PED-ANOVA takes lower as better: the value, negated when the study maximises."""
    sign = -1.0 if study.direction.name == "MAXIMIZE" else 1.0

    def target(trial: Any) -> float:
        value = float(trial.value)
        return sign * value if _shown(value) else sign * WORST_STEPS

    return target
