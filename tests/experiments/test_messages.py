"""Nothing the user gave is dropped without a word, and every refusal is one line naming the
value and what to do (issue 25, items 11, 12, 16 and 17's config part)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from experiments.cli.parser import main
from experiments.config import build_config, load_config, to_dict

QUICK = ["--seeds", "1", "--workers", "1", "--quiet", "--trials", "6", "--set",
         "sim.e_ca0=40"]


def _one_line(capsys: pytest.CaptureFixture[str]) -> str:
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1, err
    return err


@pytest.mark.parametrize(("argv", "message"), [
    (["structure", "--set", 'learning.sample_rows="trial"'], "--set learning.sample_rows"),
    (["structure", "--set", "experiment.shadow_bn=false"], "--set experiment.shadow_bn"),
    (["structure", "--trials", "1", "--seeds", "1"], "--trials 1: structure learns"),
    (["bn", "missing.csv"], "--missing drop to drop the rows"),
    (["bn", "allmissing.csv", "--missing", "drop"], "--missing drop leaves none"),
    (["bn", "missing.csv", "--max-states", "-1"], "--max-states -1: must be an integer >= 1"),
])
def test_a_value_a_command_cannot_use_is_refused_in_one_line(
        argv: list[str], message: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
        capsys: pytest.CaptureFixture[str]) -> None:
    monkeypatch.chdir(tmp_path)
    Path("missing.csv").write_text("x,y\n1,\n0,1\n")
    Path("allmissing.csv").write_text("x,y\n1,\n0,\n")
    assert main([*argv, "--out", str(tmp_path / "o")]) == 2
    err = _one_line(capsys)
    assert message in err and "(None)" not in err and 'missing="' not in err, err
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize("command", [["run"], ["paper"], ["bn", "x.csv"], ["tune", "--space",
                                                                          "s.toml"]])
def test_an_empty_out_is_refused(command: list[str], tmp_path: Path,
                                 monkeypatch: pytest.MonkeyPatch,
                                 capsys: pytest.CaptureFixture[str]) -> None:
    """--out "" used to mean the current folder without a word."""
    monkeypatch.chdir(tmp_path)
    with pytest.raises(SystemExit) as exit_:
        main([*command, "--out", ""])
    assert exit_.value.code == 2
    assert "argument --out: '' is an empty path" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []


def test_a_config_files_task_paper_cannot_use_is_named(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    config = tmp_path / "c.toml"
    config.write_text('[experiment]\ntask = "b"\n')
    assert main(["paper", "--config", str(config), *QUICK, "--out", str(tmp_path / "o")]) == 0
    err = capsys.readouterr().err
    assert f"note: experiment.task = 'b' of {config} is not used: paper runs every task" in err


def test_paper_videos_names_a_task_without_a_success(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["paper", "--videos", *QUICK[:-1], "sim.e_ca0=10", "--out",
                 str(tmp_path)]) == 0
    err = capsys.readouterr().err
    for task in "abc":
        assert f"no video of task {task}, ps: none of its runs has a successful trial" in err


def test_numpy_numbers_are_config_values() -> None:
    """np.float32 and np.int64 were refused as "not a number"."""
    config = build_config({"sim": {"vr": np.float32(120.0), "hold_limit": np.int64(7)},
                           "experiment": {"trials": np.int64(50)}})
    assert (config.sim.vr, config.sim.hold_limit, config.experiment.trials) == (120.0, 7, 50)
    plain = to_dict(config)
    assert type(plain["sim"]["hold_limit"]) is int and type(plain["sim"]["vr"]) is float
    assert load_config(base={"sim": {"vr": np.float64(100)}}).sim.vr == 100.0
    with pytest.raises(ValueError, match="sim.vr = True: must be a number"):
        build_config({"sim": {"vr": np.True_}})


def test_bayes_max_parents_can_be_unset_in_a_file(tmp_path: Path) -> None:
    path = tmp_path / "c.toml"
    path.write_text('[bayes]\nmax_parents = "unset"\n')
    assert load_config(path).bayes.max_parents is None
    assert load_config(overrides=['bayes.max_parents=""']).bayes.max_parents is None


def test_config_files_with_a_bom_or_a_key_outside_a_table(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bom = tmp_path / "bom.toml"
    bom.write_bytes(b"\xef\xbb\xbf[sim]\nvr = 100\n")  # as some editors save UTF-8
    assert load_config(bom).sim.vr == 100.0
    top = tmp_path / "top.toml"
    top.write_text("vr = 100\n")
    assert main(["config", "--config", str(top)]) == 2
    err = _one_line(capsys)
    assert "vr = 100 is a key outside any table" in err and "did you mean sim.vr?" in err
    assert "section" not in err.split("[section]")[1], err


def test_run_record_names_its_own_option_and_a_dangling_out(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["run", "--record", "999", "--trials", "10", "--out", str(tmp_path / "o")]) == 2
    assert "--record '999': trial 999 is outside 1..10" in _one_line(capsys)
    dangling = tmp_path / "link"
    dangling.symlink_to(tmp_path / "nowhere")
    assert main(["run", *QUICK[4:], "--out", str(dangling)]) == 2
    assert f"--out {dangling} is a symbolic link to {tmp_path / 'nowhere'}, which does not " \
        "exist" in _one_line(capsys)


def test_a_full_disk_names_the_file(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                    capsys: pytest.CaptureFixture[str]) -> None:
    import errno

    def full(self: Path, *args: object, **kwargs: object) -> int:
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(Path, "write_text", full)
    assert main(["config", "--toml", str(tmp_path / "c.toml")]) == 1
    err = _one_line(capsys)
    assert f"{tmp_path / 'c.toml'}: No space left on device while writing; free some " \
        "space" in err, err
    assert list(tmp_path.iterdir()) == []
