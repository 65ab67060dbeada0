"""``sim`` imports nothing of the rest of the project, nor pygame (docs/design.md §1)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
FORBIDDEN = {"learning", "bayes", "renderers", "experiments", "pygame"}


def test_sim_imports_nothing_of_the_project() -> None:
    code = (
        "import sim, sim.trial, sim.world, sim.escape, sim.sensing, sys; print(sim.__file__); "
        f"print(sorted(m for m in sys.modules if m.split('.')[0] in {sorted(FORBIDDEN)!r}))"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, check=True
    ).stdout.splitlines()
    assert Path(out[0]).resolve().parent == ROOT / "sim"  # this checkout's sim, not another
    assert out[1] == "[]"


def test_sim_sources_name_no_project_package() -> None:
    for path in sorted((ROOT / "sim").glob("*.py")):
        for line in path.read_text().splitlines():
            words = line.split()
            if words[:1] in (["import"], ["from"]) and len(words) > 1:
                assert words[1].split(".")[0] not in FORBIDDEN, (path.name, line)
