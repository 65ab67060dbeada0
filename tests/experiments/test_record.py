"""`pursuit-bn record` and `run --record`: trial selection, one pass over the run, videos of
exactly the chosen trials, and a run folder as the source."""

from __future__ import annotations

import json
from pathlib import Path

import imageio.v2 as imageio
import pytest

from experiments.cli.parser import main
from experiments.config import load_config
from experiments.report.videos import video_name
from experiments.run.recording import SELECTORS, parse_trials, record_run, resolve_trials
from experiments.run.runner import TrialRecord, run
from experiments.store.manifest import write_manifest
from renderers import frame_count

# Quick trials with both outcomes: the CA starts in sight of the EA, with little energy.
QUICK = ["sim.e_ca0=150", "sim.ca_start=[300,250]", "experiment.trials=20"]
QUICK_SET = [arg for item in QUICK for arg in ("--set", item)]


def _record(trial: int, success: bool, steps: int) -> TrialRecord:
    return TrialRecord(trial, success, steps, 0.0, 0, 0, 0)


def test_parse_and_resolve_trial_selections() -> None:
    records = [_record(1, False, 9), _record(2, True, 7), _record(3, True, 5),
               _record(4, False, 9), _record(5, True, 5)]
    items = parse_trials("4,first-success,last-success,fastest-success,last-failure", 5)
    assert resolve_trials(items, records) == [2, 3, 4, 5]
    assert SELECTORS["fastest-success"].pick(records) == 3  # a tie keeps the earlier trial
    assert SELECTORS["first-failure"].pick(records) == 1
    with pytest.raises(ValueError, match="outside 1..4"):
        parse_trials("5", 4)
    with pytest.raises(ValueError, match="neither a trial number"):
        parse_trials("best", 4)
    with pytest.raises(ValueError, match="no trial is a success"):
        resolve_trials(["last-success"], [_record(1, False, 9)])


@pytest.mark.parametrize("method", ["ps", "ps+bn"])
def test_one_pass_picks_the_selectors_trials_and_replays_them_exactly(method: str) -> None:
    config = load_config(overrides=[*QUICK, 'experiment.task="c"',
                                    f'experiment.method="{method}"'])
    everything = run(config, 1, record=lambda t: True)
    items: list[int | str] = [3, *SELECTORS]
    one_pass = record_run(config, 1, items)
    assert one_pass.result.records == everything.records  # recording changes no result
    assert one_pass.unmatched == []
    chosen = resolve_trials(items, everything.records)
    assert len(chosen) >= 4  # both outcomes occur, so the test can tell trials apart
    assert sorted(one_pass.trajectories) == chosen
    for trial in chosen:
        assert one_pass.trajectories[trial] == everything.trajectories[trial], trial
    # Only the named trial records as it runs; the selectors' trials are replayed alone.
    assert sorted(one_pass.result.trajectories) == [3]


def _videos(folder: Path) -> dict[str, bytes]:
    return {v.name: v.read_bytes() for v in sorted(folder.glob("*.mp4"))}


def test_run_record_and_record_from_its_folder_write_the_same_videos(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    trials = "2,last-success"
    assert main(["run", "--task", "c", "--seed", "1", *QUICK_SET, "--out", str(tmp_path / "r"),
                 "--quiet", "--record", trials]) == 0
    (folder,) = (p for p in (tmp_path / "r").iterdir() if p.name != "videos")
    assert main(["run", "--task", "c", "--seed", "1", *QUICK_SET, "--out",
                 str(tmp_path / "plain"), "--quiet"]) == 0
    plain = tmp_path / "plain" / folder.name
    names = sorted(p.name for p in plain.iterdir())
    assert names == sorted(p.name for p in folder.iterdir())
    for name in names:  # the same run folder, shadow network included
        if name != "timing.json":
            assert (plain / name).read_bytes() == (folder / name).read_bytes(), name
    capsys.readouterr()
    assert main(["record", str(folder), "--trials", trials, "--out", str(tmp_path / "v"),
                 "--quiet"]) == 0
    printed = [p for p in capsys.readouterr().out.split() if p.endswith(".mp4")]
    from_folder = _videos(tmp_path / "v")
    assert from_folder == _videos(tmp_path / "r" / "videos")
    assert sorted(printed) == [str(tmp_path / "v" / n) for n in from_folder]
    config = load_config(overrides=[*QUICK, 'experiment.task="c"'])
    records = run(config, 1).records
    wanted = resolve_trials(parse_trials(trials, 20), records)
    assert list(from_folder) == [video_name(folder.name, t, ".mp4") for t in wanted]
    with imageio.get_reader(tmp_path / "v" / video_name(folder.name, wanted[-1], ".mp4")) as r:
        assert r.count_frames() == frame_count(records[wanted[-1] - 1].steps, 1)


def test_record_refuses_a_folder_of_other_code_and_options_it_gives(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["run", "--trials", "3", *QUICK_SET[:-2], "--out", str(tmp_path), "--quiet"]) \
        == 0
    (folder,) = tmp_path.iterdir()
    assert main(["record", str(folder), "--trials", "1", "--seed", "0", "--out",
                 str(tmp_path / "v")]) == 2
    assert "drop --seed" in capsys.readouterr().err
    info = json.loads((folder / "run.json").read_text())
    ours = info["versions"]["code"]
    info["versions"]["code"] = "0123456789ab"
    (folder / "run.json").write_text(json.dumps(info))
    write_manifest(folder)  # as other code would have written it
    assert main(["record", str(folder), "--trials", "1", "--out", str(tmp_path / "v")]) == 2
    err = capsys.readouterr().err
    assert "code 0123456789ab" in err and f"code {ours}" in err
    assert main(["record", str(tmp_path), "--trials", "1", "--out", str(tmp_path / "v")]) == 2
    assert "not a run folder" in capsys.readouterr().err
    assert not (tmp_path / "v").exists()


def test_record_from_options_still_works(tmp_path: Path,
                                         capsys: pytest.CaptureFixture[str]) -> None:
    argv = ["record", "--task", "c", "--method", "ps+bn", "--seed", "1", "--trials",
            "3,fastest-success", *QUICK_SET, "--frame-skip", "5", "--out", str(tmp_path),
            "--quiet"]
    assert main(argv) == 0
    records = run(load_config(overrides=[*QUICK, 'experiment.task="c"',
                                         'experiment.method="ps+bn"']), 1).records
    wanted = resolve_trials([3, "fastest-success"], records)
    videos = sorted(tmp_path.glob("*.mp4"))
    assert [v.name.rsplit("-t", 1)[1] for v in videos] == [f"{t:04d}.mp4" for t in wanted]
    for video, trial in zip(videos, wanted, strict=True):
        with imageio.get_reader(video) as reader:
            assert reader.count_frames() == frame_count(records[trial - 1].steps, 5)
    assert main(["record", "--trials", "0", "--out", str(tmp_path / "v"), "--quiet"]) == 2
    assert "outside" in capsys.readouterr().err
    assert not (tmp_path / "v").exists()
