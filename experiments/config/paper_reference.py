"""What the paper reports, for tables and objectives to set our numbers beside: Tables 2
and 3 (mean time steps of the successful trials, per half) and Table 4 (edges at R)."""

from __future__ import annotations

from experiments.config.methods import PS, PS_BN, MethodSpec, Task

__all__ = ["PAPER_EDGES_AT_R", "PAPER_STEPS", "paper_steps"]

#: Tables 2 and 3: task -> method -> (sets 1-10, sets 11-20) mean steps of successful trials.
PAPER_STEPS: dict[Task, dict[MethodSpec, tuple[float, float]]] = {
    Task.A: {PS: (492.93, 475.95), PS_BN: (494.05, 473.20)},
    Task.B: {PS: (235.44, 315.07), PS_BN: (236.75, 280.38)},
    Task.C: {PS: (281.93, 272.60), PS_BN: (285.81, 271.90)},
}
#: Table 4: edges at R (of 26 nodes); task (b) is not given (Fig. 4 shows it "represented").
PAPER_EDGES_AT_R: dict[Task, int] = {Task.A: 8, Task.C: 1}


def paper_steps(task: Task, method: MethodSpec, half: int) -> float | None:
    """The paper's mean steps for a task, method and half (0 or 1); None for a method the
    paper did not run.

    >>> paper_steps(Task.B, PS_BN, 1)
    280.38
    """
    return PAPER_STEPS[task].get(method, (None, None))[half]
