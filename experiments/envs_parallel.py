"""The pursuit world as a PettingZoo ``ParallelEnv`` (``PursuitParallelEnv``): the CA, and the EA
either as a second learning agent or played by a fixed strategy (docs/env.md). Needs the
``gym`` extra."""

from __future__ import annotations

import operator
from typing import Any, ClassVar

import numpy as np
from gymnasium import logger, spaces
from gymnasium.utils import seeding
from pettingzoo import ParallelEnv

from experiments.envs_common import (
    EnvConfig,
    InputObservations,
    LiveFrames,
    check_options,
    ea_stream,
    resolve_config,
    reward_table,
    state_names,
    step_info,
)
from renderers import VideoOptions
from sim import ESCAPE_STRATEGIES, N_ACTIONS, N_STATES, Event, TrialStepper, make_escape_strategy

__all__ = ["EA_CHOICES", "PursuitParallelEnv", "parallel_env"]

#: What ``ea=`` takes: a fixed strategy (``sim.ESCAPE_STRATEGIES``) or ``"agent"``.
EA_CHOICES: tuple[str, ...] = (*ESCAPE_STRATEGIES, "agent")


class PursuitParallelEnv(ParallelEnv[str, np.ndarray, int]):
    """One trial per episode, both agents acting at once.

    Parameters
    ----------
    config, task, render_mode, max_steps, render_options
        As ``experiments.envs.PursuitEnv``'s.
    ea : str or None
        ``"agent"``: the EA is a second agent, ``"ea"``, that acts by ``step``'s actions (at
        the world's walk and run speeds). ``"static"``, ``"flee"`` or ``"random"``: the EA is
        that strategy and the env has one agent, ``"ca"``. None: the task's strategy.

    Notes
    -----
    Each agent observes its own 25 inputs (``MultiBinary(25)``; element i is input i,
    ``state_names``) and has the 17 actions (``Discrete(17)``). The CA's reward is the sum of
    its reward events, as in ``PursuitEnv``; the EA's is the negation of the CA's capture,
    detect and lose-sight rewards (wall touches are the CA's own; the EA has no energy). Both
    are terminated on capture and truncated when the CA's energy is exhausted (or at
    ``max_steps`` world steps); then ``agents`` is empty. Each agent's info is
    ``PursuitEnv``'s info. ``reset(seed=s)`` fixes the episode, a strategy's random choices
    included.

    Examples
    --------
    >>> env = PursuitParallelEnv(task="b", ea="agent")
    >>> observations, infos = env.reset(seed=0)
    >>> env.agents, env.observation_space("ea"), env.action_space("ea")
    (['ca', 'ea'], MultiBinary(25), Discrete(17))
    >>> observations, rewards, terminations, truncations, infos = env.step({"ca": 3, "ea": 0})
    >>> rewards, infos["ea"]["ca_position"]
    ({'ca': 0.0, 'ea': 0.0}, (151.0, 250.0))
    """

    metadata: ClassVar[dict[str, Any]] = {
        "render_modes": ["rgb_array"], "render_fps": 30, "name": "pursuit_bn_v0"}

    def __init__(
        self,
        config: EnvConfig = None,
        *,
        task: str | None = None,
        ea: str | None = None,
        render_mode: str | None = None,
        max_steps: int | None = None,
        render_options: VideoOptions | None = None,
    ) -> None:
        check_options(render_mode, max_steps, self.metadata["render_modes"])
        self.config = resolve_config(config, task)
        self.params = params = self.config.sim
        self.ea = ea if ea is not None else self.config.experiment.task.escape
        if self.ea not in EA_CHOICES:
            raise ValueError(f"ea = {ea!r}: must be one of {', '.join(EA_CHOICES)}")
        self.render_mode = render_mode
        self.max_steps = max_steps
        self.state_names = state_names(params)
        self.possible_agents = ["ca", "ea"] if self.ea == "agent" else ["ca"]
        self.agents: list[str] = []
        # One space object per agent and env (parallel_api_test asks for the same object each
        # call; PettingZoo's tutorial caches with lru_cache, which would keep every env alive).
        self._observation_spaces = {a: spaces.MultiBinary(N_STATES) for a in self.possible_agents}
        self._action_spaces = {a: spaces.Discrete(N_ACTIONS) for a in self.possible_agents}
        self.np_random: np.random.Generator | None = None
        escape = None if self.ea == "agent" else make_escape_strategy(self.ea, params)
        self._trial = TrialStepper(params, escape)
        rewards = reward_table(self.config)
        self._rewards = rewards
        self._ea_rewards = tuple(0.0 if e is Event.WALL_TOUCH else -rewards[e] for e in Event)
        self._inputs = InputObservations()
        self._frames = LiveFrames(params, render_options) if render_mode is not None else None

    def observation_space(self, agent: str) -> spaces.MultiBinary:
        """``MultiBinary(25)``: the agent's inputs (the same object at every call)."""
        return self._observation_spaces[self._known(agent)]

    def action_space(self, agent: str) -> spaces.Discrete:
        """``Discrete(17)``: ``sim.ACTION_NAMES`` (the same object at every call)."""
        return self._action_spaces[self._known(agent)]

    def _known(self, agent: str) -> str:
        if agent not in self.possible_agents:
            raise ValueError(f"agent = {agent!r}: this env's agents are "
                             f"{', '.join(self.possible_agents)}")
        return agent

    def _observe(self) -> dict[str, np.ndarray]:
        trial = self._trial
        if self.ea == "agent":
            return {"ca": self._inputs(trial.ca_inputs), "ea": self._inputs(trial.ea_inputs)}
        return {"ca": self._inputs(trial.ca_inputs)}

    def _infos(self, events: tuple[Event, ...], touches: int,
               world_steps: int) -> dict[str, dict[str, Any]]:
        """Each agent its own info dict (``PursuitEnv``'s keys)."""
        return {a: step_info(self._trial, events, touches, world_steps) for a in self.agents}

    def reset(
        self, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[dict[str, np.ndarray], dict[str, dict[str, Any]]]:
        """Start a new trial; ``seed`` reseeds ``np_random`` (and so a strategy's EA); no
        options are used."""
        if seed is not None or self.np_random is None:
            self.np_random, _ = seeding.np_random(seed)
        self._trial.reset(ea_rng=ea_stream(self.np_random))
        self.agents = list(self.possible_agents)
        if self._frames is not None:
            self._frames.start(self._trial)
        return self._observe(), self._infos((), 0, 0)

    def step(self, actions: dict[str, int]) -> tuple[
        dict[str, np.ndarray], dict[str, float], dict[str, bool], dict[str, bool],
        dict[str, dict[str, Any]]
    ]:
        """Play one world step with every agent's action (0..16)."""
        if not self.agents:
            raise RuntimeError("the episode has ended: call reset() first")
        missing = [a for a in self.agents if a not in actions]
        if missing:
            raise ValueError(f"actions = {actions!r}: no action for {', '.join(missing)}")
        trial = self._trial
        ea_action = operator.index(actions["ea"]) if self.ea == "agent" else None
        touches = trial.wall_touches
        events = trial.advance(operator.index(actions["ca"]), ea_action, trial.steps + 1)
        touches = trial.wall_touches - touches
        rewards = {"ca": sum([self._rewards[e] for e in events], 0.0)}
        if self.ea == "agent":
            rewards["ea"] = sum([self._ea_rewards[e] for e in events], 0.0)
        if self._frames is not None:
            self._frames.add(trial, events, touches)
        captured = trial.captured
        limit = self.max_steps
        truncated = not captured and (trial.done or (limit is not None and trial.steps >= limit))
        agents = self.agents
        result = (self._observe(), rewards, dict.fromkeys(agents, captured),
                  dict.fromkeys(agents, truncated), self._infos(events, touches, 1))
        if captured or truncated:
            self.agents = []
        return result

    def render(self) -> np.ndarray | None:
        """The latest state as an H x W x 3 ``uint8`` array (``render_mode="rgb_array"``)."""
        if self._frames is None:
            logger.warn("render() called without a render mode: create the env with "
                        "render_mode='rgb_array'")
            return None
        return self._frames.frame()

    def close(self) -> None:
        """Nothing to release (no window is ever opened)."""


def parallel_env(**kwargs: Any) -> PursuitParallelEnv:
    """``PursuitParallelEnv(**kwargs)``, by PettingZoo's naming convention."""
    return PursuitParallelEnv(**kwargs)
