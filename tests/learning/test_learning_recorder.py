"""The sample recorder: the rows of profit sharing's own episode, from what the trial loop
sees, for every row definition; recording stops at ``until``; a compact memory."""

from __future__ import annotations

import random

import pytest
from learning_loop import SHORT, run_trials

from learning import (
    LearningParams,
    ProfitSharing,
    SampleMemory,
    SampleRecorder,
    SampleRows,
)
from sim import N_STATES, Event, WorldParams, state_names

#: The EA starts close: many captures, so the reward scale (consecutive successes) varies.
NEAR = WorldParams(e_ca0=400.0, ea_start=(170.0, 250.0))


@pytest.mark.parametrize("world", [NEAR, SHORT], ids=["near", "short"])
@pytest.mark.parametrize("task", ["static", "flee", "random"])
def test_the_recorder_changes_nothing_the_learner_does(task: str, world: WorldParams) -> None:
    """Recording costs no random draw and no strength: the same trials as a bare learner.
    (That its rows are profit sharing's own episode's is the golden digests' samples.csv.)"""
    params = LearningParams(reward_decay=0.5)  # the scale matters: rows need r != 0 after it
    bare = ProfitSharing(params, random.Random(5))
    recorder = SampleRecorder(ProfitSharing(params, random.Random(5)), params)
    a = run_trials(bare, 25, task, world=world)
    b = run_trials(recorder, 25, task, world=world)
    assert [r.events for r in a] == [r.events for r in b]
    outcomes = "".join("1" if r.success else "0" for r in a)
    assert recorder.memory.n_events > 10
    if world is NEAR:
        assert "11" in outcomes and "0" in outcomes
    assert recorder.learner.strengths == bare.strengths  # type: ignore[attr-defined]


def test_rows_follow_the_rules_by_hand() -> None:
    params = LearningParams(c=2, reward_decay=0.5)
    recorder = SampleRecorder(ProfitSharing(params, random.Random(0)),
                              params)
    memory = recorder.memory
    selected: list[tuple[int, int]] = []

    def select(inputs: tuple[int, ...]) -> None:
        recorder.select(inputs)
        selected.append(recorder.learner.last_pair)

    recorder.begin_trial()
    recorder.reward((Event.DETECT,))  # nothing selected yet: no row
    assert memory.n_events == 0
    for inputs in [(2,), (2, 19), (5,)]:
        select(inputs)
    assert list(recorder.episode) == selected[1:]  # capacity c = 2
    recorder.reward((Event.DETECT, Event.WALL_TOUCH))  # r = 0: no row, episode emptied
    assert memory.n_events == 0 and not recorder.episode
    select((7,))
    recorder.reward((Event.LOSE_SIGHT,))
    assert memory.episodes == [(selected[-1],)] and memory.positive == [False]
    select((8,))
    recorder.end_trial(True)
    recorder.begin_trial()  # a new trial empties the episode: no pair of trial 1 in its rows
    select((9,))
    recorder.reward((Event.CAPTURE,))  # scale 0.5 after one success: still a row
    assert memory.episodes[-1] == (selected[-1],) and memory.positive == [False, True]
    recorder.end_trial(False)
    last_in_trial_1 = {state: action for state, action in selected[:-1]}
    assert {s: a for s, a in enumerate(memory.trials[0]) if a >= 0} == last_in_trial_1
    assert {s: a for s, a in enumerate(memory.trials[1]) if a >= 0} == {9: selected[-1][1]}
    assert memory.successes == [True, False]


def test_no_row_once_the_reward_scale_underflows_to_zero() -> None:
    params = LearningParams(reward_decay=1e-200)
    recorder = SampleRecorder(ProfitSharing(params, random.Random(0)),
                              params)
    for _ in range(2):
        recorder.begin_trial()
        recorder.end_trial(True)
    recorder.begin_trial()  # scale (1e-200) ** 2 == 0.0
    recorder.select((0,))
    recorder.reward((Event.CAPTURE,))
    assert recorder.memory.n_events == 0


def test_recording_stops_after_until_and_the_policy_becomes_the_learner() -> None:
    params = LearningParams()
    learner = ProfitSharing(params, random.Random(1))
    recorder = SampleRecorder(learner, params, until=3)
    assert recorder.policy is recorder
    run_trials(recorder, 3)
    assert recorder.policy is learner and not recorder.recording
    kept = recorder.memory.to_state()
    assert recorder.memory.n_trials == 3
    run_trials(recorder, 4)
    assert recorder.memory.to_state() == kept  # nothing more, even through the recorder
    recorder.begin_trial()
    recorder.select((0,))
    recorder.reward((Event.CAPTURE,))
    recorder.end_trial(True)
    assert recorder.memory.to_state() == kept
    assert recorder.trials_begun == 8


def test_a_recorder_reproduces_the_whole_run_through_its_state() -> None:
    params = LearningParams()
    whole = SampleRecorder(ProfitSharing(params, random.Random(2)),
                           params, until=6)
    ea = random.Random(9)
    run_trials(whole, 4, ea_rng=ea)
    state, ea_state = whole.to_state(), ea.getstate()
    run_trials(whole, 5, ea_rng=ea)
    fork = SampleRecorder(ProfitSharing(params, random.Random()),
                          params, until=6)
    fork.from_state(state)
    ea.setstate(ea_state)
    run_trials(fork, 5, ea_rng=ea)
    assert fork.to_state() == whole.to_state()


def test_memory_is_compact() -> None:
    params = LearningParams()
    recorder = SampleRecorder(ProfitSharing(params, random.Random(3)),
                              params)
    run_trials(recorder, 10, world=SHORT)
    memory = recorder.memory
    assert memory.nbytes <= memory.n_trials * (N_STATES + 1) + memory.n_events * (
        2 * params.c + 4 + 1)


@pytest.mark.parametrize(
    ("row", "match"),
    [([0] * (N_STATES - 1), "last_actions has 24"), ([-2] + [0] * (N_STATES - 1), "-2"),
     ([17] * N_STATES, "17"), ([True] * N_STATES, "True")],
)
def test_add_trial_refuses_a_bad_row_at_the_call(row: list[int], match: str) -> None:
    memory = SampleMemory()
    with pytest.raises(ValueError, match=match):
        memory.add_trial(row, success=True)
    assert memory.n_trials == 0


@pytest.mark.parametrize("pair", [(-1, 0), (25, 0), (0, 17), (0, -1)])
def test_add_refuses_a_pair_out_of_range_and_keeps_nothing(pair: tuple[int, int]) -> None:
    memory = SampleMemory(SampleRows.EPISODE_NEWEST)
    with pytest.raises(ValueError, match="episode holds the pair"):
        memory.add([(0, 0), pair], positive=True)
    assert memory.n_events == 0 and memory.episodes == []
    with pytest.raises(ValueError, match="episode is empty"):
        memory.add([], positive=True)


def test_the_nodes_are_named_by_the_layout_given() -> None:
    names = state_names(WorldParams(sensor_layout="walls8"))
    params = LearningParams()
    recorder = SampleRecorder(ProfitSharing(params, random.Random(0)), params, state_names=names)
    recorder.begin_trial()
    recorder.select((3, 20))
    recorder.end_trial(True)
    columns = recorder.memory.columns()
    assert list(columns) == [*names, "R"]
    assert list(SampleMemory.states(names)) == [*names, "R"]
    with pytest.raises(ValueError, match="state_names has 24 names"):
        SampleMemory(SampleRows.TRIAL, names[:24])
