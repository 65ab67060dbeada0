"""The pursuit world as a Gymnasium environment for the CA (``PursuitEnv``); importing this
module registers it as ``pursuit-bn/Pursuit-v0``, so that
``gymnasium.make("experiments.envs:pursuit-bn/Pursuit-v0", task="b")`` works (docs/env.md).
The two-agent PettingZoo environment is ``experiments.envs.parallel.PursuitParallelEnv``.

Needs the ``gym`` extra (``pip install -e '.[gym]'``); nothing else in the project imports
this module."""

from __future__ import annotations

import operator
from typing import Any

import gymnasium
import numpy as np
from gymnasium import spaces

from experiments.envs.common import (
    EnvConfig,
    InputObservations,
    LiveFrames,
    check_actions_started,
    check_options,
    check_reset_options,
    ea_stream,
    episode_starts,
    resolve_config,
    reward_table,
    state_names,
    step_info,
)
from renderers import VideoOptions
from sim import N_ACTIONS, N_STATES, Event, TrialStepper, make_escape_strategy
from sim.kernel import NO_LIMIT

__all__ = ["ENV_ID", "PursuitEnv"]

#: The id ``import experiments.envs`` registers.
ENV_ID = "pursuit-bn/Pursuit-v0"

Observation = np.ndarray | dict[str, np.ndarray]


class PursuitEnv(gymnasium.Env[Observation, np.int64]):
    """The CA's side of one trial per episode, the EA played by its task's strategy.

    Parameters
    ----------
    config : Config, str, os.PathLike, mapping or None
        The CLI's configuration: a TOML file's path, a mapping of its sections
        (``{"sim": {"vr": 100}}``) and/or dotted keys (``{"sim.e_run": 2}``), a Config, or
        None for the defaults. The world is ``sim.*``; rewards are ``learning.positive_reward``
        and ``learning.negative_reward`` (``learning.reward_decay`` is a learner's business and
        is not applied); the EA is ``experiment.task``'s.
    task : str or None
        ``"a"`` (static EA), ``"b"`` (fleeing) or ``"c"`` (random), over the config's.
    scenario : str or None
        A named world (``experiments.config.scenarios``, docs/worlds.md: ``"rooms"``,
        ``"short-sight"``, ...), its keys under ``config``'s.
    render_mode : None, "rgb_array" or "human"
        ``"rgb_array"``: ``render()`` returns the latest state as an H x W x 3 ``uint8`` array
        drawn by ``renderers`` (500 x 560 by default: the arena and a text strip).
        ``"human"``: the same frames in a pygame window, drawn at every ``reset`` and
        ``step`` (at most ``render_fps`` a second; ``render()`` returns None); without a
        display the constructor raises ``renderers.window.NoDisplayError``.
    observe_energy : bool
        False (default): the observation is the 25 inputs, ``MultiBinary(25)``. True: a
        ``Dict`` with ``"inputs"`` (the same) and ``"energy"`` (``Box(0, sim.e_ca0, (1,))``,
        the CA's energy left).
    hold_actions : bool
        False (default): every ``step`` is one world step. True: the paper's rule, ``step``
        repeats the action until the CA's inputs change, its hold limit passes
        (``sim.hold_limit``) or the episode ends; ``info["world_steps"]`` says how many
        world steps it took and the reward is their sum.
    max_steps : int or None
        Truncate the episode after this many world steps (None: the energy ends it).
    render_options : renderers.VideoOptions or None
        Scale, trail length and text strip of the frames.

    Notes
    -----
    ``step`` returns the sum of the step's reward events; ``terminated`` when the CA captures
    the EA, ``truncated`` when its energy is exhausted or ``max_steps`` is reached. ``info``
    (also from ``reset``): ``events`` (names, e.g. ``("detect",)``), ``wall_touches`` (new
    CA-wall contacts, rewarded or not), ``world_steps``, ``steps`` (world steps so far),
    ``energy``, ``ca_position``, ``ea_position``, ``ca_action``/``ea_action`` (played),
    ``visible`` (the EA within Vr), ``ca_must_select``/``ea_must_select`` (the paper's rule
    asks for a selection at the next step), and on an episode's last step only
    ``is_success`` (the CA captured the EA; Stable-Baselines3's ``rollout/success_rate``).
    ``reset(seed=s)`` fixes the whole episode,
    the EA's random choices included (drawn from ``self.np_random``).

    Examples
    --------
    >>> env = PursuitEnv(task="a")
    >>> obs, info = env.reset(seed=0)
    >>> env.state_names[int(obs.argmax())], info["energy"]
    ('nothing', 2000.0)
    >>> obs, reward, terminated, truncated, info = env.step(3)  # walk east
    >>> reward, terminated, truncated, info["steps"], info["ca_position"]
    (0.0, False, False, 1, (151.0, 250.0))
    """

    # Gymnasium declares metadata an instance variable: mypy refuses a ClassVar here.
    metadata = {"render_modes": ["rgb_array", "human"], "render_fps": 30}  # noqa: RUF012

    def __init__(
        self,
        config: EnvConfig = None,
        *,
        task: str | None = None,
        scenario: str | None = None,
        render_mode: str | None = None,
        observe_energy: bool = False,
        hold_actions: bool = False,
        max_steps: int | None = None,
        render_options: VideoOptions | None = None,
    ) -> None:
        check_options(render_mode, max_steps, self.metadata["render_modes"])
        self.config = resolve_config(config, task, scenario)
        self.params = params = self.config.sim
        self.task = self.config.experiment.task
        self.render_mode = render_mode
        self.observe_energy = bool(observe_energy)
        self.hold_actions = bool(hold_actions)
        self.max_steps = max_steps
        #: The names of the 25 inputs: observation element i is input i.
        self.state_names = state_names(params)
        self._rewards = reward_table(self.config)
        self._inputs = InputObservations()
        # Held actions play in segments between the CA's selections (sim.kernel), except
        # when every world step is drawn.
        self._trial = TrialStepper(params, make_escape_strategy(self.task.escape, params),
                                   segments=self.hold_actions and render_mode is None)
        self._frames = (LiveFrames(params, render_options, self.metadata["render_fps"]
                                   if render_mode == "human" else None)
                        if render_mode is not None else None)
        self._started = False
        self.action_space = spaces.Discrete(N_ACTIONS)
        inputs = spaces.MultiBinary(N_STATES)
        self.observation_space: spaces.Space[Any] = (
            spaces.Dict({"inputs": inputs, "energy": spaces.Box(
                0.0, params.e_ca0, shape=(1,), dtype=np.float32)})
            if self.observe_energy else inputs)

    def _observation(self) -> Observation:
        inputs = self._inputs(self._trial.ca_inputs)
        if not self.observe_energy:
            return inputs
        return {"inputs": inputs, "energy": np.array([self._trial.energy], dtype=np.float32)}

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[Observation, dict[str, Any]]:
        """Start a new trial; ``seed`` reseeds ``self.np_random`` (and so the EA); no
        options are taken (None or ``{}``; a key is refused)."""
        check_reset_options(options)
        super().reset(seed=seed)
        self._trial.reset(ea_rng=ea_stream(self.np_random), starts=episode_starts(
            self._trial.params, self.np_random))
        self._started = True
        if self._frames is not None:
            self._frames.start(self._trial)
            self._frames.show()
        return self._observation(), step_info(self._trial, (), 0, 0)

    def step(
        self, action: int | np.integer[Any]
    ) -> tuple[Observation, float, bool, bool, dict[str, Any]]:
        """Play ``action`` (0..16, ``sim.ACTION_NAMES``) for one world step, or with
        ``hold_actions`` until the paper's rule asks for a new selection."""
        if not self._started:  # (a call saved per step: this runs at every world step)
            check_actions_started(False)
        trial, rewards, frames = self._trial, self._rewards, self._frames
        action = operator.index(action)
        steps, touches = trial.steps, trial.wall_touches
        limit = self.max_steps
        if not self.hold_actions:
            events = trial.advance(action, None, steps + 1)
            if frames is not None:
                frames.add(trial, events, trial.wall_touches - touches)
        elif frames is None:
            events = trial.advance(action, None, NO_LIMIT if limit is None else limit)
        else:  # every world step drawn
            held: list[Event] = []
            while True:
                before = trial.wall_touches
                more = trial.advance(action, None, trial.steps + 1)
                held.extend(more)
                frames.add(trial, more, trial.wall_touches - before)
                if trial.done or trial.ca_must_select or (limit is not None
                                                          and trial.steps >= limit):
                    break
            events = tuple(held)
        reward = 0.0
        for event in events:
            reward += rewards[event]
        captured = trial.captured
        truncated = not captured and (trial.done or (limit is not None and trial.steps >= limit))
        info = step_info(trial, events, trial.wall_touches - touches, trial.steps - steps)
        if captured or truncated:
            info["is_success"] = captured
        if frames is not None:
            frames.show()
        return self._observation(), reward, captured, truncated, info

    def render(self) -> np.ndarray | None:
        """The latest state as an H x W x 3 ``uint8`` array (``render_mode="rgb_array"``);
        None with ``"human"`` (the window is drawn at every step) or without a render
        mode."""
        if self._frames is None:
            gymnasium.logger.warn("render() called without a render mode: create the "
                                  "environment with render_mode='rgb_array'")
            return None
        return self._frames.render()

    def close(self) -> None:
        """Close the window of ``render_mode="human"`` (if one is open)."""
        if self._frames is not None:
            self._frames.close()


if ENV_ID not in gymnasium.registry:
    gymnasium.register(id=ENV_ID, entry_point="experiments.envs:PursuitEnv")
