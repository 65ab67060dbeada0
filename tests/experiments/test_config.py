"""Config: TOML round trip, --set parsing, clear errors."""

from __future__ import annotations

import tomllib
from pathlib import Path

import pytest

from experiments.config import Config, build_config, load_config, parse_assignment, to_dict
from experiments.config.toml_text import describe_keys, to_toml
from learning import SampleRows


def test_toml_round_trip_of_a_changed_config() -> None:
    config = load_config(overrides=[
        "sim.vr=100", "sim.ca_start=[120, 260.5]", "sim.reward_detect=false",
        "learning.sample_rows=\"last_pair\"", "experiment.task=\"c\"",
        "experiment.method=\"ps+bn\"", "experiment.trials=600", "bayes.max_parents=3",
    ])
    assert config.experiment.improve_at == 300
    assert config.learning.sample_rows is SampleRows.LAST_PAIR
    assert build_config(tomllib.loads(to_toml(config))) == config
    assert load_config(base=to_dict(config)) == config


def test_default_toml_leaves_improve_at_to_follow_the_trials(tmp_path: Path) -> None:
    path = tmp_path / "c.toml"
    path.write_text(to_toml())
    config = load_config(path, ["experiment.trials=300"])
    assert config.experiment.improve_at == 150
    assert load_config(path) == Config()


def test_parse_assignment_reads_toml_values() -> None:
    assert parse_assignment("sim.flee_weights=[3, 1, 1]") == ("sim.flee_weights", [3, 1, 1])
    assert parse_assignment("sim.reward_capture=true") == ("sim.reward_capture", True)


@pytest.mark.parametrize(
    ("assignment", "match"),
    [
        ("sim.nope=1", "unknown key 'sim.nope'"),
        ("nope.vr=1", "unknown key"),
        ("sim.vr", "expected KEY=VALUE"),
        ("sim.vr=abc", "not a TOML value"),
        ("sim.vr=\"140\"", "sim.vr"),
        ("sim.hold_limit=2.5", "sim.hold_limit"),
        ("experiment.task=\"d\"", "experiment.task"),
        ("experiment.method=\"bn\"", "experiment.method"),
        ("experiment.trials=0", "experiment.trials"),
        ("experiment.improve_at=0", None),  # fine for ps
    ],
)
def test_bad_assignments_name_the_key(assignment: str, match: str | None) -> None:
    if match is None:
        load_config(overrides=[assignment])
        return
    with pytest.raises(ValueError, match=match):
        load_config(overrides=[assignment])


def test_improve_at_must_lie_inside_the_run_for_ps_bn() -> None:
    with pytest.raises(ValueError, match="experiment.improve_at"):
        load_config(overrides=["experiment.method=\"ps+bn\"", "experiment.trials=10",
                               "experiment.improve_at=10"])


def test_unknown_keys_in_a_file_are_refused(tmp_path: Path) -> None:
    path = tmp_path / "c.toml"
    path.write_text("[sim]\nvrr = 3\n")
    with pytest.raises(ValueError, match=r"unknown key 'sim.vrr'; did you mean sim.vr\?"):
        load_config(path)
    path.write_text("[simulation]\nvr = 3\n")
    with pytest.raises(ValueError, match="unknown section"):
        load_config(path)


#: Every key, written out by hand (a key added or lost must show up here).
KEYS = {
    "sim": ["arena_size", "radius", "walk_speed", "run_speed", "vr", "near_fraction",
            "sensor_layout", "ca_start", "ea_start", "e_ca0", "e_run", "e_walk", "e_tired",
            "e_wall", "hold_limit", "reward_capture", "reward_detect", "reward_wall_touch",
            "detect_trigger", "wall_touch_trigger", "reward_lose_sight", "flee_mode",
            "flee_weights", "flee_speed", "random_redraw", "random_speed", "random_actions",
            "obstacles", "starts", "start_distance"],
    "learning": ["s_min", "s_max", "s0", "gamma", "c", "positive_reward", "negative_reward",
                 "r_im", "boost_p0", "reward_decay", "sample_rows", "alpha", "discount", "q0",
                 "temperature", "temperature_decay", "temperature_min", "boost_reference"],
    "bayes": ["max_parents", "tabu_length", "max_iter"],
    "experiment": ["task", "method", "trials", "improve_at", "shadow_bn"],
}


def test_every_key_is_described() -> None:
    rows = {key: (default, allowed, meaning) for key, default, allowed, meaning in
            describe_keys()}
    assert list(rows) == [f"{s}.{k}" for s, keys in KEYS.items() for k in keys]
    assert all(meaning and allowed for _, allowed, meaning in rows.values())
    assert rows["sim.vr"][:2] == ("140.0", "> 0")
    assert rows["sim.ca_start"][0] == "[150.0, 250.0]"
    assert rows["experiment.improve_at"][0] == "trials // 2"
    assert rows["learning.sample_rows"][0] == '"trial"'


def test_a_written_config_leaves_the_derived_improve_at_to_the_trials(
        tmp_path: Path) -> None:
    """config --toml F --set sim.vr=100 wrote improve_at = 1000, so run --config F
    --trials 600 was then refused."""
    from experiments.cli.parser import main

    path = tmp_path / "f.toml"
    assert main(["config", "--toml", str(path), "--set", "sim.vr=100"]) == 0
    assert "\n# improve_at = 1000  (unset: trials // 2)\n" in path.read_text()
    config = load_config(path, options={"experiment.trials": ("--trials 600", 600)})
    assert (config.sim.vr, config.experiment.split) == (100.0, 300)
    assert main(["config", "--toml", str(path), "--set", "experiment.improve_at=700"]) == 0
    assert "\nimprove_at = 700\n" in path.read_text()
