"""Q-learning and SARSA: updates against hand-worked numbers on a two-state toy, terminal
capture and bootstrapped exhaustion, the temperature schedule, softmax frequencies, the boost's
odds, greedy evaluation, and parameter validation."""

from __future__ import annotations

import math
import random

import numpy as np
import pytest
from learning_loop import SHORT, run_trials
from scipy import stats

from learning import LearningParams, QLearning, Sarsa, TabularTD, boost_value
from sim import N_ACTIONS, Event


class Draws(random.Random):
    """A random stream whose ``random()`` returns the given numbers: 0.0 picks the first pair
    of the inputs, 0.999999 the last, whatever their values."""

    def __init__(self, *values: float) -> None:
        super().__init__(0)
        self.values = list(values)

    def random(self) -> float:
        return self.values.pop(0)


FIRST, LAST = 0.0, 0.999999
TOY = LearningParams(alpha=0.5, discount=0.9, q0=0.0, reward_decay=0.5, temperature=1.0)


def play_toy(learner: TabularTD) -> list[tuple[int, int, float]]:
    """The script of the toy (states 0 and 1), returning (state, action, Q) after each
    update worth checking."""
    q = learner.q
    seen = []
    learner.begin_trial()
    learner.select((0,))  # (0, 0)
    learner.reward((Event.WALL_TOUCH,))  # -5
    learner.select((1,))  # (1, 0); updates (0, 0)
    seen.append((0, 0, q[0][0]))
    learner.reward((Event.DETECT, Event.CAPTURE))  # +10 in one step
    learner.select((0, 1))  # the last pair: (1, 16); updates (1, 0)
    assert learner.last_pair == (1, 16)
    seen.append((1, 0, q[1][0]))
    learner.reward((Event.LOSE_SIGHT,))
    learner.select((1,))  # (1, 0), the best of state 1; updates (1, 16)
    seen.append((1, 16, q[1][16]))
    learner.reward((Event.WALL_TOUCH,))
    learner.select((1,))  # (1, 16), not the best; updates (1, 0): here the two differ
    seen.append((1, 0, q[1][0]))
    learner.reward((Event.CAPTURE,))
    learner.end_trial(True)  # capture: terminal, no bootstrap
    seen.append((1, 16, q[1][16]))
    learner.begin_trial()  # one success: rewards scaled by 0.5
    learner.select((0,))  # (0, 0)
    learner.reward((Event.DETECT,))  # +2.5
    learner.end_trial(False)  # exhausted energy: bootstrapped from the last inputs
    seen.append((0, 0, q[0][0]))
    return seen


Update = tuple[int, int, float]


def assert_updates(seen: list[Update], expected: list[Update]) -> None:
    """The updated pairs exactly, their values to float precision (pytest 9's `approx`
    refuses nested sequences)."""
    assert [(s, a) for s, a, _ in seen] == [(s, a) for s, a, _ in expected]
    assert [v for _, _, v in seen] == pytest.approx([v for _, _, v in expected])


def test_q_learning_updates_by_hand() -> None:
    learner = QLearning(TOY, Draws(FIRST, FIRST, LAST, FIRST, LAST, FIRST))
    assert_updates(play_toy(learner), [
        (0, 0, 0.5 * (-5 + 0.9 * 0)),  # -2.5
        (1, 0, 0.5 * (10 + 0.9 * 0)),  # 5.0: max over both states' pairs is 0
        (1, 16, 0.5 * (-5 + 0.9 * 5.0)),  # -0.25: max of state 1 is Q(1, 0) = 5
        (1, 0, 5.0 + 0.5 * (-5 + 0.9 * 5.0 - 5.0)),  # 2.25: max is still Q(1, 0) itself
        (1, 16, -0.25 + 0.5 * (5 - -0.25)),  # 2.375: terminal
        (0, 0, -2.5 + 0.5 * (2.5 + 0.9 * 0.0 - -2.5)),  # 0.0: max of state 0 is 0
    ])


def test_sarsa_updates_by_hand() -> None:
    learner = Sarsa(TOY, Draws(FIRST, FIRST, LAST, FIRST, LAST, FIRST))
    assert_updates(play_toy(learner), [
        (0, 0, -2.5),
        (1, 0, 5.0),  # the next pair (1, 16) has Q 0
        (1, 16, -0.25),  # the next pair (1, 0) has Q 5
        (1, 0, 5.0 + 0.5 * (-5 + 0.9 * -0.25 - 5.0)),  # -0.1125: towards Q(1, 16)
        (1, 16, -0.25 + 0.5 * (5 - -0.25)),  # 2.375: terminal
        (0, 0, -2.5 + 0.5 * (2.5 + 0.9 * -2.5 - -2.5)),  # -1.125: the held pair's Q
    ])


def test_the_selected_pair_is_the_only_one_updated() -> None:
    learner = QLearning(TOY, Draws(FIRST, LAST))
    learner.begin_trial()
    learner.select((3, 20))
    learner.reward((Event.CAPTURE,))
    learner.select((3, 20))
    changed = np.argwhere(learner.value_table() != 0.0)
    assert changed.tolist() == [[3, 0]]


@pytest.mark.parametrize("cls", [QLearning, Sarsa])
def test_softmax_frequencies_match_exp_q_over_tau(cls: type[TabularTD]) -> None:
    learner = cls(LearningParams(temperature=0.7), random.Random(4))
    gen = random.Random(2)
    table = learner.value_table()
    for state in (5, 21):
        table[state] = [gen.uniform(-3.0, 3.0) for _ in range(N_ACTIONS)]
    learner.set_values(table)
    learner.set_mode("sample")  # select without updating
    counts = np.zeros(2 * N_ACTIONS)
    draws = 40_000
    for _ in range(draws):
        learner.select((5, 21))
        state, action = learner.last_pair
        counts[(0 if state == 5 else 1) * N_ACTIONS + action] += 1
    weights = np.exp(np.array(learner.q[5] + learner.q[21]) / 0.7)
    _, p_value = stats.chisquare(counts, draws * weights / weights.sum())
    assert p_value > 0.001


def test_temperature_schedule() -> None:
    params = LearningParams(temperature=2.0, temperature_decay=0.5, temperature_min=0.3)
    learner = QLearning(params, random.Random(0))
    seen = []
    for _ in range(5):
        learner.begin_trial()
        seen.append(learner.temperature)
        learner.end_trial(False)
    assert seen == [2.0, 1.0, 0.5, 0.3, 0.3]


def test_boost_multiplies_the_selection_odds_as_r_im_does_at_the_reference_strength() -> None:
    params = LearningParams(r_im=100.0, boost_reference=250.0, temperature=0.4)
    learner = Sarsa(params, random.Random(0))
    gen = random.Random(3)
    table = learner.value_table()
    table[7] = [gen.uniform(-2.0, 2.0) for _ in range(N_ACTIONS)]
    learner.set_values(table)

    def odds(values: np.ndarray, i: int) -> float:
        p = values / values.sum()
        return float(p[i] / (1.0 - p[i]))

    before = np.exp(learner.value_table()[7] / 0.4)
    learner.boost([(7, 11)])
    after = np.exp(learner.value_table()[7] / 0.4)
    assert odds(after, 11) / odds(before, 11) == pytest.approx((250.0 + 100.0) / 250.0)
    # profit sharing's roulette: +r_im to a pair of strength 250 among any others
    strengths = np.array([gen.uniform(1.0, 900.0) for _ in range(N_ACTIONS)])
    strengths[11] = 250.0
    boosted = strengths.copy()
    boosted[11] += 100.0
    assert odds(boosted, 11) / odds(strengths, 11) == pytest.approx(1.4)
    assert boost_value(0.4, 100.0, 250.0) == pytest.approx(0.4 * math.log(1.4))
    with pytest.raises(ValueError, match=r"pairs\[0\]"):
        learner.boost([(-1, 0)])


def test_boost_uses_the_next_trial_temperature() -> None:
    params = LearningParams(temperature=1.0, temperature_decay=0.5, r_im=100.0,
                            boost_reference=100.0)
    learner = QLearning(params, random.Random(0))
    for _ in range(2):
        learner.begin_trial()
        learner.end_trial(True)
    learner.boost([(0, 0)])
    assert learner.q[0][0] == pytest.approx(0.25 * math.log(2.0))


@pytest.mark.parametrize("cls", [QLearning, Sarsa])
def test_greedy_mode_takes_the_best_pair_and_changes_nothing(cls: type[TabularTD]) -> None:
    learner = cls(LearningParams(), random.Random(0))
    table = learner.value_table()
    table[2, 4], table[9, 6], table[9, 8] = 1.0, 3.0, 3.0
    learner.set_values(table)
    before = learner.to_state()
    learner.set_mode("greedy")
    learner.begin_trial()
    assert learner.select((2, 9)) == 6 and learner.last_pair == (9, 6)
    learner.reward((Event.CAPTURE,))
    learner.end_trial(True)
    learner.set_mode("learn")
    assert learner.to_state() == {**before, "last_pair": (9, 6)}


@pytest.mark.parametrize(
    ("field", "value", "match"),
    [("alpha", 0.0, "learning.alpha"), ("alpha", 1.5, "learning.alpha"),
     ("discount", -0.1, "learning.discount"), ("q0", float("inf"), "learning.q0"),
     ("temperature", 0.0, "learning.temperature"),
     ("temperature_decay", 1.2, "learning.temperature_decay"),
     ("temperature_min", 2.0, "learning.temperature_min"),
     ("boost_reference", 0.0, "learning.boost_reference"), ("alpha", "0.1", "learning.alpha")],
)
def test_invalid_td_params_name_the_field(field: str, value: object, match: str) -> None:
    with pytest.raises(ValueError, match=match):
        LearningParams(**{field: value})  # type: ignore[arg-type]


@pytest.mark.parametrize("cls", [QLearning, Sarsa])
def test_the_cached_weights_are_the_softmax_of_q(cls: type[TabularTD]) -> None:
    """After many updates, rebases at large values and a tau change, every weight is still
    exp(Q / tau) up to one common factor, and an underflowed choice set is drawn exactly."""
    params = LearningParams(temperature=0.05, temperature_decay=0.5, temperature_min=0.01,
                            alpha=0.9, boost_reference=1e-300)
    learner = cls(params, random.Random(0))
    run_trials(learner, 6, task="random", world=SHORT)
    shift = learner._shift
    learner.boost([(3, 3)])  # Q(3, 3) / tau grows by ln(1e302) = 695: the weights are rebased
    assert learner._shift > shift + 600
    for _ in range(2):
        learner.begin_trial()  # tau halves: reweighed
        learner.end_trial(False)
    ratio = np.array(learner.w) / np.exp(learner.value_table() / learner.temperature)
    alive = np.array(learner.w) > 1e-200
    assert np.allclose(ratio[alive], ratio[alive][0], rtol=1e-9)
    assert not alive.all()  # most pairs are now far below Q(3, 3): underflowed
    learner.set_mode("sample")
    gen = random.Random(5)
    table = learner.value_table()
    table[11] = [gen.uniform(-1.0, 1.0) for _ in range(N_ACTIONS)]
    table[3, 3] = 1e4  # every weight but one underflows to 0
    learner.set_values(table)
    assert sum(learner.w[11]) == 0.0
    counts = np.bincount([learner.select((11,)) for _ in range(20_000)], minlength=N_ACTIONS)
    weights = np.exp(np.array(table[11]) / learner.temperature)
    _, p_value = stats.chisquare(counts, 20_000 * weights / weights.sum())
    assert p_value > 0.001
