"""What the Gymnasium and the PettingZoo environment share: their configuration (the CLI's keys
and files), observations from input masks, reward values, the EA's random stream from the
environment's generator, info dicts and ``rgb_array`` frames drawn by ``renderers``. Imports
neither Gymnasium nor PettingZoo."""

from __future__ import annotations

import os
import random
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from experiments.config import Config, load_config, with_task
from experiments.config.scenarios import load_scenario
from renderers import FrameDrawer, VideoOptions
from renderers.window import Window
from sim import N_STATES, Event, Trajectory, TrialStepper, WorldParams
from sim.sensing import state_names as layout_state_names
from sim.starts import draw_starts
from sim.world import Starts

__all__ = [
    "EVENT_NAMES",
    "STATE_FIELDS",
    "EnvConfig",
    "InputObservations",
    "LiveFrames",
    "check_actions_started",
    "check_options",
    "check_reset_options",
    "ea_stream",
    "episode_starts",
    "resolve_config",
    "reward_table",
    "state_bounds",
    "state_names",
    "state_vector",
    "step_info",
]

#: What ``config=`` takes: a Config, a TOML file's path, a mapping (TOML's sections, e.g.
#: ``{"sim": {"vr": 100}}``, and/or dotted keys, e.g. ``{"sim.vr": 100}``), or None (defaults).
EnvConfig = Config | Mapping[str, Any] | str | os.PathLike[str] | None

#: The reward events by the names ``info["events"]`` uses, in ``sim.Event`` order.
EVENT_NAMES: tuple[str, ...] = tuple(e.name.lower() for e in Event)


def check_options(render_mode: str | None, max_steps: int | None,
                  render_modes: Sequence[str], name: str = "max_steps") -> None:
    """The options both environments take: a render mode of ``render_modes`` (or None) and a
    step limit (None or an integer >= 1, called ``name``); ValueError naming the option."""
    if render_mode is not None and render_mode not in render_modes:
        allowed = ", ".join(repr(m) for m in render_modes)
        raise ValueError(f"render_mode = {render_mode!r}: must be None or one of {allowed}")
    if max_steps is not None and (isinstance(max_steps, bool) or not isinstance(max_steps, int)
                                  or max_steps < 1):
        raise ValueError(f"{name} = {max_steps!r}: must be None or an integer >= 1")


def check_reset_options(options: object, keys_allowed: bool = False) -> None:
    """``reset``'s ``options``: None or a mapping, and without ``keys_allowed`` an empty one
    (the environments take no options; a key would be silently ignored otherwise).
    ValueError naming what was passed.

    >>> check_reset_options({})
    >>> check_reset_options({"start": 1})
    Traceback (most recent call last):
    ...
    ValueError: reset(options={'start': 1}): takes no reset options (unknown key 'start')
    """
    if options is None:
        return
    if not isinstance(options, Mapping):
        raise ValueError(f"reset(options={options!r}): must be None or a dict")
    if options and not keys_allowed:
        keys = ", ".join(repr(k) for k in options)
        raise ValueError(f"reset(options={dict(options)!r}): takes no reset options "
                         f"(unknown key {keys})")


def check_actions_started(started: bool) -> None:
    """``step`` before the first ``reset``: RuntimeError saying to call ``reset()`` first."""
    if not started:
        raise RuntimeError("step() before reset(): call reset() first")


def resolve_config(config: EnvConfig, task: str | None = None,
                   scenario: str | None = None) -> Config:
    """The validated Config of an environment: the named ``scenario``'s keys (docs/worlds.md)
    under ``config`` as the CLI reads it, then ``task`` (``a``, ``b``, ``c``) over
    ``experiment.task`` when given.

    >>> resolve_config({"sim.vr": 100.0}, task="b").experiment.task.escape
    'flee'
    >>> resolve_config({"sim": {"vr": 100.0}}).sim.vr
    100.0
    >>> resolve_config(None, scenario="short-sight").sim.vr
    70.0
    """
    below = {} if scenario is None else load_scenario(scenario)
    if isinstance(config, Config):
        if scenario is not None:
            raise ValueError(f"scenario = {scenario!r} with a Config: a Config is already "
                             "resolved; give the scenario when building it, or a mapping")
        resolved = config
    elif config is None:
        resolved = load_config(base=below)
    elif isinstance(config, str | os.PathLike):
        resolved = load_config(Path(config), base=below)
    elif isinstance(config, Mapping):
        dotted = {k: (f"config[{k!r}]", v) for k, v in config.items() if "." in str(k)}
        sections = {k: v for k, v in config.items() if "." not in str(k)}
        for name, table in below.items():  # the mapping's keys win over the scenario's
            given = sections.get(name, {})
            sections[name] = {**table, **given} if isinstance(given, Mapping) else given
        resolved = load_config(base=sections, options=dotted)
    else:
        raise TypeError(f"config = {config!r}: must be a TOML file's path, a mapping of "
                        "config keys, a Config or None")
    return resolved if task is None else with_task(resolved, task)


def state_names(params: WorldParams) -> tuple[str, ...]:
    """The names of the 25 inputs (observation element i is input i) in the configured
    layout, ``sim.sensor_layout``."""
    return layout_state_names(params)


def reward_table(config: Config) -> tuple[float, ...]:
    """Each event's reward (indexed by ``sim.Event``): ``learning.positive_reward`` for
    capture and detect, ``learning.negative_reward`` for wall touch and lose sight. Events
    switched off by ``sim.reward_*`` never happen, so they earn nothing."""
    learning = config.learning
    return tuple(learning.positive_reward if e.positive else learning.negative_reward
                 for e in Event)


def ea_stream(np_random: np.random.Generator) -> random.Random:
    """The EA's random stream for one episode, drawn from the environment's generator (so
    ``reset(seed=s)`` fixes it). Tests rebuild it this way to replay an episode with
    ``run_trial``."""
    return random.Random(int(np_random.integers(0, 2**63)))


def episode_starts(params: WorldParams, np_random: np.random.Generator) -> Starts | None:
    """Random starts (``sim.starts = "random"``) for one episode, drawn from the environment's
    generator after the EA's stream (so ``reset(seed=s)`` fixes them, and fixed-start worlds
    draw as before); None: the fixed starts."""
    return draw_starts(params, np_random) if params.starts == "random" else None


#: What ``state()`` holds, element by element (docs/env.md).
STATE_FIELDS: tuple[str, ...] = (
    "ca_x", "ca_y", "ca_vx", "ca_vy", "ea_x", "ea_y", "ea_vx", "ea_vy", "energy", "steps")


def _ea_velocities(trial: TrialStepper) -> tuple[tuple[float, float], ...] | None:
    """The EA's velocity per action as the kernel moves it (None: it never moves)."""
    escape = trial.escape
    if escape is None:
        return trial.rules.ca_velocity
    return escape.velocity_table if escape.uses_inputs else None


def state_vector(trial: TrialStepper) -> np.ndarray:
    """The world's state (``STATE_FIELDS``): both bodies' centres and velocities (the
    velocity of the action each played in the last world step, what its body moves at),
    the CA's energy and the world steps so far, as ``float64``."""
    ca_vx, ca_vy = trial.rules.ca_velocity[trial.ca_action]
    table = _ea_velocities(trial)
    ea_vx, ea_vy = (0.0, 0.0) if table is None else table[trial.ea_action]
    return np.array([trial.cx, trial.cy, ca_vx, ca_vy, trial.ex, trial.ey, ea_vx, ea_vy,
                     trial.energy, float(trial.steps)], dtype=np.float64)


def state_bounds(trial: TrialStepper) -> tuple[np.ndarray, np.ndarray]:
    """The bounds of ``state_vector`` (low, high): positions within the arena, velocities
    within the fastest action's, energy from 0 to ``sim.e_ca0``, steps up to the most the
    energy pays for (every step costs at least the cheapest action)."""
    params = trial.params
    size = params.arena_size
    ca_speed = max(abs(v) for pair in trial.rules.ca_velocity for v in pair)
    table = _ea_velocities(trial)
    ea_speed = 0.0 if table is None else max(abs(v) for pair in table for v in pair)
    ea_speed = max(ea_speed, 1e-9)  # a static EA: a box that is not flat
    most_steps = float(np.ceil(params.e_ca0 / min(params.e_run, params.e_walk, params.e_tired)))
    low = np.array([0, 0, -ca_speed, -ca_speed, 0, 0, -ea_speed, -ea_speed, 0, 0],
                   dtype=np.float64)
    high = np.array([size, size, ca_speed, ca_speed, size, size, ea_speed, ea_speed,
                     params.e_ca0, most_steps], dtype=np.float64)
    return low, high


class InputObservations:
    """Input masks as ``MultiBinary(25)`` arrays (``int8``, element i = input i): each mask
    converted once, then copied (an environment returns new data every call)."""

    def __init__(self) -> None:
        self._arrays: dict[int, np.ndarray] = {}

    def __call__(self, mask: int) -> np.ndarray:
        array = self._arrays.get(mask)
        if array is None:
            array = np.array([(mask >> i) & 1 for i in range(N_STATES)], dtype=np.int8)
            self._arrays[mask] = array
        return array.copy()


def step_info(trial: TrialStepper, events: tuple[Event, ...], touches: int,
              world_steps: int) -> dict[str, Any]:
    """The info dict of a reset (``world_steps`` 0) or a step: the step's reward events by
    name, its new wall contacts, the world steps it took, and the trial's state after it."""
    return {
        "events": tuple([EVENT_NAMES[e] for e in events]) if events else (),
        "wall_touches": touches,
        "world_steps": world_steps,
        "steps": trial.steps,
        "energy": trial.energy,
        "ca_position": (trial.cx, trial.cy),
        "ea_position": (trial.ex, trial.ey),
        "ca_action": trial.ca_action,
        "ea_action": trial.ea_action,
        "visible": trial.visible,
        "ca_must_select": trial.ca_must_select,
        "ea_must_select": trial.ea_must_select,
    }


class LiveFrames:
    """An environment's rendering: the episode so far as a ``sim.Trajectory``, its latest
    state as an ``rgb_array`` frame drawn by ``renderers.FrameDrawer`` (arena, bodies, sensor
    circle, trails, markers and the text strip of the project's videos) and, with
    ``render_mode="human"``, the window that shows each new frame (``window_fps`` given)."""

    def __init__(self, params: WorldParams, options: VideoOptions | None = None,
                 window_fps: int | None = None) -> None:
        self.params = params
        self.options = options if options is not None else VideoOptions()
        self.trajectory = Trajectory()
        self._drawer: FrameDrawer | None = None
        self.window = None if window_fps is None else Window("pursuit-bn", window_fps)

    def show(self) -> None:
        """Draw the latest state into the window, if there is one."""
        if self.window is not None:
            self.window.show(self.frame())

    def render(self) -> np.ndarray | None:
        """An env's ``render()``: the latest frame, or None when it is shown in the window."""
        if self.window is not None:
            self.show()
            return None
        return self.frame()

    def close(self) -> None:
        """Close the window, if one is open."""
        if self.window is not None:
            self.window.close()

    def start(self, trial: TrialStepper) -> None:
        """A new episode: the start state."""
        self.trajectory = Trajectory()
        self.trajectory.add_state(trial.cx, trial.cy, trial.ex, trial.ey, trial.energy)
        self._drawer = None

    def add(self, trial: TrialStepper, events: tuple[Event, ...], touches: int) -> None:
        """The step ``trial`` just played, with its reward events and new wall contacts."""
        traj = self.trajectory
        traj.add_state(trial.cx, trial.cy, trial.ex, trial.ey, trial.energy)
        traj.ca_action.append(trial.ca_action)
        traj.ea_action.append(trial.ea_action)
        traj.events.append(events)
        traj.wall_touches.append(touches)
        traj.captured = trial.captured

    def __getstate__(self) -> dict[str, Any]:
        # A copy redraws from the trajectory (a drawer holds pygame surfaces).
        return {**vars(self), "_drawer": None}

    def frame(self) -> np.ndarray:
        """The latest state, H x W x 3 ``uint8`` (``renderers.frame_size`` gives H and W)."""
        if self._drawer is None:
            self._drawer = FrameDrawer(self.trajectory, self.params, None, self.options)
        steps = self._drawer.extend()
        self._drawer.draw(steps)
        result: np.ndarray = self._drawer.rgb_array()
        return result
