"""docs/calibration/calibration3.py: a reading's screening score is its (a) value plus its best
(b) and (c) variants at the same shared keys, and the committed CSV gives a table."""

from __future__ import annotations

from types import ModuleType

from experiments_helpers import load_script as load_docs_script


def load_script() -> ModuleType:
    return load_docs_script("docs/calibration/calibration3.py")


def row(script: ModuleType, task: str, value: float, **keys: str) -> dict[str, str]:
    cells = {c: "1.0" for c in script.CELLS}
    return {"study": f"{task}-x", "point": "p", "task": task, "seeds": "5",
            "value": str(value), **script.DEFAULTS, **cells,
            **{f"sim.{k}": v for k, v in keys.items()}}


def test_a_readings_score_adds_its_best_variant_of_each_task() -> None:
    script = load_script()
    rows = [row(script, "a", 0.5), row(script, "b", 2.0),
            row(script, "b", 1.0, flee_mode="roulette"), row(script, "c", 3.0),
            row(script, "c", 0.25, random_speed="flee"),
            *(row(script, t, v, sensor_layout="walls8") for t, v in (("a", 0.1), ("b", 9.0),
                                                                     ("c", 9.0))),
            row(script, "a", 0.0, sensor_layout="other16")]  # no (b), (c): not a whole reading
    lines = script.screening_table(rows)
    assert len(lines) == 4
    best, other = lines[2].split(" | "), lines[3].split(" | ")
    assert best[:6] == ["| split", "2.0", "enter", "begin", "roulette", "flee all17"]
    assert best[-1] == "1.750 |"
    assert other[0] == "| walls8" and other[-1] == "18.100 |"


def test_the_committed_csv_gives_the_tables() -> None:
    script = load_script()
    assert script.CSV.is_file()
    script.main([])


def test_confirmed_readings_rank_by_their_per_seed_mean_and_today_is_named() -> None:
    script = load_script()
    rows = [{**row(script, t, 9.0, sensor_layout=layout), "study": study, "seed_values": seeds}
            for study, layout, seeds in (("confirm-1", "split", "s0=4.0; s1=5.0"),
                                         ("confirm-2", "other16", "s0=3.0; s1=3.5"))
            for t in "abc"]
    lines = script.confirmation_table(rows)
    assert lines[2].startswith("| other16, 2.0, enter, begin | away3 | ca all17 |")
    assert lines[2].endswith("| 3.25 ± 0.25 |")
    assert lines[3].startswith("| split, 2.0, enter, begin (today's) |")
    assert lines[3].endswith("| 4.50 ± 0.50 |")
