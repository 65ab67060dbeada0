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
    state_bounds,
    state_names,
    state_vector,
    step_info,
)
from renderers import VideoOptions
from sim import ESCAPE_STRATEGIES, N_ACTIONS, N_STATES, Event, TrialStepper, make_escape_strategy

__all__ = ["EA_CHOICES", "PursuitParallelEnv", "env", "parallel_env"]

#: What ``ea=`` takes: a fixed strategy (``sim.ESCAPE_STRATEGIES``) or ``"agent"``.
EA_CHOICES: tuple[str, ...] = (*ESCAPE_STRATEGIES, "agent")


class PursuitParallelEnv(ParallelEnv[str, np.ndarray, int]):
    """One trial per episode, both agents acting at once.

    Parameters
    ----------
    config, task, scenario, render_mode, render_options
        As ``experiments.envs.PursuitEnv``'s.
    max_cycles : int or None
        Truncate the episode after this many world steps (PettingZoo's name; None: the
        energy ends it). ``max_steps`` is the same option by ``PursuitEnv``'s name.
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
    ``max_cycles`` world steps); then ``agents`` is empty. Each agent's info is
    ``PursuitEnv``'s info; on the last step ``is_success`` is the CA's capture for the CA
    and its escape (no capture) for the EA. ``state()`` is the world's state for a
    centralised critic, ``state_space`` its ``Box`` (both bodies' centres and velocities,
    the CA's energy and the world steps). ``reset(seed=s)`` fixes the episode, a
    strategy's random choices included.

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
        "render_modes": ["rgb_array", "human"], "render_fps": 30, "name": "pursuit_bn_v0"}

    def __init__(
        self,
        config: EnvConfig = None,
        *,
        task: str | None = None,
        scenario: str | None = None,
        ea: str | None = None,
        render_mode: str | None = None,
        max_cycles: int | None = None,
        render_options: VideoOptions | None = None,
        max_steps: int | None = None,
    ) -> None:
        if max_steps is not None and max_cycles is not None and max_steps != max_cycles:
            raise ValueError(f"max_cycles = {max_cycles!r}, max_steps = {max_steps!r}: two "
                             "names of one option; give one")
        max_cycles = max_cycles if max_cycles is not None else max_steps
        check_options(render_mode, max_cycles, self.metadata["render_modes"], "max_cycles")
        self.config = resolve_config(config, task, scenario)
        self.params = params = self.config.sim
        self.ea = ea if ea is not None else self.config.experiment.task.escape
        if self.ea not in EA_CHOICES:
            raise ValueError(f"ea = {ea!r}: must be one of {', '.join(EA_CHOICES)}")
        self.render_mode = render_mode
        self.max_cycles = max_cycles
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
        self._frames = (LiveFrames(params, render_options, self.metadata["render_fps"]
                                   if render_mode == "human" else None)
                        if render_mode is not None else None)
        self._started = False
        #: The ``Box`` of ``state()``.
        self.state_space = spaces.Box(*state_bounds(self._trial), dtype=np.float64)

    @property
    def max_steps(self) -> int | None:
        """``max_cycles`` by ``PursuitEnv``'s name."""
        return self.max_cycles

    def state(self) -> np.ndarray:
        """The world's state, ``float64``: the CA's centre x, y and velocity vx, vy, the
        EA's (the same four), the CA's energy and the world steps so far (a body's velocity
        is that of the action it played in the last world step)."""
        return state_vector(self._trial)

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
        options are used: None or a dict, whose keys are ignored (PettingZoo's
        ``parallel_api_test`` resets with ``options={"options": 1}`` and expects it taken)."""
        check_reset_options(options, keys_allowed=True)
        if seed is not None or self.np_random is None:
            self.np_random, _ = seeding.np_random(seed)
        self._trial.reset(ea_rng=ea_stream(self.np_random), starts=episode_starts(
            self._trial.params, self.np_random))
        self.agents = list(self.possible_agents)
        self._started = True
        if self._frames is not None:
            self._frames.start(self._trial)
            self._frames.show()
        return self._observe(), self._infos((), 0, 0)

    def step(self, actions: dict[str, int]) -> tuple[
        dict[str, np.ndarray], dict[str, float], dict[str, bool], dict[str, bool],
        dict[str, dict[str, Any]]
    ]:
        """Play one world step with every agent's action (0..16)."""
        check_actions_started(self._started)
        if not self.agents:
            raise RuntimeError("the episode has ended: call reset() first")
        self._check_actions(actions)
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
            self._frames.show()
        captured = trial.captured
        limit = self.max_cycles
        truncated = not captured and (trial.done or (limit is not None and trial.steps >= limit))
        agents = self.agents
        infos = self._infos(events, touches, 1)
        if captured or truncated:
            for agent, info in infos.items():
                info["is_success"] = captured if agent == "ca" else not captured
        result = (self._observe(), rewards, dict.fromkeys(agents, captured),
                  dict.fromkeys(agents, truncated), infos)
        if captured or truncated:
            self.agents = []
        return result

    def _check_actions(self, actions: dict[str, int]) -> None:
        """Exactly one action per live agent (ValueError naming what is missing or extra)."""
        missing = [a for a in self.agents if a not in actions]
        if missing:
            raise ValueError(f"actions = {actions!r}: no action for {', '.join(missing)}")
        extra = [a for a in actions if a not in self.agents]
        if extra == ["ea"] and self.ea != "agent":
            raise ValueError(f"actions = {actions!r}: the EA is the {self.ea!r} strategy "
                             "here, not an agent (ea='agent' makes it one)")
        if extra:
            raise ValueError(f"actions = {actions!r}: {', '.join(map(repr, extra))} not "
                             f"among this episode's agents ({', '.join(self.agents)})")

    def render(self) -> np.ndarray | None:
        """The latest state as an H x W x 3 ``uint8`` array (``render_mode="rgb_array"``);
        None with ``"human"`` (the window is drawn at every step) or without a render mode."""
        if self._frames is None:
            logger.warn("render() called without a render mode: create the env with "
                        "render_mode='rgb_array'")
            return None
        return self._frames.render()

    def close(self) -> None:
        """Close the window of ``render_mode="human"`` (if one is open)."""
        if self._frames is not None:
            self._frames.close()


def parallel_env(**kwargs: Any) -> PursuitParallelEnv:
    """``PursuitParallelEnv(**kwargs)``, by PettingZoo's naming convention."""
    return PursuitParallelEnv(**kwargs)


def env(**kwargs: Any) -> Any:
    """The AEC form, ``pettingzoo.utils.parallel_to_aec(parallel_env(**kwargs))``, by
    PettingZoo's naming convention (``pettingzoo.test.max_cycles_test`` uses both)."""
    from pettingzoo.utils import parallel_to_aec

    return parallel_to_aec(parallel_env(**kwargs))
