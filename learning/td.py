"""Tabular Q-learning and SARSA over the paper's pairs (docs/learners.md): a value Q per
(input, action), softmax selection over the pairs of all current inputs (profit sharing's
roulette with exp(Q / tau) for the strength), a TD update of the selected pair at the next
selection, and the BN boost as the value that multiplies the pair's selection odds as +r_im
does in profit sharing."""

from __future__ import annotations

import bisect
import copy
import math
import random
from collections.abc import Iterable
from itertools import accumulate
from typing import Any

import numpy as np

from learning.params import LearningParams
from learning.protocol import Mode, Pair, check_mode, check_pairs
from sim import N_ACTIONS, N_STATES, Event

__all__ = ["QLearning", "Sarsa", "TabularTD", "boost_value"]

_HIGH = 600.0  # weights up to exp(600): 51 of them sum far below the float maximum
_TINY = 1e-250  # a choice set's total weight below this is recomputed exactly


def boost_value(temperature: float, r_im: float, reference: float) -> float:
    """The value added to Q by the BN boost: ``tau * ln(1 + r_im / reference)``.

    Under softmax, adding b to one pair's Q multiplies its selection odds (its probability
    against all the other pairs of the inputs) by ``exp(b / tau)``; under roulette, adding
    r_im to a strength S multiplies them by ``(S + r_im) / S``. This b makes the two equal
    for a pair of strength ``reference``, whatever the other pairs are.

    >>> round(boost_value(1.0, 100.0, 200.0), 6)  # odds x 1.5
    0.405465
    >>> math.isclose(math.exp(boost_value(0.3, 100.0, 200.0) / 0.3), (200 + 100) / 200)
    True
    """
    return temperature * math.log1p(r_im / reference)


class TabularTD:
    """What Q-learning and SARSA share; ``Sarsa`` bootstraps from the pair it selects next,
    ``QLearning`` from the best pair of the next inputs.

    Decisions are the selections: the trial loop selects on a change of inputs, at the hold
    limit and at a trial's first step. The rewards of the steps between two selections are
    summed (scaled by ``reward_decay ** k``, k the consecutive successes, as profit
    sharing's) into the reward of the earlier selection's pair, which is updated when the
    next selection happens::

        Q(s, a) += alpha * (r + discount * next - Q(s, a))

    At the end of a trial the last selected pair is updated: a capture is terminal
    (``next = 0``); exhausted energy is a time limit (energy is not among the inputs), so it
    bootstraps from the inputs of the last selection (the CA acted on them up to the end;
    the inputs sensed after the last step never reach a learner).
    """

    value_name = "Q"
    _sarsa = False

    def __init__(self, params: LearningParams, rng: random.Random) -> None:
        self.params = params
        self.rng = rng
        self.q: list[list[float]] = [[params.q0] * N_ACTIONS for _ in range(N_STATES)]
        self.prev: Pair | None = None  # the selected pair awaiting its update
        self.prev_inputs: tuple[int, ...] = ()
        self.pending = 0.0  # the scaled reward since prev was selected
        self.consecutive_successes = 0
        self.scale = 1.0
        self.trials_done = 0
        self.temperature = self.temperature_at(0)
        self.last_pair: Pair = (-1, -1)  # none selected yet
        self._mode = Mode.LEARN
        self._frozen = False  # not learning: the hot paths test one bool
        self._weigh()

    def temperature_at(self, trials_done: int) -> float:
        """The softmax temperature of the trial after ``trials_done`` trials:
        ``max(temperature_min, temperature * temperature_decay ** trials_done)``."""
        p = self.params
        return max(p.temperature_min, p.temperature * p.temperature_decay**trials_done)

    # -- the softmax weights, kept with Q ----------------------------------------------------
    # Each pair's weight exp(Q / tau - shift) is kept beside its Q and recomputed only when
    # that Q changes, so a selection is profit sharing's roulette over cached numbers, not
    # one exp per pair (it would cost more than the rest of the learner). ``shift`` is the
    # largest Q / tau when the weights were last all computed; they are all recomputed when a
    # weight would grow past exp(_HIGH) (overflow) and when tau changes. Every weight is
    # exp(q * inv - shift) of its current q, so Q, tau and shift give them back bit for bit.
    def _weigh(self, shift: float | None = None) -> None:
        inv = self._inv = 1.0 / self.temperature
        if shift is None:
            shift = max([max(row) for row in self.q]) * inv
        self._shift = shift
        exp = math.exp
        self.w = [[exp(v * inv - shift) for v in row] for row in self.q]

    def _set(self, state: int, action: int, value: float) -> None:
        self.q[state][action] = value
        x = value * self._inv - self._shift
        if x > _HIGH:
            self._weigh()
        else:
            self.w[state][action] = math.exp(x)

    # -- the sim.Policy protocol -------------------------------------------------------------
    def select(self, inputs: tuple[int, ...]) -> int:
        """Softmax over the pairs of all ``inputs``; the previous pair's TD update."""
        if self._frozen:
            return self._select_frozen(inputs)
        q, p, prev = self.q, self.params, self.prev
        if prev is not None and not self._sarsa:  # Q-learning: update, then choose
            best = max(q[inputs[0]]) if len(inputs) == 1 else max([max(q[s]) for s in inputs])
            old = q[prev[0]][prev[1]]
            self._set(prev[0], prev[1],
                      old + p.alpha * (self.pending + p.discount * best - old))
        state, action = pair = self._softmax(inputs)
        if prev is not None and self._sarsa:  # SARSA: choose, then update towards it
            old = q[prev[0]][prev[1]]
            self._set(prev[0], prev[1],
                      old + p.alpha * (self.pending + p.discount * q[state][action] - old))
        self.prev = self.last_pair = pair
        self.prev_inputs = inputs
        self.pending = 0.0
        return action

    def _softmax(self, inputs: tuple[int, ...]) -> Pair:
        w = self.w
        if len(inputs) == 1:
            weights = w[inputs[0]]
        elif len(inputs) == 2:
            weights = w[inputs[0]] + w[inputs[1]]
        else:
            weights = [x for s in inputs for x in w[s]]
        cumulative = list(accumulate(weights))
        total = cumulative[-1]
        if not total > _TINY:  # every pair here is far below the best overall: exactly
            values = [v for s in inputs for v in self.q[s]]
            top, inv, exp = max(values), self._inv, math.exp
            cumulative = list(accumulate([exp((v - top) * inv) for v in values]))
            total = cumulative[-1]
        index = bisect.bisect_right(cumulative, self.rng.random() * total)
        index = min(index, len(cumulative) - 1)  # guards a draw equal to the total
        return inputs[index // N_ACTIONS], index % N_ACTIONS

    def _select_frozen(self, inputs: tuple[int, ...]) -> int:
        if self._mode is Mode.GREEDY:
            values = [v for s in inputs for v in self.q[s]]
            index = max(range(len(values)), key=values.__getitem__)  # the first best
            self.last_pair = (inputs[index // N_ACTIONS], index % N_ACTIONS)
        else:
            self.last_pair = self._softmax(inputs)
        return self.last_pair[1]

    def reward(self, events: tuple[Event, ...]) -> None:
        """One step's reward events, summed and scaled, added to the pending reward."""
        if self._frozen:
            return
        self.pending += self.params.summed_reward(events) * self.scale

    # -- the run loop's hooks ----------------------------------------------------------------
    def begin_trial(self) -> None:
        """Start a trial: the reward scale and the temperature of this trial."""
        if self._frozen:
            return
        self.prev = None
        self.pending = 0.0
        self.scale = self.params.reward_decay**self.consecutive_successes
        temperature = self.temperature_at(self.trials_done)
        if temperature != self.temperature:
            self.temperature = temperature
            self._weigh()

    def end_trial(self, success: bool) -> None:
        """The last pair's update: terminal after a capture, bootstrapped after exhausted
        energy; then count the trial and the consecutive successes."""
        if self._frozen:
            return
        prev, q, p = self.prev, self.q, self.params
        if prev is not None:
            old = q[prev[0]][prev[1]]
            if success:
                target = self.pending
            elif self._sarsa:  # the CA would have held its action: the same pair next
                target = self.pending + p.discount * old
            else:
                target = self.pending + p.discount * max([max(q[s]) for s in self.prev_inputs])
            self._set(prev[0], prev[1], old + p.alpha * (target - old))
        self.prev = None
        self.pending = 0.0
        self.trials_done += 1
        self.consecutive_successes = self.consecutive_successes + 1 if success else 0

    # -- the Bayesian-network improvement (paper eq. 5) --------------------------------------
    def boost(self, pairs: Iterable[Pair]) -> None:
        """``Q(X_i, x_i') += tau * ln(1 + r_im / boost_reference)``, with tau the next trial's
        temperature (``boost_value``): the pair's selection odds grow by the factor +r_im
        gives a profit-sharing pair of strength ``boost_reference``."""
        p = self.params
        b = boost_value(self.temperature_at(self.trials_done), p.r_im, p.boost_reference)
        for state, action in check_pairs(pairs):
            self._set(state, action, self.q[state][action] + b)

    # -- outputs, forks and evaluation -------------------------------------------------------
    def value_table(self) -> np.ndarray:
        """Q as a (25, 17) array (a copy)."""
        return np.array(self.q, dtype=float)

    def set_values(self, table: Any) -> None:
        """Replace Q by ``table`` (25 x 17 numbers), e.g. a learned table to evaluate; the
        only right way to change Q from outside (the softmax weights follow it)."""
        values = np.asarray(table, dtype=float)
        if values.shape != (N_STATES, N_ACTIONS) or not np.isfinite(values).all():
            raise ValueError(f"table: must be {N_STATES} x {N_ACTIONS} finite numbers, got "
                             f"shape {values.shape}")
        self.q = values.tolist()
        self._weigh()

    @property
    def mode(self) -> Mode:
        """The current ``learning.Mode`` (change it with ``set_mode``)."""
        return self._mode

    def set_mode(self, mode: Mode | str) -> None:
        """``learn``, ``greedy`` (the best Q of the inputs) or ``sample`` (softmax at the
        current temperature, no update); switch between trials (``learning.Mode``)."""
        self._mode = check_mode(mode)
        self._frozen = self._mode is not Mode.LEARN

    def to_state(self) -> dict[str, Any]:
        """Q, the pending update, counters, temperature (and the weights' shift) and the
        random stream."""
        return {
            "q": [row[:] for row in self.q],
            "prev": self.prev,
            "prev_inputs": self.prev_inputs,
            "pending": self.pending,
            "consecutive_successes": self.consecutive_successes,
            "scale": self.scale,
            "trials_done": self.trials_done,
            "temperature": self.temperature,
            "shift": self._shift,
            "last_pair": self.last_pair,
            "mode": self._mode.value,
            "rng": self.rng.getstate(),
        }

    def from_state(self, state: dict[str, Any]) -> None:
        """Restore ``to_state``'s data (the parameters are the learner's own)."""
        self.q = [list(row) for row in state["q"]]
        self.prev = None if state["prev"] is None else tuple(state["prev"])
        self.prev_inputs = tuple(state["prev_inputs"])
        self.pending = state["pending"]
        self.consecutive_successes = state["consecutive_successes"]
        self.scale = state["scale"]
        self.trials_done = state["trials_done"]
        self.temperature = state["temperature"]
        self.last_pair = tuple(state["last_pair"])
        self._mode = Mode(state["mode"])
        self._frozen = self._mode is not Mode.LEARN
        self.rng.setstate(copy.deepcopy(state["rng"]))
        self._weigh(state["shift"])


class QLearning(TabularTD):
    """Tabular Q-learning (off-policy): the target bootstraps from the best pair of the next
    selection's inputs, ``max Q(s', a')`` over all pairs of all of them.

    >>> learner = QLearning(LearningParams(alpha=0.5), random.Random(0))
    >>> learner.begin_trial(); learner.select((3,))
    14
    >>> learner.reward((Event.CAPTURE,)); learner.end_trial(True)
    >>> learner.value_table()[3, 14]  # terminal: 0 + 0.5 * (5 - 0)
    np.float64(2.5)
    """


class Sarsa(TabularTD):
    """Tabular SARSA (on-policy): the target bootstraps from the pair selected next.

    >>> learner = Sarsa(LearningParams(alpha=0.5), random.Random(0))
    >>> learner.begin_trial(); learner.select((3,))
    14
    >>> learner.reward((Event.WALL_TOUCH,)); learner.select((3,))
    12
    >>> learner.value_table()[3, 14]  # 0 + 0.5 * (-5 + 0.9 * 0 - 0)
    np.float64(-2.5)
    """

    _sarsa = True
