"""`pursuit-bn evaluate`: a frozen strength table acts greedily or by roulette and learns
nothing; a planted table that runs east catches the static EA in every episode; the command's
files and refusals."""

from __future__ import annotations

import csv
import json
import random
from collections import Counter
from pathlib import Path

import imageio.v2 as imageio
import pytest

from experiments.cli.parser import main
from experiments.commands.evaluate import format_evaluation
from experiments.config import load_config
from experiments.run.evaluation import evaluate, frozen_learner
from experiments.store.manifest import write_manifest
from renderers import frame_count
from sim import ACTION_NAMES, N_ACTIONS, N_STATES, STATE_NAMES, Event


def _table(value: float = 1.0) -> list[list[float]]:
    return [[value] * N_ACTIONS for _ in range(N_STATES)]


def test_greedy_takes_the_strongest_pair_of_the_inputs_first_on_ties() -> None:
    table = _table()
    table[3][5] = 9.0
    table[7][2] = 9.0  # a tie with (3, 5): the first input wins
    table[7][16] = 8.0
    policy = frozen_learner(load_config(), table, "greedy", random.Random(0))
    assert policy.select((7,)) == 2
    assert policy.select((3, 7)) == 5
    assert policy.select((0,)) == 0  # all equal: the first action
    policy.reward((Event.CAPTURE, Event.WALL_TOUCH))
    assert policy.value_table().tolist() == table  # nothing learned


def test_roulette_selects_in_proportion_to_strength() -> None:
    table = _table()
    table[1][4], table[2][9] = 100.0, 300.0
    policy = frozen_learner(load_config(), table, "roulette", random.Random(5))
    counts = Counter(policy.select((1, 2)) for _ in range(8000))
    assert counts[9] / 8000 == pytest.approx(300 / 432, abs=0.02)  # 32 pairs of strength 1
    assert policy.value_table().tolist() == table


def test_a_q_learner_is_evaluated_on_its_own_table() -> None:
    table = _table(0.0)
    table[24][ACTION_NAMES.index("run_E")] = 1.0
    config = load_config(overrides=['experiment.method="q"'])
    assert frozen_learner(config, table, "greedy", random.Random(0)).select((24,)) == \
        ACTION_NAMES.index("run_E")


def test_a_planted_table_that_runs_east_catches_the_static_ea_every_time() -> None:
    # The CA starts 200 west of the EA, out of sight: "nothing", then the EA far or near E.
    table = _table()
    run_e = ACTION_NAMES.index("run_E")
    for state in ("nothing", "other_far_E", "other_near_E"):
        table[STATE_NAMES.index(state)][run_e] = 1000.0
    config = load_config(overrides=['sim.sensor_layout="split"'])  # STATE_NAMES' layout
    ev = evaluate(config, 0, table, 5)
    assert [e.success for e in ev.episodes] == [True] * 5
    # 190 units between the bodies' edges at 2 units a step: 95 steps, and a last one that
    # touches.
    assert {e.steps for e in ev.episodes} == {96}
    assert ev.success.mean == 1.0 and ev.success.low is not None and ev.success.low < 1.0
    assert (ev.steps_all.low, ev.steps_all.high) == (96.0, 96.0)
    # One trajectory five times: the interval is that of one (n=1), and the text says so.
    assert (ev.n_distinct, ev.one_trajectory, ev.success.n) == (1, True, 1)
    assert ev.success.low == pytest.approx(0.2065, abs=1e-4)  # Wilson 95%, 1 of 1
    text = format_evaluation(ev, "run")
    assert "5 episodes, 1 distinct" in text and "the success is that of one trajectory" in text
    for state in ("nothing", "other_far_E", "other_near_E"):
        table[STATE_NAMES.index(state)][run_e] = 10.0
    assert evaluate(config, 0, table, 5).episodes == ev.episodes  # greedy: still the same
    roulette = evaluate(config, 0, table, 5, mode="roulette")
    assert len({e.steps for e in roulette.episodes}) > 1  # now other actions are drawn
    assert roulette.n_distinct > 1 and not roulette.one_trajectory
    assert roulette.success.n == 5
    assert "one trajectory" not in format_evaluation(roulette, "run")


def test_evaluate_writes_its_files_from_a_run_folder(tmp_path: Path,
                                                     capsys: pytest.CaptureFixture[str]
                                                     ) -> None:
    assert main(["run", "--task", "c", "--trials", "10", "--set", "sim.e_ca0=150", "--set",
                 "sim.ca_start=[300,250]", "--out", str(tmp_path), "--quiet"]) == 0
    (folder,) = tmp_path.iterdir()
    strengths = (folder / "strengths.csv").read_bytes()
    argv = ["evaluate", str(folder), "--episodes", "12", "--policy", "roulette", "--out",
            str(tmp_path / "ev"), "--quiet"]
    assert main([*argv, "--record", "1"]) == 0
    assert "success rate" in capsys.readouterr().out
    stem = tmp_path / "ev" / f"{folder.name}-roulette-e0-n12"
    with open(f"{stem}.csv", newline="") as handle:
        rows = list(csv.DictReader(handle))
    assert [int(r["episode"]) for r in rows] == list(range(1, 13))
    summary = json.loads(Path(f"{stem}.json").read_text())
    assert summary["success_rate"]["mean"] == sum(r["success"] == "1" for r in rows) / 12
    assert summary["run"] == folder.name and summary["policy"] == "roulette"
    assert summary["distinct_episodes"] == len({tuple(r[k] for k in r if k != "episode")
                                                for r in rows})
    with imageio.get_reader(f"{stem}-ep0001.mp4") as reader:
        assert reader.count_frames() == frame_count(int(rows[0]["steps"]), 1)
    assert (folder / "strengths.csv").read_bytes() == strengths
    before = Path(f"{stem}.csv").read_bytes()
    assert main(argv) == 0
    assert Path(f"{stem}.csv").read_bytes() == before  # same seed, same episodes


@pytest.mark.parametrize(("extra", "message"), [
    (["--episodes", "0"], "--episodes 0"),
    (["--record", "5", "--episodes", "2"], "--record 5"),
    (["--seed", "-1"], "--seed -1"),
])
def test_evaluate_refuses_bad_options(tmp_path: Path, extra: list[str], message: str,
                                      capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["run", "--trials", "2", "--set", "sim.e_ca0=100", "--out", str(tmp_path),
                 "--quiet"]) == 0
    (folder,) = tmp_path.iterdir()
    assert main(["evaluate", str(folder), "--out", str(tmp_path / "ev"), *extra]) == 2
    assert message in capsys.readouterr().err
    (folder / "strengths.csv").write_text("state,stay\nnothing,1\n")
    write_manifest(folder)  # consistent, but no strength table
    assert main(["evaluate", str(folder), "--out", str(tmp_path / "ev")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "not a strength table" in err
    assert main(["evaluate", str(tmp_path), "--out", str(tmp_path / "ev")]) == 2
    assert "not a run folder" in capsys.readouterr().err
    assert not (tmp_path / "ev").exists()
