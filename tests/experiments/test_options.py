"""Where two places set one key, the value the user wrote wins over a default they did not
write, and two values the user wrote that disagree are refused (issue 11, item 1); a --set
value is exactly one TOML value (item 11); a sweep's repeated values are compared as values
(item 12); the library refuses an ``upto`` beyond the run (item 14); absurd sizes are refused
up front (further failures)."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import pytest

from experiments.cli.parser import main

SHORT = "[experiment]\ntrials = 100\n\n[sim]\ne_ca0 = 20\n"
QUICK = ["--seeds", "1", "--workers", "1", "--quiet"]


@pytest.fixture
def t100(tmp_path: Path) -> Path:
    path = tmp_path / "t100.toml"
    path.write_text(SHORT)
    return path


def _trials_of_runs(out: Path) -> set[int]:
    return {json.loads((d / "run.json").read_text())["config"]["experiment"]["trials"]
            for d in out.glob("[abc]-*")}


def test_paper_takes_the_trials_of_its_config_file_and_of_set(
        t100: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "paper"
    assert main(["paper", "--config", str(t100), *QUICK, "--out", str(out)]) == 0
    assert _trials_of_runs(out) == {100}
    assert all(len((d / "trials.csv").read_text().splitlines()) == 101
               for d in out.glob("[abc]-*"))
    capsys.readouterr()
    # --set gives the same config: every run is found complete.
    assert main(["paper", "--set", "experiment.trials=100", "--set", "sim.e_ca0=20", *QUICK,
                 "--out", str(out)]) == 0
    assert "0 runs done, 6 already complete" in capsys.readouterr().out


@pytest.mark.parametrize("command", ["paper", "sweep", "structure"])
def test_an_option_that_disagrees_with_set_is_refused(
        command: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "out"
    extra = ["--sweep", "sim.vr=[140]"] if command == "sweep" else []
    assert main([command, "--trials", "50", "--set", "experiment.trials=100", *extra, *QUICK,
                 "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "--trials 50" in err and "disagree" in err, err
    assert not out.exists()


@pytest.mark.parametrize("source", ["config", "set"])
def test_sweep_takes_the_trials_of_its_config_file_and_of_set(
        source: str, t100: Path, tmp_path: Path) -> None:
    out = tmp_path / "sweep"
    given = (["--config", str(t100)] if source == "config"
             else ["--set", "experiment.trials=100", "--set", "sim.e_ca0=20"])
    assert main(["sweep", "--task", "a", "--method", "ps", "--sweep", "sim.vr=[140]", *given,
                 *QUICK, "--out", str(out)]) == 0
    assert _trials_of_runs(out) == {100}
    with open(out / "sweep.csv", newline="") as handle:
        assert [r["trials"] for r in csv.DictReader(handle)] == ["100"]  # one set of 100


@pytest.mark.parametrize("source", ["config", "set"])
def test_structure_takes_the_trials_of_its_config_file_and_of_set(
        source: str, t100: Path, tmp_path: Path) -> None:
    out = tmp_path / "structure"
    given = (["--config", str(t100)] if source == "config"
             else ["--set", "experiment.trials=100", "--set", "sim.e_ca0=20"])
    assert main(["structure", "--task", "a", *given, *QUICK, "--out", str(out)]) == 0
    with open(out / "structure.csv", newline="") as handle:
        rows = {r["sample_rows"]: r for r in csv.DictReader(handle)}
    assert rows["trial"]["n_samples"] == "50"  # one row per trial up to improve_at = 100 // 2


def test_a_set_value_with_more_toml_lines_is_refused(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "out"
    assert main(["run", "--trials", "5", "--set", "sim.vr=100\n[sim]\nradius=1", "--quiet",
                 "--out", str(out)]) == 2
    assert "more than one TOML value" in capsys.readouterr().err
    assert main(["sweep", "--sweep", "sim.vr=[100]\n[sim]\nradius=1", *QUICK, "--trials",
                 "5", "--out", str(out)]) == 2
    assert "more than one TOML value" in capsys.readouterr().err
    assert not out.exists()


def test_sweep_values_that_are_equal_as_numbers_repeat(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "out"
    assert main(["sweep", "--sweep", "sim.vr=[100,100.0]", *QUICK, "--trials", "5",
                 "--out", str(out)]) == 2
    assert "the values repeat" in capsys.readouterr().err
    assert not out.exists()


def test_run_refuses_upto_beyond_the_runs_trials() -> None:
    from experiments.config import load_config
    from experiments.run.runner import run

    config = load_config(overrides=["experiment.trials=10"])
    with pytest.raises(ValueError, match=r"^upto = 12: must be an integer >= 1 and <= 10"):
        run(config, 0, upto=12)


@pytest.mark.parametrize(("argv", "match"), [
    (["run", "--trials", "1000000000000"],
     "experiment.trials = 1000000000000: must be an integer >= 1 and <= 10000000"),
    (["paper", "--seeds", "1000000000"], "--seeds 1000000000: must be an integer in"),
    (["paper", "--workers", "100000"], "--workers 100000: at most"),
])
def test_absurd_sizes_are_refused_at_once(argv: list[str], match: str, tmp_path: Path,
                                          capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "out"
    assert main([*argv, "--quiet", "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and match in err, err
    assert not out.exists()


def test_sweep_takes_the_task_and_method_the_user_wrote(tmp_path: Path) -> None:
    out = tmp_path / "out"
    assert main(["sweep", "--set", 'experiment.task="a"', "--set", 'experiment.method="ps"',
                 "--sweep", "sim.vr=[140]", "--trials", "5", "--set", "sim.e_ca0=20", *QUICK,
                 "--out", str(out)]) == 0
    assert sorted(p.name.split("-s0")[0] for p in out.glob("[abc]-*")) == ["a-ps"]
    config = tmp_path / "c.toml"
    config.write_text('[experiment]\ntask = "c"\n')
    assert main(["structure", "--config", str(config), "--trials", "10", "--set",
                 "sim.e_ca0=20", *QUICK, "--out", str(out)]) == 0
    with open(out / "structure.csv", newline="") as handle:
        assert {r["task"] for r in csv.DictReader(handle)} == {"c"}


@pytest.mark.parametrize(("argv", "match"), [
    (["sweep", "--task", "b", "--set", 'experiment.task="a"', "--sweep", "sim.vr=[140]"],
     "--task b and --set experiment.task=\"a\" disagree"),
    (["sweep", "--method", "ps+bn", "--set", 'experiment.method="ps"', "--sweep",
      "sim.vr=[140]"], "--method ps+bn and --set experiment.method=\"ps\" disagree"),
    (["paper", "--set", 'experiment.task="b"'], "paper runs every task"),
    (["structure", "--set", 'experiment.method="ps+bn"'], "structure compares"),
    (["structure", "--method", "q+bn"], "give one learner, e.g. --method q"),
    (["structure", "--method", "ps,q"], "structure compares"),
    (["structure", "--method", "nosuch:Learner"], "cannot import 'nosuch'"),
])
def test_a_task_or_method_the_command_cannot_take_is_refused(
        argv: list[str], match: str, tmp_path: Path,
        capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "out"
    assert main([*argv, *QUICK, "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and match in err, err
    assert not out.exists()


def test_several_config_files_merge_in_order(tmp_path: Path) -> None:
    """--config A --config B used to drop A entirely."""
    from experiments.config import load_config

    a, b = tmp_path / "a.toml", tmp_path / "b.toml"
    a.write_text("[sim]\nvr = 100.0\ne_run = 2.5\n")
    b.write_text("[sim]\nvr = 120.0\n")
    assert main(["config", "--config", str(a), "--config", str(b), "--toml",
                 str(tmp_path / "out.toml")]) == 0
    merged = load_config(tmp_path / "out.toml")
    assert (merged.sim.vr, merged.sim.e_run) == (120.0, 2.5)


@pytest.mark.parametrize(("argv", "message"), [
    (["run", "--set", "sim.vr=100", "--set", "sim.vr=120"],
     "--set sim.vr=100 and sim.vr=120 disagree"),
    (["sweep", "--trials", "20", "--sweep", "experiment.trials=[10,20]", *QUICK],
     "--sweep experiment.trials and --trials 20 both set experiment.trials"),
    (["paper", "--sample-rows", "trial", "--set", 'learning.sample_rows="episode_newest"',
      *QUICK], "--sample-rows trial and --set learning.sample_rows=\"episode_newest\" disagree"),
])
def test_two_values_the_user_wrote_for_one_key_are_refused(
        argv: list[str], message: str, tmp_path: Path,
        capsys: pytest.CaptureFixture[str]) -> None:
    assert main([*argv, "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and message in err, err
    assert not (tmp_path / "o").exists()


def test_the_same_set_twice_is_no_conflict() -> None:
    from experiments.config import load_config

    assert load_config(overrides=["sim.vr=100", "sim.vr=100.0"]).sim.vr == 100.0


def test_a_backend_names_its_arguments_and_the_command_line_its_options() -> None:
    """The library speaks of ``workers`` and ``scheduler``; the command line of ``--workers``
    and ``--scheduler``, as it always has."""
    from experiments.cli.options import UsageError, as_usage_error
    from experiments.execute.backends import open_backend
    from experiments.util.errors import ArgumentError

    with (pytest.raises(ValueError, match=r"^workers = 0: must be an integer >= 1$"),
          open_backend(0)):
        pass
    with (pytest.raises(UsageError, match=r"^--workers 0: must be an integer >= 1$"),
          as_usage_error(), open_backend(0)):
        pass
    with (pytest.raises(UsageError, match=r"^--scheduler tcp://h:1: cannot connect \(no\)$"),
          as_usage_error()):
        raise ArgumentError("scheduler", "tcp://h:1", "cannot connect (no)")
