"""The scenario library (experiments/config/scenarios, docs/worlds.md): every shipped scenario is a
config file that loads, validates as a world and runs; an unknown name is refused naming the
known ones; the wheel and the sdist ship the files."""

from __future__ import annotations

import fnmatch
import json
import tomllib
from pathlib import Path

import pytest

from experiments.config import load_config, with_task
from experiments.config.scenarios import (
    describe_scenario,
    load_scenario,
    scenario_names,
    scenario_text,
)
from experiments.runner import run

ROOT = Path(__file__).resolve().parents[2]
FOLDER = ROOT / "experiments" / "config" / "scenarios"
#: The library issue 27 asks for: the paper's world, three obstacle worlds, four harder
#: settings of the paper's own, and a rung between `paper` and `rooms` (its layout, one room).
EXPECTED = {"paper", "corridor", "rooms", "cluttered", "literal-flee", "short-sight",
            "low-energy", "random-starts", "shared-room"}
#: Short trials (3 of at most 300 energy) with no shadow network: a scenario runs, quickly.
SHORT = ["experiment.trials=3", "experiment.shadow_bn=false", "sim.e_ca0=300"]


def test_the_library_holds_the_issues_scenarios_each_described() -> None:
    assert set(scenario_names()) == EXPECTED
    for name in scenario_names():
        text = describe_scenario(name)
        assert len(text) > 80 and "#" not in text, name


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_a_scenario_is_the_config_file_of_its_name(name: str) -> None:
    # --scenario NAME and --config experiments/config/scenarios/NAME.toml give one config.
    from_file = load_config(FOLDER / f"{name}.toml")
    assert load_config(base=load_scenario(name)) == from_file
    assert set(load_scenario(name)) <= {"sim"}  # world keys only


def test_paper_is_the_default_world_and_the_others_differ_from_it() -> None:
    assert load_scenario("paper") == {}
    paper = load_config().sim
    for name in sorted(EXPECTED - {"paper"}):
        assert load_config(base=load_scenario(name)).sim != paper, name


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_every_scenario_runs_ps_in_each_task(name: str) -> None:
    config = load_config(overrides=SHORT, base=load_scenario(name))
    for task in "abc":
        result = run(with_task(config, task), seed=1)
        assert [r.trial for r in result.records] == [1, 2, 3]


def test_the_literal_flee_speed_leaves_tasks_a_and_c_as_they_were() -> None:
    # docs/worlds.md: sim.flee_speed applies in every task but only task b (and c with
    # random_speed = "flee") uses it, so the ladder runs literal-flee in task b only.
    for task, same in (("a", True), ("c", True), ("b", False)):
        paper, fast = (with_task(load_config(overrides=SHORT, base=load_scenario(n)), task)
                       for n in ("paper", "literal-flee"))
        assert (run(paper, seed=0).records == run(fast, seed=0).records) == same, task


def test_an_unknown_scenario_is_refused_naming_the_known_ones() -> None:
    with pytest.raises(ValueError, match=r"unknown scenario 'room'; the scenarios are "
                                         r"cluttered, corridor, .*rooms, shared-room, short-sight"):
        load_scenario("room")
    with pytest.raises(ValueError, match="unknown scenario '../pyproject'"):
        scenario_text("../pyproject")


def test_the_wheel_and_the_sdist_ship_the_scenario_files() -> None:
    # Cheap stand-in for building them (CI builds and installs the wheel): the package-data
    # patterns take every scenario file, and MANIFEST.in includes them in the sdist.
    pyproject = tomllib.loads((ROOT / "pyproject.toml").read_text())
    patterns = pyproject["tool"]["setuptools"]["package-data"]["*"]
    manifest = (ROOT / "MANIFEST.in").read_text().splitlines()
    assert "recursive-include experiments *.toml" in manifest
    for file in FOLDER.glob("*.toml"):
        assert any(fnmatch.fnmatch(file.name, p) for p in patterns), file.name


def test_the_scenario_option_sits_below_config_files_and_set(tmp_path: Path) -> None:
    from experiments.cli.parser import main

    # short-sight sets sim.vr = 70; a config file's vr wins over it, --set over both.
    mine = tmp_path / "mine.toml"
    mine.write_text("[sim]\nvr = 90.0\n")
    for extra, vr in (([], 70.0), (["--config", str(mine)], 90.0),
                      (["--config", str(mine), "--set", "sim.vr=95.0"], 95.0)):
        out = tmp_path / f"out-{vr}"
        code = main(["run", "--scenario", "short-sight", *extra, "--trials", "2", "--set",
                     "sim.e_ca0=30.0", "--quiet", "--out", str(out)])
        assert code == 0
        (folder,) = out.glob("a-ps-s0-*")
        assert json.loads((folder / "run.json").read_text())["config"]["sim"]["vr"] == vr


def test_an_unknown_scenario_option_names_the_known_ones(capsys: pytest.CaptureFixture[str]
                                                         ) -> None:
    from experiments.cli.parser import main

    with pytest.raises(SystemExit):
        main(["config", "--scenario", "room"])
    assert "unknown scenario 'room'; the scenarios are cluttered" in capsys.readouterr().err


def test_the_environments_take_a_scenario_under_their_config() -> None:
    from experiments.envs import PursuitEnv
    from experiments.envs.parallel import PursuitParallelEnv

    assert PursuitEnv(scenario="short-sight").config.sim.vr == 70.0
    assert PursuitEnv({"sim": {"vr": 80.0}}, scenario="short-sight").config.sim.vr == 80.0
    rooms = PursuitParallelEnv(scenario="rooms", ea="agent").config.sim
    assert rooms == load_config(FOLDER / "rooms.toml").sim
    with pytest.raises(ValueError, match="already resolved"):
        PursuitEnv(load_config(), scenario="rooms")
