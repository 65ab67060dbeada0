"""Run folders prove they are complete (issue 11, item 4): a manifest, written last, holds
the size and sha256 of every file but timing.json; a truncated, deleted or altered file makes
the folder incomplete, which a rerun reports by name and redoes (the same bytes again), and
``report`` refuses before it writes anything. Every error about a file names the file
(item 7)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from experiments_helpers import snapshot

from experiments.cli.parser import main

TINY = ["--trials", "12", "--set", "sim.e_ca0=40", "--quiet"]


def _run(out: Path, method: str = "ps+bn") -> Path:
    assert main(["run", "--method", method, *TINY, "--out", str(out)]) == 0
    (folder,) = out.glob(f"a-{method}-*")
    return folder


def test_the_manifest_lists_every_file_but_timing_json(tmp_path: Path) -> None:
    folder = _run(tmp_path)
    listed = json.loads((folder / "manifest.json").read_text())["files"]
    names = sorted(p.name for p in folder.iterdir())
    assert sorted(listed) == [n for n in names if n not in ("manifest.json", "timing.json")]
    assert all(listed[n]["size"] == (folder / n).stat().st_size for n in listed)


@pytest.mark.parametrize(("damage", "said"), [
    ("truncate", "trials.csv has"),
    ("delete", "samples.csv is missing"),
    ("alter", "run.json differs from the manifest's sha256"),
    ("no manifest", "it has no manifest.json"),
])
def test_a_damaged_run_folder_is_reported_by_name_and_made_again(
        damage: str, said: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    folder = _run(tmp_path)
    whole = snapshot(tmp_path)
    if damage == "truncate":
        data = (folder / "trials.csv").read_bytes()
        (folder / "trials.csv").write_bytes(data[: len(data) // 2])
    elif damage == "delete":
        (folder / "samples.csv").unlink()
    elif damage == "alter":
        text = (folder / "run.json").read_text()
        (folder / "run.json").write_text(text.replace('"seed": 0', '"seed": 1'))
    else:
        (folder / "manifest.json").unlink()
    capsys.readouterr()
    assert main(["report", "--no-figures", str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and folder.name in err and said in err, err
    assert not (tmp_path / "report.md").exists() and not (tmp_path / "sets.csv").exists()
    assert main(["run", "--method", "ps+bn", *TINY, "--out", str(tmp_path)]) == 0
    captured = capsys.readouterr()
    assert f"{folder} is incomplete or altered ({said}" in captured.err, captured.err
    assert f"wrote {folder}" in captured.out
    assert snapshot(tmp_path) == whole


@pytest.mark.slow
def test_paper_and_sweep_redo_a_damaged_run_folder(tmp_path: Path,
                                                   capsys: pytest.CaptureFixture[str]) -> None:
    argv = ["sweep", "--task", "a", "--sweep", "sim.vr=[140]", "--seeds", "1", "--workers",
            "1", *TINY, "--out", str(tmp_path)]
    assert main(argv) == 0
    whole = snapshot(tmp_path)
    (folder,) = tmp_path.glob("a-ps+bn-*")
    (folder / "trials.csv").write_text("trial,success\n")
    capsys.readouterr()
    assert main(argv) == 0
    assert f"{folder} is incomplete or altered (trials.csv has" in capsys.readouterr().err
    assert snapshot(tmp_path) == whole


def test_report_names_the_file_it_cannot_read(tmp_path: Path,
                                              capsys: pytest.CaptureFixture[str]) -> None:
    _run(tmp_path, "ps")
    stray = tmp_path / "notes"
    stray.mkdir()
    (stray / "run.json").write_text("{}\n")  # a run.json but no trials.csv, no manifest
    assert main(["report", str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "notes (it has no manifest.json," in err, err
    assert "Traceback" not in err and not (tmp_path / "sets.csv").exists()


def test_a_run_json_that_is_no_json_is_named(tmp_path: Path) -> None:
    from experiments.store.rundata import load_run

    folder = _run(tmp_path, "ps")
    (folder / "run.json").write_text('{"config":\n')
    with pytest.raises(ValueError, match=rf"^{folder / 'run.json'} is not a run's description"):
        load_run(folder)


def test_a_config_file_that_is_not_utf8_is_named(tmp_path: Path,
                                                 capsys: pytest.CaptureFixture[str]) -> None:
    bad = tmp_path / "latin1.toml"
    bad.write_bytes("[sim]\n# caf\xe9\nvr = 100\n".encode("latin-1"))
    assert main(["run", "--config", str(bad), *TINY, "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and f"config file {bad} is not UTF-8" in err, err
