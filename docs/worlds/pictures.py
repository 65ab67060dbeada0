"""The scenarios' layout pictures in docs/worlds/ (``<name>.png``): the first frame of a trial
in each scenario, drawn by the project's renderer (renderers.FrameDrawer: the arena, the
obstacles, both bodies at their starts and the CA's sensor circle of radius Vr; for
random-starts, trial 1's starts of seed 0).

    python docs/worlds/pictures.py
"""

from __future__ import annotations

import random
from pathlib import Path

from experiments.config import load_config
from experiments.config.scenarios import load_scenario, scenario_names
from renderers import FrameDrawer, VideoOptions
from renderers._pygame import load_pygame
from sim import make_escape_strategy, run_trial
from sim.starts import trial_starts

HERE = Path(__file__).resolve().parent


class _Stay:
    """A CA that stays: the frame shows the world, not a policy."""

    def select(self, inputs: object) -> int:
        return 0

    def reward(self, events: object) -> None:
        pass


def picture(name: str, path: Path, scale: float = 0.6) -> Path:
    """Draw the first frame of a trial in scenario ``name`` to ``path`` (PNG)."""
    params = load_config(base=load_scenario(name), overrides=["sim.e_ca0=2"]).sim
    starts = trial_starts(params, 0, 1) if params.starts == "random" else None
    result = run_trial(params, _Stay(), make_escape_strategy("static", params),
                       random.Random(0), record=True, starts=starts)
    drawer = FrameDrawer(result.trajectory, params, None,
                         VideoOptions(scale=scale, overlay=False, trail=0))
    load_pygame().image.save(drawer.draw(0), str(path))
    return path


def main() -> None:
    for name in scenario_names():
        print(picture(name, HERE / f"{name}.png"))


if __name__ == "__main__":
    main()
