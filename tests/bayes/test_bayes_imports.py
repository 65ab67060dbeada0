"""``bayes`` imports nothing of the rest of the project (DESIGN §1: it works on any discrete
table), and its optional extras (pandas, pgmpy) only when a function needs them."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
PROJECT = {"sim", "learning", "renderers", "experiments"}
LAZY = {"pandas", "pgmpy"}


def test_bayes_imports_nothing_of_the_project_nor_its_extras() -> None:
    modules = "bayes, bayes.data, bayes.tables, bayes.export, bayes.search, bayes.improve"
    code = (
        f"import sys, {modules}; print(bayes.__file__); "
        f"print(sorted(m for m in sys.modules if m.split('.')[0] in {sorted(PROJECT | LAZY)!r}))"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, check=True
    ).stdout.splitlines()
    assert Path(out[0]).resolve().parent == ROOT / "bayes"  # this checkout's bayes
    assert out[1] == "[]"


def test_bayes_sources_name_no_project_package() -> None:
    for path in sorted((ROOT / "bayes").glob("*.py")):
        for line in path.read_text().splitlines():
            words = line.split()
            if words[:1] in (["import"], ["from"]) and len(words) > 1:
                assert words[1].split(".")[0] not in PROJECT, (path.name, line)
