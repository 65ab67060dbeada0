"""Golden output: a small ``paper --learners ps,q,sarsa`` run under a pinned config gives the
same data files as when the digests were recorded. A change that alters results on purpose updates
``tests/golden/digests.json`` in the same commit (``python tests/experiments/test_golden.py``)
and says why.

Digests are keyed by task/method/seed, not by folder name (which carries the code
fingerprint); ``run.json`` is digested without its ``versions`` block, and ``sets.csv`` with
the run folders' names cut to ``<task>-<method>-s<seed>``. Figures carry matplotlib's version,
so they get a structural check instead."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from experiments_helpers import SEEDS, digests

ROOT = Path(__file__).resolve().parents[2]
GOLDEN = ROOT / "tests" / "golden"


def run_golden(out: Path) -> None:
    from experiments.cli.parser import main

    code = main(["paper", "--config", str(GOLDEN / "golden.toml"), "--seeds", str(SEEDS),
                 "--learners", "ps,q,sarsa", "--workers", "1", "--quiet", "--out", str(out)])
    assert code == 0


@pytest.fixture(scope="module")
def golden_run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("golden")
    run_golden(out)
    return out


def test_data_files_match_the_recorded_digests(golden_run: Path) -> None:
    expected = json.loads((GOLDEN / "digests.json").read_text())
    found = digests(golden_run)
    assert sorted(found) == sorted(expected)
    for key in expected:
        assert found[key] == expected[key], key


def test_figures_are_images_of_their_size_and_not_blank(golden_run: Path) -> None:
    import numpy as np
    from PIL import Image

    figures = sorted((golden_run / "figures").glob("*.png"))
    assert len(figures) >= 6
    for path in figures:
        with Image.open(path) as image:
            assert image.width >= 300 and image.height >= 300, path.name
            pixels = np.asarray(image.convert("L"))
        assert pixels.std() > 5.0, path.name  # not one flat colour


# Regenerate the digests (with the package installed): python tests/experiments/test_golden.py
if __name__ == "__main__":
    import tempfile

    with tempfile.TemporaryDirectory() as tmp:
        run_golden(Path(tmp))
        text = json.dumps(digests(Path(tmp)), indent=2, sort_keys=True) + "\n"
    (GOLDEN / "digests.json").write_text(text)
    print(f"wrote {GOLDEN / 'digests.json'}")
