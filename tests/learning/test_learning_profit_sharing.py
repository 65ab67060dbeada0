"""Profit sharing: credit, roulette, reward summing, reward decay, sample rows, boost."""

from __future__ import annotations

import random

import pytest
from scipy import stats

from learning import (
    LearningParams,
    ProfitSharing,
    SampleMemory,
    SampleRecorder,
    SampleRows,
    credit,
    sample_row,
)
from sim import ACTION_NAMES, N_ACTIONS, N_STATES, Event


def test_credit_hand_worked_episode_with_clipping_at_both_ends() -> None:
    strengths = [[100.0] * 3 for _ in range(2)]
    strengths[0][0] = 19_995.0  # will clip at S_max
    strengths[1][2] = 3.0  # will clip at S_min under a negative reward
    episode = [(1, 1), (1, 2), (0, 0)]  # oldest first; (0, 0) is the newest (i = 1)
    credit(strengths, episode, 10.0, 0.9, 1.0, 20_000.0)
    assert strengths[0][0] == 20_000.0  # 19995 + 10 clipped
    assert strengths[1][2] == pytest.approx(3.0 + 9.0)  # i = 2: 10 * 0.9
    assert strengths[1][1] == pytest.approx(100.0 + 8.1)  # i = 3: 10 * 0.81
    credit(strengths, episode, -20.0, 0.5, 1.0, 20_000.0)
    assert strengths[0][0] == pytest.approx(19_980.0)  # i = 1: -20
    assert strengths[1][2] == 2.0  # 12 - 10 = 2, within range
    assert strengths[1][1] == pytest.approx(108.1 - 5.0)  # i = 3: -20 * 0.25
    credit(strengths, [(1, 2)], -50.0, 0.9, 1.0, 20_000.0)
    assert strengths[1][2] == 1.0  # clipped at S_min
    assert strengths[0][1] == 100.0  # untouched pairs keep their strength


def test_a_pair_twice_in_the_episode_is_credited_twice() -> None:
    strengths = [[10.0, 10.0]]
    credit(strengths, [(0, 1), (0, 0), (0, 1)], 2.0, 0.5, 1.0, 100.0)
    assert strengths == [[11.0, 10.0 + 2.0 + 0.5]]


def test_roulette_frequencies_match_the_strengths() -> None:
    learner = ProfitSharing(LearningParams(), random.Random(7))
    gen = random.Random(1)
    for state in (3, 17):
        learner.strengths[state] = [gen.uniform(1.0, 500.0) for _ in range(N_ACTIONS)]
    counts = [0] * (2 * N_ACTIONS)
    draws = 40_000
    for _ in range(draws):
        learner.select((3, 17))
        state, action = learner.episode[-1]
        counts[(0 if state == 3 else 1) * N_ACTIONS + action] += 1
    weights = learner.strengths[3] + learner.strengths[17]
    expected = [draws * w / sum(weights) for w in weights]
    _, p_value = stats.chisquare(counts, expected)
    assert p_value > 0.001


def test_roulette_returns_the_action_of_the_chosen_pair_and_fills_the_episode() -> None:
    params = LearningParams(c=3)
    learner = ProfitSharing(params, random.Random(0))
    learner.strengths[5] = [params.s_min] * N_ACTIONS
    learner.strengths[5][9] = params.s_max  # nearly always chosen
    actions = [learner.select((5,)) for _ in range(10)]
    assert actions.count(9) >= 9
    assert len(learner.episode) == 3
    assert all(state == 5 for state, _ in learner.episode)


def test_reward_sums_same_step_events_and_empties_the_episode() -> None:
    params = LearningParams()
    learner = ProfitSharing(params, random.Random(0))
    learner.episode.extend([(0, 1), (2, 3)])
    learner.reward((Event.CAPTURE, Event.DETECT, Event.WALL_TOUCH))  # 5 + 5 - 5 = 5
    assert learner.strengths[2][3] == pytest.approx(205.0)
    assert learner.strengths[0][1] == pytest.approx(204.5)
    assert len(learner.episode) == 0


def test_a_zero_sum_reward_updates_nothing_but_still_empties_the_episode() -> None:
    learner = ProfitSharing(LearningParams(), random.Random(0))
    learner.episode.append((4, 4))
    learner.reward((Event.DETECT, Event.WALL_TOUCH))
    assert learner.strengths[4][4] == 200.0
    assert len(learner.episode) == 0


def test_no_sample_row_from_an_empty_episode() -> None:
    params = LearningParams()
    recorder = SampleRecorder(ProfitSharing(params, random.Random(0)), params)
    recorder.reward((Event.LOSE_SIGHT,))
    assert len(recorder.memory.episodes) == 0
    assert all(v == 200.0 for row in recorder.learner.value_table() for v in row)


def test_reward_scale_decays_with_consecutive_successes_and_resets_after_a_failure() -> None:
    learner = ProfitSharing(LearningParams(reward_decay=0.5), random.Random(0))
    for k in range(4):
        learner.begin_trial()
        assert learner.scale == pytest.approx(0.5**k)
        learner.end_trial(True)
    learner.begin_trial()
    learner.episode.append((0, 0))
    learner.reward((Event.CAPTURE,))
    assert learner.strengths[0][0] == pytest.approx(200.0 + 5.0 * 0.5**4)
    learner.end_trial(False)
    learner.begin_trial()
    assert learner.scale == 1.0


def test_begin_trial_empties_a_leftover_episode() -> None:
    learner = ProfitSharing(LearningParams(), random.Random(0))
    learner.episode.append((1, 1))
    learner.begin_trial()
    assert len(learner.episode) == 0


def test_boost_adds_r_im_with_clipping() -> None:
    params = LearningParams(r_im=100.0, s_max=250.0)
    learner = ProfitSharing(params, random.Random(0))
    learner.boost([(3, 4), (5, 6)])
    learner.boost([(3, 4)])
    assert learner.strengths[3][4] == 250.0
    assert learner.strengths[5][6] == 250.0
    assert learner.strengths[5][7] == 200.0


@pytest.mark.parametrize(
    ("rows", "expected"),
    [
        (SampleRows.EPISODE_NEWEST, {0: 3, 7: 9}),
        (SampleRows.EPISODE_OLDEST, {0: 1, 7: 9}),
        (SampleRows.LAST_PAIR, {0: 3}),
    ],
)
def test_sample_row_definitions(rows: SampleRows, expected: dict[int, int]) -> None:
    memory = SampleMemory(rows)
    memory.add([(0, 1), (7, 9), (0, 3)], positive=False)
    (row,) = memory.rows()
    assert len(row) == N_STATES
    assert {i: a for i, a in enumerate(row) if a >= 0} == expected
    cols = memory.columns()
    assert cols["R"] == ["negative"]
    assert cols["other_near_N"] == [ACTION_NAMES[expected[0]]]
    assert cols["wall_far_W"] == ["none"]
    assert memory.rows(SampleRows.LAST_PAIR) == [sample_row([(0, 3)], SampleRows.LAST_PAIR)]


@pytest.mark.parametrize(
    ("field", "value", "match"),
    [
        ("s_min", 0.0, "learning.s_min"),
        ("s0", 0.5, "learning.s0"),
        ("s_max", 100.0, "learning.s0|learning.s_max"),
        ("gamma", 1.5, "learning.gamma"),
        ("gamma", float("nan"), "learning.gamma"),
        ("c", 0, "learning.c"),
        ("c", 2.5, "learning.c"),
        ("positive_reward", -1.0, "learning.positive_reward"),
        ("negative_reward", 1.0, "learning.negative_reward"),
        ("r_im", -1.0, "learning.r_im"),
        ("reward_decay", 0.0, "learning.reward_decay"),
        ("sample_rows", "everything", "learning.sample_rows"),
    ],
)
def test_invalid_learning_params_name_the_field(field: str, value: object, match: str) -> None:
    with pytest.raises(ValueError, match=match):
        LearningParams(**{field: value})  # type: ignore[arg-type]


def test_trial_rows_hold_the_last_action_per_state_and_the_outcome() -> None:
    params = LearningParams(sample_rows=SampleRows.TRIAL)
    learner = ProfitSharing(params, random.Random(3))
    recorder = SampleRecorder(learner, params)
    recorder.begin_trial()
    for inputs in [(2,), (2, 19), (5,)]:
        recorder.select(inputs)
    chosen = {state: action for state, action in learner.episode}
    recorder.end_trial(True)
    recorder.begin_trial()
    recorder.end_trial(False)
    rows = recorder.memory.rows()
    assert len(recorder.memory) == 2
    assert {i: a for i, a in enumerate(rows[0]) if a >= 0} == chosen
    assert rows[1] == (-1,) * N_STATES
    assert recorder.memory.columns()["R"] == ["positive", "negative"]
    with pytest.raises(ValueError, match="from trials"):
        sample_row([(0, 0)], SampleRows.TRIAL)


@pytest.mark.parametrize("bad", [(-1, 0), (25, 0), (0, 17), (0, -1), (True, 0), ("a", 1),
                                 (1, 2, 3), 7])
def test_boost_refuses_a_pair_out_of_range_before_changing_anything(bad: object) -> None:
    learner = ProfitSharing(LearningParams(), random.Random(0))
    with pytest.raises(ValueError, match=r"pairs\[1\]"):
        learner.boost([(0, 0), bad])  # type: ignore[list-item]
    assert all(v == 200.0 for row in learner.strengths for v in row)


def test_greedy_mode_picks_the_strongest_pair_draws_nothing_and_learns_nothing() -> None:
    learner = ProfitSharing(LearningParams(), random.Random(0))
    learner.strengths[3][5] = 900.0
    learner.strengths[17][2] = 901.0
    learner.strengths[17][9] = 901.0  # a tie: the first in input then action order wins
    before = learner.to_state()
    learner.set_mode("greedy")
    learner.begin_trial()
    assert learner.select((3, 17)) == 2 and learner.last_pair == (17, 2)
    assert learner.select((3,)) == 5
    learner.reward((Event.CAPTURE,))
    learner.end_trial(True)
    learner.set_mode("learn")
    assert learner.to_state() == {**before, "last_pair": (3, 5)}


def test_sample_mode_draws_by_roulette_but_learns_nothing() -> None:
    learner = ProfitSharing(LearningParams(), random.Random(0))
    twin = ProfitSharing(LearningParams(), random.Random(0))
    learner.set_mode("sample")
    actions = [learner.select((4, 6)) for _ in range(20)]
    learner.reward((Event.CAPTURE,))
    assert actions == [twin.select((4, 6)) for _ in range(20)]  # the same draws
    assert learner.strengths == [[200.0] * N_ACTIONS for _ in range(N_STATES)]
    assert len(learner.episode) == 0
    with pytest.raises(ValueError, match="mode = 'frozen'"):
        learner.set_mode("frozen")


def test_sample_mode_on_loaded_strengths_draws_as_a_frozen_roulette() -> None:
    gen = random.Random(4)
    table = [[gen.uniform(1.0, 900.0) for _ in range(N_ACTIONS)] for _ in range(N_STATES)]
    learner = ProfitSharing(LearningParams(), random.Random(6))
    learner.set_values(table)
    learner.set_mode("sample")
    oracle = random.Random(6)
    for inputs in [(3,), (3, 17), (0, 9, 24)] * 20:
        weights = [table[s][a] for s in inputs for a in range(N_ACTIONS)]
        u = oracle.random() * sum(weights)
        index = next(i for i in range(len(weights)) if sum(weights[:i + 1]) > u)
        assert learner.select(inputs) == index % N_ACTIONS
    with pytest.raises(ValueError, match="table: strengths must be in 1..20000 "):
        learner.set_values([[0.5] * N_ACTIONS] * N_STATES)
