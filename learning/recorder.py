"""The sample memory fed by the trial loop, for any learner (issue 12, part 3): a wrapper that
is the loop's policy, passes every call on to the learner, and records what the loop sees —
the selected pairs (the learner's ``last_pair``) in an episode of the last C selections, and
the reward events — as the rows the Bayesian network is learned from (docs/design.md §4)."""

from __future__ import annotations

from collections import deque
from collections.abc import Sequence
from typing import Any

from learning.memory import SampleMemory
from learning.params import LearningParams
from learning.protocol import Learner, Pair
from sim import N_STATES, STATE_NAMES, Event, Policy
from sim.validation import check_int

__all__ = ["SampleRecorder"]


class SampleRecorder:
    """Wraps ``learner`` as the ``sim.Policy`` of a run and keeps its ``memory``.

    The rules are profit sharing's own, so for profit sharing the rows are exactly those of
    its episode: the episode holds the last ``params.c`` selected pairs, and is emptied at
    every reward event and at the start of a trial; at a reward event whose summed reward
    ``r`` (scaled by ``reward_decay ** consecutive successes``) is not 0, and whose episode
    is not empty, it becomes a row with R = positive when r > 0; per trial, the last action
    selected in each state and the outcome make a ``trial`` row. The rewards come from
    ``params`` (``positive_reward``, ``negative_reward``, ``reward_decay``), whatever the
    learner does with them.

    ``state_names``: the state nodes' names, the run's sensor layout's
    (``sim.state_names(world_params)``; by default ``split``'s).

    ``until``: record trials 1..until only (None: every trial), so the memory stops growing
    at ``improve_at``. After that the recorder still passes every call on; ``policy`` is then
    the learner itself, so the trial loop pays nothing for the recorder::

        recorder = SampleRecorder(learner, params, until=improve_at)
        for trial in ...:
            recorder.begin_trial()
            result = run_trial(world, recorder.policy, escape, ea_rng)
            recorder.end_trial(result.success)
        columns = recorder.memory.columns()

    >>> import random
    >>> from learning import ProfitSharing
    >>> params = LearningParams()
    >>> recorder = SampleRecorder(ProfitSharing(params, random.Random(0)),
    ...                           params, until=1)
    >>> recorder.begin_trial(); recorder.select((3, 20))
    11
    >>> recorder.reward((Event.WALL_TOUCH,)); recorder.end_trial(False)
    >>> recorder.memory.episodes, recorder.memory.positive, recorder.recording
    ([((20, 11),)], [False], False)
    """

    def __init__(self, learner: Learner, params: LearningParams, *,
                 until: int | None = None, state_names: Sequence[str] = STATE_NAMES) -> None:
        if until is not None:
            check_int("until", until, low=0)
        self.learner = learner
        self.params = params
        self.until = until
        self.memory = SampleMemory(params.sample_rows, state_names)
        self.episode: deque[Pair] = deque(maxlen=params.c)
        self.trial_actions = [-1] * N_STATES
        self.trials_begun = 0
        self.consecutive_successes = 0
        self.scale = 1.0
        self.recording = until is None or until > 0

    @property
    def policy(self) -> Policy:
        """What the trial loop should call: this recorder while it records, else the learner."""
        return self if self.recording else self.learner

    # -- the sim.Policy protocol -------------------------------------------------------------
    def select(self, inputs: tuple[int, ...]) -> int:
        """The learner's action; its ``last_pair`` joins the episode."""
        learner = self.learner
        action = learner.select(inputs)
        pair = learner.last_pair
        self.episode.append(pair)
        self.trial_actions[pair[0]] = pair[1]
        return action

    def reward(self, events: tuple[Event, ...]) -> None:
        """Pass the events on; a row from the episode when the summed reward is not 0."""
        self.learner.reward(events)
        r = self.params.summed_reward(events) * self.scale
        if r != 0 and self.episode and self.recording:
            self.memory.add(self.episode, positive=r > 0)
        self.episode.clear()

    # -- the run loop's hooks ----------------------------------------------------------------
    def begin_trial(self) -> None:
        """Start a trial (the learner's too); stop recording after trial ``until``."""
        self.learner.begin_trial()
        self.trials_begun += 1
        self.recording = self.until is None or self.trials_begun <= self.until
        self.episode.clear()
        self.trial_actions = [-1] * N_STATES
        self.scale = self.params.reward_decay**self.consecutive_successes

    def end_trial(self, success: bool) -> None:
        """End the trial (the learner's too) and keep its ``trial`` row."""
        self.learner.end_trial(success)
        if self.recording:
            self.memory.add_trial(self.trial_actions, success=success)
        self.consecutive_successes = self.consecutive_successes + 1 if success else 0
        self.recording = self.until is None or self.trials_begun < self.until

    # -- forks ---------------------------------------------------------------------------------
    def to_state(self) -> dict[str, Any]:
        """The recorder's state and the learner's (``learner.to_state()``), as plain data."""
        return {
            "learner": self.learner.to_state(),
            "memory": self.memory.to_state(),
            "episode": list(self.episode),
            "trial_actions": list(self.trial_actions),
            "trials_begun": self.trials_begun,
            "consecutive_successes": self.consecutive_successes,
            "scale": self.scale,
            "recording": self.recording,
        }

    def from_state(self, state: dict[str, Any]) -> None:
        """Restore ``to_state``'s data, the learner's included."""
        self.learner.from_state(state["learner"])
        self.memory.from_state(state["memory"])
        self.episode = deque(state["episode"], maxlen=self.params.c)
        self.trial_actions = list(state["trial_actions"])
        self.trials_begun = state["trials_begun"]
        self.consecutive_successes = state["consecutive_successes"]
        self.scale = state["scale"]
        self.recording = state["recording"]
