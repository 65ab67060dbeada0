"""Every command that writes into a folder holds it, and every reader of a run folder checks
it as ``report`` does (issue 25, items 3 and 4): ``evaluate``, ``record`` and ``bn`` are refused
on a folder another command holds; an edited file, a deleted manifest or a folder whose name
disagrees with its run.json is refused in one line by ``evaluate``, ``record`` and ``report``."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from experiments.cli.parser import main
from experiments.store.manifest import MANIFEST_FILE, write_manifest
from experiments.store.workspace import output_folder

TINY = ["--trials", "6", "--set", "sim.e_ca0=40", "--quiet"]


@pytest.fixture(scope="module")
def run_folder(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("runs")
    assert main(["run", "--task", "a", "--method", "ps", *TINY, "--out", str(out)]) == 0
    (folder,) = out.glob("a-ps-*")
    return folder


def _copy(run_folder: Path, tmp_path: Path) -> Path:
    target = tmp_path / "runs" / run_folder.name
    shutil.copytree(run_folder, target)
    return target


def _readers(folder: Path, out: Path) -> list[list[str]]:
    return [["evaluate", str(folder), "--episodes", "2", "--quiet", "--out", str(out)],
            ["record", str(folder), "--trials", "1", "--quiet", "--out", str(out)]]


def test_evaluate_record_and_bn_are_refused_on_a_held_folder(
        run_folder: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    held = tmp_path / "held"
    table = tmp_path / "t.csv"
    table.write_text("x,y\n1,0\n0,1\n1,1\n")
    with output_folder(held):  # as a running paper holds its --out
        for argv in [*_readers(run_folder, held), ["bn", str(table), "--out", str(held)]]:
            assert main(argv) == 2, argv
            err = capsys.readouterr().err.strip()
            assert len(err.splitlines()) == 1 and f"--out {held} is in use by" in err, err
    assert sorted(p.name for p in held.iterdir()) == []


@pytest.mark.parametrize("damage", ["no manifest", "strengths", "trials", "bad manifest"])
def test_a_damaged_run_folder_is_refused_by_every_reader(
        run_folder: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str],
        damage: str) -> None:
    folder = _copy(run_folder, tmp_path)
    if damage == "no manifest":
        (folder / MANIFEST_FILE).unlink()
    elif damage == "bad manifest":
        (folder / MANIFEST_FILE).write_text("{\n")
    else:
        path = folder / f"{damage}.csv"
        path.write_text(path.read_text().replace("0", "1", 1))
    for argv in _readers(folder, tmp_path / "o"):
        assert main(argv) == 2, argv
        err = capsys.readouterr().err.strip()
        assert len(err.splitlines()) == 1 and str(folder) in err, err
        assert "not a complete, unaltered run folder" in err, err
    assert not (tmp_path / "o").exists() or not list((tmp_path / "o").iterdir())


def test_a_folder_whose_name_disagrees_with_its_run_json_is_refused(
        run_folder: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    folder = _copy(run_folder, tmp_path)
    info = json.loads((folder / "run.json").read_text())
    info["seed"] = 7  # inside a folder named ...-s0-...
    (folder / "run.json").write_text(json.dumps(info, indent=2) + "\n")
    write_manifest(folder)  # rehashed: the manifest alone cannot tell
    for argv in [*_readers(folder, tmp_path / "o"), ["report", str(folder.parent)]]:
        assert main(argv) == 2, argv
        err = capsys.readouterr().err.strip()
        assert len(err.splitlines()) == 1 and "not " + folder.name in err, err
    info["seed"] = -3
    (folder / "run.json").write_text(json.dumps(info, indent=2) + "\n")
    write_manifest(folder)
    assert main(_readers(folder, tmp_path / "o")[0]) == 2
    assert "seed = -3, not an integer >= 0" in capsys.readouterr().err


def test_the_partial_videos_of_a_killed_record_or_evaluate_are_removed_by_the_next_one(
        run_folder: Path, tmp_path: Path) -> None:
    """A SIGKILL leaves the renderer's .part files; evaluate's -ep names escaped the
    cleanup, and neither evaluate nor record cleaned its folder."""
    out = tmp_path / "o"
    out.mkdir()
    name = run_folder.name
    partials = [f".{name}-greedy-e0-n2-ep0001.mp4.k3j_9x0a.part",
                f".{name}-t0001.mp4.k3j_9x0b.part"]
    mine = ".notes.mp4.k3j_9x0c.part"  # not ours: kept
    for part in [*partials, mine]:
        (out / part).write_bytes(b"half")
    assert main(["evaluate", str(run_folder), "--episodes", "2", "--quiet", "--out",
                 str(out)]) == 0
    assert sorted(p.name for p in out.iterdir() if p.name.startswith(".")) == [mine]
