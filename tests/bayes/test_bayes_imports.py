"""``bayes`` loads its optional extras (pandas, pgmpy) only when a function needs them; that it
imports nothing of the project is the import contracts' job (pyproject.toml, `lint-imports`)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
LAZY = {"pandas", "pgmpy"}


def test_importing_bayes_loads_neither_pandas_nor_pgmpy() -> None:
    modules = "bayes, bayes.data, bayes.tables, bayes.export"
    code = (
        f"import sys, {modules}; print(bayes.__file__); "
        f"print(sorted(m for m in sys.modules if m.split('.')[0] in {sorted(LAZY)!r}))"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, check=True
    ).stdout.splitlines()
    assert Path(out[0]).resolve().parent == ROOT / "bayes"  # this checkout's bayes
    assert out[1] == "[]"
