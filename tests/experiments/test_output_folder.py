"""The output folder (issue 11): only this program's temporaries are removed, in the folder
and in its figures/ (items 2, 8); one command at a time, the refusal naming the holder in one
line (item 5, with a real second process); a place that cannot be written is refused before
anything is computed (item 6); a complete run is not run again (item 9); and a folder of
another config is refused before anything runs (item 10)."""

from __future__ import annotations

import os
import subprocess
import time
from pathlib import Path

import pytest
from experiments_helpers import command, start

import sim.kernel
from experiments.cli.parser import main

TINY = ["--trials", "6", "--set", "sim.e_ca0=20", "--quiet"]
OURS = ".pursuit-bn-a-ps-s0-0123456789.k3j_9x0a.tmp"  # as atomic_folder names its temporary


def _sweep(out: Path) -> list[str]:
    return ["sweep", "--task", "a", "--method", "ps", "--sweep", "sim.vr=[140]", "--seeds", "1",
            "--workers", "1", *TINY, "--out", str(out)]


def test_only_this_programs_temporaries_are_removed(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "out"
    (out / ".cache.tmp").mkdir(parents=True)  # the user's
    (out / ".notes.abcdefgh.tmp").write_text("mine")
    (out / "figures").mkdir()
    (out / "figures" / ".draft.tmp").write_text("mine too")
    (out / OURS).mkdir()  # an interrupted run folder's
    (out / OURS / "trials.csv").write_text("trial\n")
    (out / "figures" / ".pursuit-bn-sweep_sim.vr.png.ab_cd123.tmp").write_bytes(b"")
    assert main(_sweep(out)) == 0
    assert capsys.readouterr().out.rstrip().endswith(" and 1 figure")  # one PNG, not "2"
    assert [p.name for p in (out / "figures").glob("*.png")] == ["sweep_sim.vr.png"]
    assert (out / ".cache.tmp").is_dir() and (out / ".notes.abcdefgh.tmp").exists()
    assert (out / "figures" / ".draft.tmp").read_text() == "mine too"
    assert not list(out.rglob(".pursuit-bn-*.tmp"))


def test_run_removes_a_killed_runs_temporaries_and_writes_none_of_its_own(
        tmp_path: Path) -> None:
    (tmp_path / OURS).mkdir()
    (tmp_path / "videos").mkdir()
    partial = ".a-ps-s0-0123456789-t0001.mp4.abcd_123.part"  # as renderers name theirs
    (tmp_path / "videos" / partial).write_bytes(b"")
    (tmp_path / "videos" / ".holiday.mp4.abcd_123.part").write_bytes(b"the user's")
    assert main(["run", *TINY, "--out", str(tmp_path)]) == 0
    assert not list(tmp_path.glob(".pursuit-bn-*.tmp"))
    assert [p.name for p in (tmp_path / "videos").iterdir()] == [".holiday.mp4.abcd_123.part"]
    assert not [p.name for p in tmp_path.iterdir() if p.name.startswith(".")]  # lock gone


@pytest.mark.slow
def test_a_second_command_on_a_held_folder_is_refused_in_one_line(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    first = start(command("run", "--trials", "100000", "--set", "sim.e_ca0=20", "--quiet",
                          "--out", str(tmp_path)),
                  stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        deadline = time.monotonic() + 60
        lock = tmp_path / ".pursuit-bn.lock"
        while not (lock.exists() and lock.read_text()):
            assert first.poll() is None and time.monotonic() < deadline
            time.sleep(0.02)
        before = sorted(p.name for p in tmp_path.iterdir())
        for argv in (["run", *TINY], _sweep(tmp_path)[:-2], ["report"]):
            where = [str(tmp_path)] if argv == ["report"] else ["--out", str(tmp_path)]
            assert main([*argv, *where]) == 2
            err = capsys.readouterr().err.strip()
            assert len(err.splitlines()) == 1, err
            assert f"is in use by pid {first.pid} (pursuit-bn run --trials 100000" in err, err
            assert "since 20" in err, err
        assert sorted(p.name for p in tmp_path.iterdir()) == before  # nothing written
        assert first.poll() is None  # and the first command goes on
    finally:
        first.terminate()
        first.wait(timeout=30)
    assert main(["run", *TINY, "--out", str(tmp_path)]) == 0  # free again


@pytest.mark.parametrize("command_argv", [
    ["run", *TINY], ["paper", "--seeds", "1", "--workers", "1", *TINY],
    ["sweep", "--sweep", "sim.vr=[140]", "--workers", "1", *TINY],
    ["structure", "--seeds", "1", "--workers", "1", *TINY],
])
@pytest.mark.parametrize("place", ["file", "under a file"])
def test_an_output_place_that_is_no_folder_is_refused_before_any_run(
        command_argv: list[str], place: str, tmp_path: Path,
        capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch) -> None:
    (tmp_path / "a-file").write_text("the user's")
    out = tmp_path / "a-file" if place == "file" else tmp_path / "a-file" / "sub"

    def no_trial(*args: object, **kwargs: object) -> None:
        raise AssertionError("a trial ran before the output place was checked")

    # Refused, not computed first: every trial is played by the kernel (in this process,
    # --workers 1), so none may start. (A wall-clock bound here flaked under load.)
    monkeypatch.setattr(sim.kernel.TrialKernel, "play", no_trial)
    assert main([*command_argv, "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "a file, not a folder" in err, err
    assert "Traceback" not in err
    assert (tmp_path / "a-file").read_text() == "the user's"


def test_a_figures_file_where_the_figures_go_is_refused_before_any_run(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    (tmp_path / "figures").write_text("the user's")
    assert main(["paper", "--seeds", "1", "--workers", "1", *TINY, "--out", str(tmp_path)]) == 2
    assert "figures is a file, not a folder" in capsys.readouterr().err
    assert not list(tmp_path.glob("[abc]-*"))


def test_config_toml_onto_a_folder_and_report_of_a_file_are_refused(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["config", "--toml", str(tmp_path)]) == 2
    assert "is a folder" in capsys.readouterr().err
    (tmp_path / "f").write_text("x")
    assert main(["config", "--toml", str(tmp_path / "f" / "c.toml")]) == 2
    assert "a file, not a folder" in capsys.readouterr().err
    assert main(["report", str(tmp_path / "f")]) == 2
    assert "is a file" in capsys.readouterr().err


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into read-only folders")
def test_a_read_only_folder_is_refused(tmp_path: Path,
                                       capsys: pytest.CaptureFixture[str]) -> None:
    tmp_path.chmod(0o500)
    try:
        assert main(["run", *TINY, "--out", str(tmp_path)]) == 2
        assert "cannot write there" in capsys.readouterr().err
    finally:
        tmp_path.chmod(0o700)


def test_a_complete_run_is_not_run_again(tmp_path: Path,
                                         capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["run", *TINY, "--out", str(tmp_path)]) == 0
    first = capsys.readouterr().out
    (folder,) = tmp_path.glob("a-ps-*")
    stamp = (folder / "timing.json").stat().st_mtime_ns
    assert main(["run", *TINY, "--out", str(tmp_path)]) == 0
    again = capsys.readouterr().out
    assert f"already complete: {folder} (not run again)" in again
    assert "wrote" not in again
    assert again.splitlines()[:-1] == first.splitlines()[:-1]  # the same summary
    assert (folder / "timing.json").stat().st_mtime_ns == stamp


def test_paper_refuses_a_folder_with_runs_of_another_config_before_running(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["run", *TINY, "--out", str(tmp_path)]) == 0  # trials 6
    before = sorted(p.name for p in tmp_path.iterdir())
    capsys.readouterr()
    assert main(["paper", "--seeds", "1", "--workers", "1", "--trials", "8", "--set",
                 "sim.e_ca0=20", "--quiet", "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "2 different configs" in err, err
    assert "experiment.trials" in err
    assert sorted(p.name for p in tmp_path.iterdir()) == before


@pytest.mark.parametrize("kind", ["symlink", "hardlink", "folder", "dangling"])
def test_a_lock_path_that_is_no_file_of_ours_is_refused_and_never_written(
        tmp_path: Path, capsys: pytest.CaptureFixture[str], kind: str) -> None:
    """The lock used to be opened through a link: the user's file was truncated."""
    out = tmp_path / "out"
    out.mkdir()
    target = tmp_path / "precious.txt"
    target.write_text("the user's")
    lock = out / ".pursuit-bn.lock"
    if kind == "symlink":
        lock.symlink_to(target)
    elif kind == "hardlink":
        os.link(target, lock)
    elif kind == "folder":
        lock.mkdir()
    else:
        lock.symlink_to(tmp_path / "nowhere")
    assert main(["run", "--task", "a", "--method", "ps", *TINY, "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and str(lock) in err and "remove it" in err, err
    assert target.read_text() == "the user's"
    assert not (tmp_path / "nowhere").exists()
    assert not list(out.glob("a-*"))


def test_a_study_journal_that_is_a_link_is_refused(tmp_path: Path,
                                                   capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "study"
    out.mkdir()
    target = tmp_path / "precious.txt"
    target.write_text("the user's")
    (out / "study.journal").symlink_to(target)
    space = tmp_path / "space.toml"
    space.write_text("[sim.vr]\nchoices = [100.0]\n")
    assert main(["tune", "--space", str(space), "--workers", "1", "--quiet", "--budget", "1",
                 *TINY, "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert "study.journal is a symbolic link" in err and len(err.splitlines()) == 1, err
    assert target.read_text() == "the user's"


def test_the_atomic_writers_replace_a_link_never_write_through_it(tmp_path: Path) -> None:
    from experiments.util.atomic import atomic_folder, write_atomic

    target = tmp_path / "precious.txt"
    target.write_text("the user's")
    link = tmp_path / "out" / "report.md"
    link.parent.mkdir()
    link.symlink_to(target)
    write_atomic(link, "ours\n")
    assert not link.is_symlink() and link.read_text() == "ours\n"
    assert target.read_text() == "the user's"
    folder_target = tmp_path / "theirs"
    folder_target.mkdir()
    run_link = tmp_path / "out" / "a-ps-s0-0123456789"
    run_link.symlink_to(folder_target)
    with pytest.raises(OSError), atomic_folder(run_link) as tmp:  # never taken as ours
        (tmp / "run.json").write_text("{}\n")
    assert list(folder_target.iterdir()) == []
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == [run_link.name, "report.md"]
