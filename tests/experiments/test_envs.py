"""The Gymnasium environment (issue 13): Gymnasium's own checker, the same trial as run_trial
for the actions run_trial chose (step by step and with held actions), its fast trial against
sim.TrialStepper float for float, seeding, configuration, rewards, truncation, rgb_array
frames, RecordVideo and registration after an install."""

from __future__ import annotations

import dataclasses
import os
import random
import subprocess
import sys
import warnings
from pathlib import Path
from typing import Any

import numpy as np
import pytest

gymnasium = pytest.importorskip("gymnasium")

from gymnasium.utils import seeding  # noqa: E402
from gymnasium.utils.env_checker import check_env  # noqa: E402

from experiments.envs import ENV_ID, PursuitEnv  # noqa: E402
from experiments.envs.common import EVENT_NAMES, ea_stream  # noqa: E402
from renderers import CA_COLOR, EA_COLOR  # noqa: E402
from sim import (  # noqa: E402
    N_ACTIONS,
    Event,
    TrialStepper,
    WorldParams,
    make_escape_strategy,
    run_trial,
)
from sim.sensing import state_names as layout_state_names  # noqa: E402
from tests.sim.oracle import PlainTrial  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
#: The EA close enough that random walks find it and the walls within a few hundred steps.
CLOSE = {"sim": {"ea_start": [250.0, 250.0], "e_ca0": 900.0, "sensor_layout": "split"}}
WALK_E, RUN_E, RUN_W = 3, 11, 15


class Chooser:
    """A sticky random CA policy for run_trial that logs each choice with its inputs."""

    def __init__(self, seed: int, stick: float = 0.7) -> None:
        self.rng = random.Random(seed)
        self.stick = stick
        self.choices: list[tuple[tuple[int, ...], int]] = []
        self.last = 0

    def select(self, inputs: tuple[int, ...]) -> int:
        if self.rng.random() >= self.stick:
            self.last = self.rng.randrange(N_ACTIONS)
        self.choices.append((inputs, self.last))
        return self.last

    def reward(self, events: tuple[Event, ...]) -> None:
        pass


def no_warnings(call: Any, *args: Any, **kwargs: Any) -> Any:
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        result = call(*args, **kwargs)
    assert [str(w.message) for w in caught] == []
    return result


@pytest.mark.parametrize("options", [{}, {"observe_energy": True}, {"hold_actions": True},
                                     {"render_mode": "rgb_array"}, {"max_steps": 50}])
def test_gymnasiums_checker_passes_without_warnings(options: dict[str, Any],
                                                    monkeypatch: pytest.MonkeyPatch) -> None:
    # Through gymnasium.make, so the checker also builds the env in each render mode, "human"
    # included: SDL's dummy driver gives that window a display on a machine without a screen
    # (a newcomer's headless shell has no SDL_VIDEODRIVER; .ci/run's does).
    monkeypatch.setenv("SDL_VIDEODRIVER", "dummy")
    env = gymnasium.make(ENV_ID, task="c", **options).unwrapped
    no_warnings(check_env, env)


def replay_in_env(task: str, seed: int, *, hold: bool,
                  config: dict[str, Any] | None = None) -> None:
    """Play run_trial's trial (its choices, its EA stream) through the env."""
    env = PursuitEnv({**CLOSE, **(config or {})}, task=task, hold_actions=hold)
    obs, info = env.reset(seed=seed)
    params, rewards = env.params, env.config.learning
    policy = Chooser(seed)
    escape = make_escape_strategy(env.task.escape, params)
    result = run_trial(params, policy, escape, ea_stream(seeding.np_random(seed)[0]),
                       record=True)
    traj = result.trajectory
    assert traj is not None
    choices = iter(policy.choices)
    action = t = 0
    terminated = truncated = False
    while not (terminated or truncated):
        if hold or info["ca_must_select"]:
            inputs, action = next(choices)
            assert inputs == tuple(int(i) for i in np.flatnonzero(obs)), t
        obs, reward, terminated, truncated, info = env.step(action)
        n = info["world_steps"]
        assert n >= 1 and (hold or n == 1)
        t += n
        events = [e for step in traj.events[t - n : t] for e in step]
        assert info["events"] == tuple(EVENT_NAMES[e] for e in events), t
        assert reward == sum(rewards.positive_reward if e.positive else rewards.negative_reward
                             for e in events)
        assert info["wall_touches"] == sum(traj.wall_touches[t - n : t])
        assert (info["steps"], info["energy"]) == (t, traj.energy[t])
        assert info["ca_position"] == (traj.ca_x[t], traj.ca_y[t]), t
        assert info["ea_position"] == (traj.ea_x[t], traj.ea_y[t]), t
        assert info["ca_action"] == traj.ca_action[t - 1]
    assert next(choices, None) is None
    assert (terminated, truncated, t) == (result.success, not result.success, result.steps)
    assert env._trial.result() == dataclasses.replace(result, trajectory=None)
    # run_trial's default (segment) loop ends the same way.
    again = run_trial(params, Chooser(seed), escape, ea_stream(seeding.np_random(seed)[0]))
    assert again == env._trial.result()


@pytest.mark.parametrize("task", ["a", "b", "c"])
@pytest.mark.parametrize("seed", [0, 1, 2])
@pytest.mark.parametrize("hold", [False, True])
def test_env_plays_run_trials_trial(task: str, seed: int, hold: bool) -> None:
    replay_in_env(task, seed, hold=hold)


READINGS = {"sim.sensor_layout": "walls8", "sim.flee_mode": "all17",
            "sim.random_redraw": "every_step"}


@pytest.mark.parametrize("task", ["b", "c"])
@pytest.mark.parametrize("hold", [False, True])
def test_env_plays_run_trials_trial_in_other_readings(task: str, hold: bool) -> None:
    replay_in_env(task, 4, hold=hold, config=READINGS)
    env = PursuitEnv(READINGS)
    assert env.state_names == layout_state_names(env.params) != PursuitEnv().state_names


def test_a_replayed_trial_has_every_kind_of_event() -> None:
    """The replays above are not vacuous: across them every event happens."""
    seen = set()
    for task in "abc":
        for seed in range(3):
            env = PursuitEnv(CLOSE, task=task)
            escape = make_escape_strategy(env.task.escape, env.params)
            result = run_trial(env.params, Chooser(seed), escape, random.Random(seed))
            seen |= {e for _, e in result.events}
    assert seen == set(Event)


WORLDS = [
    WorldParams(ea_start=(250.0, 250.0), e_ca0=900.0),
    WorldParams(arena_size=160.0, ca_start=(40.0, 80.0), ea_start=(120.0, 80.0), vr=60.0,
                e_ca0=700.0, hold_limit=3, e_run=2.5, e_wall=0.75),
    WorldParams(arena_size=200.0, ca_start=(60.0, 100.0), ea_start=(140.0, 100.0), vr=90.0,
                e_ca0=600.0, hold_limit=0, reward_detect=False, reward_wall_touch=False),
    # The other readings: sensor layouts, the fleeing EA's 17 actions, a random EA that
    # redraws at every step (a hold limit of one step).
    WorldParams(ea_start=(250.0, 250.0), e_ca0=700.0, sensor_layout="walls8",
                flee_mode="all17", random_redraw="every_step"),
    WorldParams(arena_size=200.0, ca_start=(60.0, 100.0), ea_start=(140.0, 100.0), vr=90.0,
                e_ca0=600.0, sensor_layout="other_split_walls8", hold_limit=1),
]


@pytest.mark.parametrize("world", range(len(WORLDS)))
@pytest.mark.parametrize("task", ["static", "flee", "random", None])
def test_kernel_trial_plays_the_oracles_trial(world: int, task: str | None) -> None:
    """TrialStepper (the kernel, raw Chipmunk calls) against the oracle (pymunk's API, every
    step plain), float for float, with actions changing at any step; task None: the caller
    plays the EA."""
    params = WORLDS[world]
    for seed in range(3):
        escape = make_escape_strategy(task, params) if task else None
        fast = TrialStepper(params, escape, random.Random(seed))
        plain = PlainTrial(params, escape, random.Random(seed))
        moves = random.Random(100 + seed)
        ca = ea = 0
        while not plain.done:
            assert (fast.ca_must_select, fast.ea_must_select) == (plain.ca_must_select,
                                                                  plain.ea_must_select)
            if moves.random() < 0.1:
                ca = moves.randrange(N_ACTIONS)
            if moves.random() < 0.1:
                ea = moves.randrange(N_ACTIONS)
            step = plain.step(ca, None if task else ea)
            got = fast.step(ca, None if task else ea)
            assert dataclasses.astuple(got) == dataclasses.astuple(step)
            assert (fast.ca_position, fast.ea_position) == (plain.ca_position,
                                                            plain.ea_position)
        assert fast.result() == plain.result()
        with pytest.raises(RuntimeError, match="reset"):
            fast.step(0)


@pytest.mark.parametrize("world", range(len(WORLDS)))
@pytest.mark.parametrize("task", ["static", "flee", "random"])
@pytest.mark.parametrize("segments", [False, True])
def test_held_actions_play_the_oracles_trial(world: int, task: str, segments: bool) -> None:
    """``advance`` (held until the rule asks, in segments or not) against the oracle stepped
    with the same held actions: the same events in order, positions and results."""
    params = WORLDS[world]
    for seed in range(3):
        escape = make_escape_strategy(task, params)
        held = TrialStepper(params, escape, random.Random(seed), segments=segments)
        plain = PlainTrial(params, escape, random.Random(seed))
        moves = random.Random(100 + seed)
        while not plain.done:
            assert held.steps == plain.steps and held.ca_must_select
            assert held.ca_inputs == plain.ca_inputs and held.energy == plain.energy
            ca = moves.randrange(N_ACTIONS)
            events = held.advance(ca)
            played: list[Event] = []
            while True:
                played.extend(plain.step(ca).events)
                if plain.done or plain.ca_must_select:
                    break
            assert events == tuple(played)
            assert (held.ca_position, held.ea_position) == (plain.ca_position,
                                                            plain.ea_position)
        assert held.result() == plain.result() and held.done


def rollout(env: PursuitEnv, seed: int | None, actions: random.Random) -> list[Any]:
    obs, info = env.reset(seed=seed)
    out: list[Any] = [(obs.tolist(), info)]
    done = False
    while not done:
        obs, reward, terminated, truncated, info = env.step(actions.randrange(N_ACTIONS))
        out.append((obs.tolist(), reward, terminated, truncated, info))
        done = terminated or truncated
    return out


@pytest.mark.parametrize("hold", [False, True])
def test_same_seed_same_actions_same_episode(hold: bool) -> None:
    one, two = (PursuitEnv(CLOSE, task="c", hold_actions=hold) for _ in range(2))
    first = rollout(one, 7, random.Random(1))
    assert rollout(two, 7, random.Random(1)) == first
    # reset(seed=s) replays the episode after others; other seeds move the EA otherwise.
    rollout(one, None, random.Random(1))
    assert rollout(one, 7, random.Random(1)) == first
    other = rollout(one, 8, random.Random(1))
    assert [s[-1]["ea_position"] for s in other] != [s[-1]["ea_position"] for s in first]


def test_config_from_a_toml_file_a_mapping_and_task(tmp_path: Path) -> None:
    path = tmp_path / "world.toml"
    path.write_text('[sim]\nvr = 100.0\n[experiment]\ntask = "c"\n')
    assert (PursuitEnv(path).params.vr, PursuitEnv(str(path)).task) == (100.0, "c")
    assert PursuitEnv(path, task="b").task == "b"
    env = PursuitEnv({"sim": {"vr": 90.0}, "sim.e_run": 2.0})
    assert (env.params.vr, env.params.e_run, env.task) == (90.0, 2.0, "a")
    with pytest.raises(ValueError, match="sim.vrr"):
        PursuitEnv({"sim.vrr": 1.0})
    with pytest.raises(ValueError, match="experiment.task"):
        PursuitEnv(task="d")
    with pytest.raises(TypeError, match="config"):
        PursuitEnv(3)  # type: ignore[arg-type]


def walk_to_detect(env: PursuitEnv) -> tuple[float, dict[str, Any]]:
    """Walk the CA east from (150, 250) until the EA at (350, 250) is within Vr (140)."""
    env.reset(seed=0)
    for _ in range(59):
        _, reward, _, _, info = env.step(WALK_E)
        assert reward == 0.0 and info["events"] == ()
    _, reward, _, _, info = env.step(WALK_E)
    return reward, info


def test_rewards_are_the_configured_values_without_decay() -> None:
    reward, info = walk_to_detect(PursuitEnv({"learning": {"positive_reward": 2.0,
                                                           "reward_decay": 0.5}}))
    assert (reward, info["events"], info["ca_position"]) == (2.0, ("detect",), (210.0, 250.0))
    reward, info = walk_to_detect(PursuitEnv({"sim.reward_detect": False}))
    assert (reward, info["events"], info["visible"]) == (0.0, (), True)
    env = PursuitEnv({"learning.negative_reward": -1.5, "sim.ca_start": [7.0, 250.0]})
    env.reset(seed=0)
    env.step(RUN_W)  # to x = 5: touching the west wall, no contact yet
    _, reward, _, _, info = env.step(RUN_W)  # pressed into it
    assert (reward, info["events"], info["wall_touches"]) == (-1.5, ("wall_touch",), 1)
    assert info["energy"] == 2000.0 - 3.0 - 3.0 - 3.0  # running twice, E_- for the contact


def test_capture_terminates_and_energy_or_max_steps_truncates() -> None:
    env = PursuitEnv({"sim.ea_start": [170.0, 250.0]})
    env.reset(seed=0)
    for _ in range(5):  # to 10 apart: touching, no contact yet
        assert env.step(RUN_E)[2:4] == (False, False)
    _, reward, terminated, truncated, info = env.step(RUN_E)
    assert (terminated, truncated, info["events"], reward) == (True, False, ("capture",), 5.0)
    with pytest.raises(RuntimeError, match="reset"):
        env.step(0)
    env = PursuitEnv({"sim.e_ca0": 10.0})
    env.reset(seed=0)
    results = [env.step(0)[2:4] for _ in range(10)]
    assert results == [(False, False)] * 9 + [(False, True)]
    env = PursuitEnv(max_steps=5, hold_actions=True)
    env.reset(seed=0)
    _, _, terminated, truncated, info = env.step(0)  # holds: inputs never change
    assert (terminated, truncated, info["world_steps"], info["steps"]) == (False, True, 5, 5)


def test_hold_actions_hold_until_the_inputs_change_or_the_hold_limit() -> None:
    env = PursuitEnv({"sim.hold_limit": 20}, hold_actions=True)
    env.reset(seed=0)
    _, _, _, _, info = env.step(0)
    assert (info["world_steps"], info["steps"], info["energy"]) == (20, 20, 1980.0)
    _, reward, _, _, info = env.step(WALK_E)  # 60 steps to detect, the hold limit first
    assert (info["world_steps"], reward) == (20, 0.0)
    env.step(WALK_E)
    _, reward, _, _, info = env.step(WALK_E)
    assert (info["world_steps"], info["events"], reward) == (20, ("detect",), 5.0)


def test_energy_observation_and_bad_arguments() -> None:
    env = PursuitEnv(observe_energy=True)
    obs, _ = env.reset(seed=0)
    assert obs["energy"].tolist() == [2000.0] and obs["inputs"].shape == (25,)
    obs, _, _, _, info = env.step(np.int64(RUN_E))
    assert obs["energy"].tolist() == [info["energy"]] == [1997.0]
    with pytest.raises(ValueError, match="action"):
        env.step(17)
    with pytest.raises(TypeError):
        env.step(1.5)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="render_mode = 'ansi'"):
        PursuitEnv(render_mode="ansi")
    with pytest.raises(ValueError, match="max_steps"):
        PursuitEnv(max_steps=0)
    with pytest.warns(UserWarning, match="render_mode"):
        assert PursuitEnv().render() is None


def color_at(frame: np.ndarray | None, x: float, y: float,
             arena: float = 500.0) -> tuple[int, ...]:
    assert frame is not None
    return tuple(int(c) for c in frame[int(arena - y), int(x)])


def test_rgb_array_frames_show_the_agents_where_they_are() -> None:
    env = PursuitEnv(task="a", render_mode="rgb_array")
    _, info = env.reset(seed=0)
    frame = env.render()
    assert frame is not None and frame.dtype == np.uint8 and frame.shape == (560, 500, 3)
    assert color_at(frame, *info["ca_position"]) == CA_COLOR
    assert color_at(frame, *info["ea_position"]) == EA_COLOR
    for _ in range(30):
        _, _, _, _, info = env.step(RUN_E)
    later = env.render()
    assert color_at(later, *info["ca_position"]) == CA_COLOR == color_at(later, 210.0, 250.0)
    assert color_at(later, 150.0, 250.0) != CA_COLOR  # it has left the start (a trail there)
    assert not np.shares_memory(frame, later)


def test_record_video_writes_an_mp4_with_a_frame_per_step(tmp_path: Path) -> None:
    pytest.importorskip("moviepy")
    import imageio_ffmpeg

    env = PursuitEnv({"sim.e_ca0": 40.0}, task="b", render_mode="rgb_array")
    folder = tmp_path / "videos"
    recorder = gymnasium.wrappers.RecordVideo(env, str(folder), disable_logger=True,
                                              episode_trigger=lambda episode: episode == 0)
    recorder.reset(seed=0)
    steps = 0
    while True:
        _, _, terminated, truncated, _ = recorder.step(0)  # stay: 40 steps of energy
        steps += 1
        if terminated or truncated:
            break
    recorder.close()
    (video,) = folder.glob("*.mp4")
    frames, _ = imageio_ffmpeg.count_frames_and_secs(str(video))
    assert (steps, frames) == (40, steps + 1)


@pytest.mark.parametrize("code", [
    "import gymnasium; env = gymnasium.make('experiments.envs:pursuit-bn/Pursuit-v0', task='b')",
    "import gymnasium, experiments.envs; env = gymnasium.make('pursuit-bn/Pursuit-v0', task='b')",
])
def test_gymnasium_make_finds_the_env(code: str) -> None:
    check = "; env.reset(seed=0); print(env.spec.id, env.unwrapped.task, env.step(3)[4]['steps'])"
    out = subprocess.run([sys.executable, "-c", code + check], cwd=ROOT, capture_output=True,
                         text=True, env={**os.environ, "PYTHONPATH": str(ROOT)}, check=True)
    assert out.stdout.split() == ["pursuit-bn/Pursuit-v0", "b", "1"]


def test_gymnasiums_vector_env_steps_seeded_copies() -> None:
    def play() -> list[Any]:
        envs = gymnasium.make_vec(ENV_ID, num_envs=2, vectorization_mode="sync", task="c",
                                  hold_actions=True)
        envs.action_space.seed(0)
        obs, info = envs.reset(seed=5)
        out = [obs.tolist()]
        for _ in range(30):
            obs, reward, _, _, info = envs.step(envs.action_space.sample())
            out.append((obs.tolist(), reward.tolist(), info["steps"].tolist()))
        envs.close()
        return out

    first = play()
    assert play() == first and first[-1][2][0] != first[-1][2][1]
