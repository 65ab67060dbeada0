"""docs/env.md's example scripts run as a user runs them (small sizes) and write what they
say they write."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

pytest.importorskip("gymnasium")
pytest.importorskip("pettingzoo")

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "docs" / "examples"


def run(script: str, *args: str, cwd: Path) -> str:
    env = {**os.environ, "PYTHONPATH": str(ROOT), "MPLBACKEND": "Agg",
           "SDL_VIDEODRIVER": "dummy"}
    return subprocess.run([sys.executable, str(EXAMPLES / script), *args], cwd=cwd, env=env,
                          capture_output=True, text=True, check=True, timeout=300).stdout


@pytest.mark.slow
def test_q_learning_example_writes_its_learning_curve(tmp_path: Path) -> None:
    out = run("q_learning.py", "--episodes", "40", "--block", "10", "--out", "curve.png",
              cwd=tmp_path)
    assert "success rate: first 10 episodes" in out
    assert (tmp_path / "curve.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.slow
def test_record_video_example_writes_mp4s(tmp_path: Path) -> None:
    pytest.importorskip("moviepy")
    import imageio_ffmpeg

    out = run("record_video.py", "--episodes", "2", "--record", "1", "--max-steps", "60",
              "--out", "videos", cwd=tmp_path)
    (video,) = (tmp_path / "videos").glob("*.mp4")
    assert video.name in out and "episode 1:" in out
    assert imageio_ffmpeg.count_frames_and_secs(str(video))[0] == 61


@pytest.mark.slow
def test_two_agent_example_writes_its_curve(tmp_path: Path) -> None:
    out = run("two_agents.py", "--episodes", "6", "--block", "3", "--out", "two.png",
              cwd=tmp_path)
    assert "capture rate: first 3 episodes" in out
    assert (tmp_path / "two.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
