"""`pursuit-bn record`: trial selection, and videos of exactly the chosen trials."""

from __future__ import annotations

from pathlib import Path

import imageio.v2 as imageio
import pytest

from experiments.cli import main
from experiments.commands.record import parse_trials, resolve_trials
from experiments.config import load_config
from experiments.runner import TrialRecord, run
from renderers import frame_count


def _record(trial: int, success: bool, steps: int) -> TrialRecord:
    return TrialRecord(trial, success, steps, 0.0, 0, 0, 0)


def test_parse_and_resolve_trial_selections() -> None:
    records = [_record(1, False, 9), _record(2, True, 7), _record(3, True, 5),
               _record(4, False, 9)]
    items = parse_trials("4,first-success,last-success,fastest-success,last-failure", 4)
    assert resolve_trials(items, records) == [2, 3, 4]
    with pytest.raises(ValueError, match="outside 1..4"):
        parse_trials("5", 4)
    with pytest.raises(ValueError, match="neither a trial number"):
        parse_trials("best", 4)
    with pytest.raises(ValueError, match="no trial is a success"):
        resolve_trials(["last-success"], [_record(1, False, 9)])


def test_record_writes_one_video_per_chosen_trial(tmp_path: Path,
                                                  capsys: pytest.CaptureFixture[str]) -> None:
    argv = ["record", "--task", "c", "--method", "ps+bn", "--seed", "2", "--trials",
            "3,last-failure", "--set", "experiment.trials=8", "--frame-skip", "5",
            "--out", str(tmp_path), "--quiet"]
    assert main(argv) == 0
    printed = capsys.readouterr().out.split()
    videos = sorted(tmp_path.glob("*.mp4"))
    assert [str(v) for v in videos] == [p for p in printed if p.endswith(".mp4")]
    records = run(load_config(overrides=['experiment.task="c"', 'experiment.method="ps+bn"',
                                         "experiment.trials=8"]), 2).records
    last_failure = max(r.trial for r in records if not r.success)
    wanted = sorted({3, last_failure})
    assert [v.name.rsplit("-t", 1)[1] for v in videos] == [f"{t:04d}.mp4" for t in wanted]
    for video, trial in zip(videos, wanted, strict=True):
        with imageio.get_reader(video) as reader:
            frames = reader.count_frames()
        assert frames == frame_count(records[trial - 1].steps, 5)


def test_record_refuses_a_bad_selection(tmp_path: Path,
                                        capsys: pytest.CaptureFixture[str]) -> None:
    code = main(["record", "--trials", "0", "--out", str(tmp_path / "v"), "--quiet"])
    assert code == 2
    assert "outside" in capsys.readouterr().err
    assert not (tmp_path / "v").exists()
