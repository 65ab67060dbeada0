"""``docs/round1.toml`` keeps round 1's defaults (issue 15, item 6): it spells every config key,
every command accepts it, and the golden run under it (``--config docs/round1.toml`` with the
golden config's keys set over it) gives round 1's data files, byte for byte, whatever the
defaults have become since (``tests/golden/round1-digests.json``, recorded on branch
``readings`` before merging main's boost_p0 and shadow_bn, when the defaults were round 1's:
then equal to ``digests.json``'s data files).

``docs/round2.toml`` keeps round 2's readings (the keys Fidelity III searched) the same way
(``tests/golden/round2-digests.json``).

Regenerate the pinned digests only for a change that alters round 1's results on purpose
(``python tests/experiments/test_round1.py``), and say why in the commit."""

from __future__ import annotations

import json
import re
import tomllib
from pathlib import Path

from experiments_helpers import DATA_FILES, SEEDS, digests

ROOT = Path(__file__).resolve().parents[2]
ROUND1 = ROOT / "docs" / "round1.toml"
PINNED = ROOT / "tests" / "golden" / "round1-digests.json"
#: Round 2's: the keys Fidelity III's calibration searched, at their values before it
#: (round2-digests.json: the data files of digests.json before the default changed).
ROUND2 = ROOT / "docs" / "round2.toml"
PINNED2 = ROOT / "tests" / "golden" / "round2-digests.json"
#: The golden config's keys when round1-digests.json was recorded (tests/golden/golden.toml),
#: as --set over round1.toml: short trials with little energy.
GOLDEN_SETS = ("sim.e_ca0=400.0", "experiment.trials=200")
_UNSET = re.compile(r"^# (\w+) = ")


def spelt_keys(text: str) -> tuple[set[str], set[str]]:
    """The dotted keys a config file assigns, and those it names as unset comments
    (``# key = ...`` inside a section)."""
    assigned = {f"{s}.{k}" for s, table in tomllib.loads(text).items() for k in table}
    unset, section = set(), None
    for line in text.splitlines():
        if line.startswith("[") and line.rstrip().endswith("]"):
            section = line.strip()[1:-1]
        elif section is not None and (found := _UNSET.match(line)):
            unset.add(f"{section}.{found.group(1)}")
    return assigned, unset


def test_round1_spells_every_key() -> None:
    from experiments.config import SECTIONS, known_keys

    assigned, unset = spelt_keys(ROUND1.read_text())
    missing = set(known_keys()) - assigned - unset
    assert not missing, (f"docs/round1.toml lacks {sorted(missing)}: add each with the value "
                         "that keeps round 1's behaviour")
    assert not (assigned | unset) - set(known_keys())
    assert unset == {"bayes.max_parents", "experiment.improve_at"}  # None in round 1
    # Every section, in the config's order.
    sections = [line.strip()[1:-1] for line in ROUND1.read_text().splitlines()
                if line.startswith("[")]
    assert sections == list(SECTIONS)


def test_round1_is_round_1s_readings() -> None:
    from experiments.config import load_config

    sim = load_config(ROUND1).sim
    assert (sim.sensor_layout, sim.flee_mode, sim.random_redraw) == ("split", "away3", "on_change")
    assert (sim.hold_limit, sim.flee_speed, sim.ea_start) == (20, 0.25, (350.0, 250.0))


def test_run_accepts_round1(tmp_path: Path) -> None:
    from experiments.cli.parser import main

    code = main(["run", "--config", str(ROUND1), "--task", "b", "--trials", "3",
                 "--set", "sim.e_ca0=50.0", "--quiet", "--out", str(tmp_path)])
    assert code == 0
    (folder,) = tmp_path.glob("b-ps-s0-*")
    assert (folder / "trials.csv").read_text().count("\n") == 4


def run_round1_golden(out: Path, config: Path = ROUND1) -> None:
    from experiments.cli.parser import main

    sets = [arg for key in GOLDEN_SETS for arg in ("--set", key)]
    code = main(["paper", "--config", str(config), *sets, "--seeds", str(SEEDS),
                 "--workers", "1", "--quiet", "--out", str(out)])
    assert code == 0


def data_digests(out: Path) -> dict[str, dict[str, str]]:
    """The golden digests of the run folders' data files only (run.json holds the config,
    which grows with every new key)."""
    return {run: {name: d for name, d in files.items() if name in DATA_FILES}
            for run, files in digests(out).items() if run != "paper"}


def test_the_golden_run_under_round1_gives_round_1s_data_files(tmp_path: Path) -> None:
    run_round1_golden(tmp_path)
    assert data_digests(tmp_path) == json.loads(PINNED.read_text())


def test_the_golden_run_under_round2_gives_round_2s_data_files(tmp_path: Path) -> None:
    run_round1_golden(tmp_path, ROUND2)
    assert data_digests(tmp_path) == json.loads(PINNED2.read_text())


def test_round2_spells_the_keys_fidelity_iii_searched() -> None:
    sim = tomllib.loads(ROUND2.read_text())["sim"]
    assert sim["sensor_layout"] == "split"
    assert {"run_speed", "detect_trigger", "wall_touch_trigger", "flee_mode", "random_speed",
            "random_actions", "ea_start", "random_redraw"} <= set(sim)


# Regenerate (with the package installed): python tests/experiments/test_round1.py [2]
if __name__ == "__main__":
    import sys
    import tempfile

    config, pinned = (ROUND2, PINNED2) if sys.argv[1:] == ["2"] else (ROUND1, PINNED)
    with tempfile.TemporaryDirectory() as tmp:
        run_round1_golden(Path(tmp), config)
        text = json.dumps(data_digests(Path(tmp)), indent=2, sort_keys=True) + "\n"
    pinned.write_text(text)
    print(f"wrote {pinned}")
