"""The direction of imports (docs/design.md §1): bayes imports nothing of the project, learning
nothing of experiments, renderers or bayes, renderers nothing but sim. Checked in a fresh
interpreter (what importing the package loads) and in the sources (what they name)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PROJECT = {"sim", "learning", "bayes", "renderers", "experiments"}
FORBIDDEN = {
    "bayes": PROJECT - {"bayes"},
    "learning": {"experiments", "renderers", "bayes"},
    "renderers": {"experiments", "learning", "bayes"},
}


@pytest.mark.parametrize("package", sorted(FORBIDDEN))
def test_importing_a_package_loads_nothing_it_may_not_use(package: str) -> None:
    code = (f"import sys, {package}; print(sorted({{m.split('.')[0] for m in sys.modules}} & "
            f"set({sorted(FORBIDDEN[package])!r})))")
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True,
                         text=True, check=True).stdout.strip()
    assert out == "[]", f"{package} loads {out}"


@pytest.mark.parametrize("package", sorted(FORBIDDEN))
def test_a_package_names_no_package_it_may_not_use(package: str) -> None:
    for path in sorted((ROOT / package).rglob("*.py")):
        for line in path.read_text().splitlines():
            words = line.split()
            if words[:1] in (["import"], ["from"]) and len(words) > 1:
                assert words[1].split(".")[0] not in FORBIDDEN[package], (path.name, line)
