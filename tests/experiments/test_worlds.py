"""Worlds beyond the paper's square (issue 27) through the run: a run with obstacles and random
starts records, replays and renders identically; its trials.csv holds the starts; the new keys
at their defaults leave run.json and the config hash as they were."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import pytest

from experiments.cli.parser import main
from experiments.config import Config, build_config, load_config, to_record, toml_value
from experiments.run.trial_log import FIELDS, START_FIELDS
from sim.starts import trial_starts

ROOMS = ('[{kind = "segment", points = [[250, 0], [250, 200]], thickness = 6}, '
         '{kind = "segment", points = [[250, 300], [250, 500]], thickness = 6}, '
         '{kind = "segment", points = [[0, 250], [100, 250]], thickness = 6}, '
         '{kind = "segment", points = [[400, 250], [500, 250]], thickness = 6}, '
         '{kind = "polygon", points = [[200, 380], [230, 380], [215, 420]]}]')
WORLD = [f"sim.obstacles={ROOMS}", 'sim.starts="random"', "sim.start_distance=60",
         "sim.e_ca0=300", "experiment.trials=12"]
WORLD_SET = [arg for item in WORLD for arg in ("--set", item)]


def test_new_keys_at_their_defaults_are_not_recorded() -> None:
    sim = to_record(Config())["sim"]
    assert not {"obstacles", "starts", "start_distance"} & set(sim)


def test_obstacles_round_trip_through_the_record_and_toml() -> None:
    config = load_config(overrides=WORLD)
    record = to_record(config)
    assert record["sim"]["obstacles"][4] == {"kind": "polygon",
                                            "points": [[200.0, 380.0], [230.0, 380.0],
                                                       [215.0, 420.0]]}
    assert build_config(json.loads(json.dumps(record))) == config
    text = toml_value(record["sim"]["obstacles"])
    assert load_config(overrides=[f"sim.obstacles={text}"]).sim.obstacles == config.sim.obstacles


def _videos(folder: Path) -> dict[str, bytes]:
    return {v.name: v.read_bytes() for v in sorted(folder.glob("*.mp4"))}


@pytest.mark.slow
def test_a_rooms_run_with_random_starts_records_replays_and_renders_identically(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    trials = "3,last-failure"
    assert main(["run", "--task", "b", "--seed", "2", *WORLD_SET, "--out",
                 str(tmp_path / "r"), "--quiet", "--record", trials]) == 0
    (folder,) = (p for p in (tmp_path / "r").iterdir() if p.name != "videos")
    assert main(["run", "--task", "b", "--seed", "2", *WORLD_SET, "--out",
                 str(tmp_path / "plain"), "--quiet"]) == 0
    plain = tmp_path / "plain" / folder.name
    for name in sorted(p.name for p in plain.iterdir()):
        if name != "timing.json":
            assert (plain / name).read_bytes() == (folder / name).read_bytes(), name
    with open(folder / "trials.csv", newline="") as handle:
        rows = list(csv.DictReader(handle))
    assert tuple(rows[0]) == FIELDS + START_FIELDS
    params = load_config(overrides=WORLD).sim
    for row in rows:
        ca, ea = trial_starts(params, 2, int(row["trial"]))
        assert [float(row[k]) for k in START_FIELDS] == [*ca, *ea]
    assert len({row["ca_start_x"] for row in rows}) == len(rows)  # a new start every trial
    capsys.readouterr()
    assert main(["record", str(folder), "--trials", trials, "--out", str(tmp_path / "v"),
                 "--quiet"]) == 0
    from_folder = _videos(tmp_path / "v")
    assert len(from_folder) == 2 and from_folder == _videos(tmp_path / "r" / "videos")


def test_evaluation_episodes_draw_their_own_random_starts() -> None:
    import numpy as np

    from experiments.run.evaluation import evaluate

    config = load_config(overrides=[*WORLD, 'experiment.task="a"'])
    strengths = np.full((25, 17), 200.0)
    first = evaluate(config, 1, strengths, 3, seed=0)
    records = first.log.records()
    assert all(r.starts is not None for r in records)
    assert len({r.starts for r in records}) == 3
    assert evaluate(config, 1, strengths, 3, seed=0).log.records() == records
    assert evaluate(config, 1, strengths, 3, seed=1).log.records() != records


def test_environments_draw_random_starts_from_their_seed() -> None:
    import copy

    from experiments.envs import PursuitEnv

    env = PursuitEnv(load_config(overrides=WORLD), task="b")
    env.reset(seed=3)
    start = (env._trial.ca_position, env._trial.ea_position)
    env.step(3)
    twin = copy.deepcopy(env)  # a copy continues from the same starts
    assert twin._trial.ca_position == env._trial.ca_position
    env.reset(seed=3)
    assert (env._trial.ca_position, env._trial.ea_position) == start
    env.reset(seed=4)
    assert (env._trial.ca_position, env._trial.ea_position) != start
    assert start != ((150.0, 250.0), (350.0, 250.0))
