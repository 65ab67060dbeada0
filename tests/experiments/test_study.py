"""`pursuit-bn study`: the study file's checks (each refusal one line naming the file, the
table and the key), a tiny study's runs (each run with the improvement is its baseline up to
improve_at, and the same files as a separate run), the same bytes twice, resume, and the
family table again from differences.csv alone. Numbers are compared as bytes only: no
result of a run with the improvement is read here."""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import time
from pathlib import Path

import pytest
from experiments_helpers import ROOT, command, snapshot

from experiments.cli.parser import main
from experiments.commands.report import report_command
from experiments.config.study_file import StudyFileError, read_study
from experiments.report.study_family import (
    members_csv,
    read_members,
    study_table,
    table_from_csv,
)
from experiments.run.runner import run
from experiments.stats.verdicts import Member, judge_family
from experiments.store.rundir import write_run

TINY = """\
trials = 60
seeds = 2
seed_start = 0
improve_at = [20, 40]
window = 10

[margin]
relative = 0.1
floor = 0.02

[[learner]]
method = "ps"

[[learner]]
method = "q"
set = { "learning.alpha" = 0.3 }

[[rung]]
scenario = "low-energy"
task = "a"
baseline = { ps = [0.2, 0.3], q = [0.25, 0.35] }
"""


def _study(folder: Path, text: str = TINY, name: str = "tiny.toml") -> Path:
    path = folder / name
    path.write_text(text)
    return path


def _study_cmd(study: Path, out: Path, *extra: str) -> int:
    return main(["study", str(study), "--out", str(out), "--quiet", *extra])


@pytest.fixture(scope="module")
def tiny(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path]:
    """The tiny study run once in this process (workers 1): its file and its DIR."""
    folder = tmp_path_factory.mktemp("study")
    study = _study(folder)
    out = folder / "out"
    assert _study_cmd(study, out, "--workers", "1") == 0
    return study, out


# -- the study file ---------------------------------------------------------------------------

REFUSALS = [
    # (old text, new text, what the one line must hold)
    ("trials = 60\n", "", "(top level): trials: missing"),
    ("trials = 60", "trails = 60", "(top level): trails: unknown key; did you mean trials?"),
    ("trials = 60", "trials = true", "(top level): trials: True must be an integer >= 3"),
    ("seeds = 2", "seeds = 1", "(top level): seeds: 1 must be an integer >= 2"),
    ("seed_start = 0", "seed_start = -1", "(top level): seed_start: -1 must be an integer"),
    ("window = 10", "window = 0", "(top level): window: 0 must be an integer >= 1"),
    ("window = 10", "window = 59", "(top level): window: 59 leaves no room in 60 trials; at "
                                   "most trials - 2 = 58"),
    ("improve_at = [20, 40]", "improve_at = []", "(top level): improve_at: [] must be a list"),
    ("improve_at = [20, 40]", "improve_at = [40, 20]", "improve_at: [40, 20] must be increasing"),
    ("improve_at = [20, 40]", "improve_at = [20, 50]",
     "(top level): improve_at[1]: 50 must be an integer in 1..49"),
    ("relative = 0.1", "relative = 0", "[margin]: relative: 0 must be a number in (0, 1]"),
    ("floor = 0.02\n", "", "[margin]: floor: missing"),
    ("floor = 0.02", "floor = 0.02\nfloors = 1", "[margin]: floors: unknown key; did you mean"),
    ('method = "ps"', 'method = "ps+bn"', "[[learner]] 1: method: 'ps+bn': give the learner "
                                          "without +bn (ps)"),
    ('method = "ps"', 'method = "pss"', "[[learner]] 1: method = 'pss'"),
    ('method = "ps"', 'method = "q"', "[[learner]]: method: ['q', 'q']: each learner once"),
    ('"learning.alpha" = 0.3', '"learning.alpah" = 0.3',
     "[[learner]] 2 set: learning.alpah: unknown config key; did you mean learning.alpha?"),
    ('"learning.alpha" = 0.3', '"experiment.trials" = 10',
     "[[learner]] 2 set: experiment.trials: the study sets it"),
    ('"learning.alpha" = 0.3', '"learning.alpha" = 5.0',
     "[[rung]] 1 (low-energy (a)) × [[learner]] 2 (q): learning.alpha = 5: must be > 0"),
    ('scenario = "low-energy"', 'scenario = "moon"',
     "[[rung]] 1: scenario: 'moon' is no scenario; the scenarios are"),
    ('task = "a"', 'task = "d"', "[[rung]] 1: task = 'd'"),
    (", q = [0.25, 0.35]", "", "[[rung]] 1 baseline: q: None: give a list of 2 registered"),
    ("q = [0.25, 0.35]", "q = [0.25]", "[[rung]] 1 baseline: q: [0.25]: give a list of 2"),
    ("q = [0.25, 0.35]", "q = [0.25, 1.5]",
     "[[rung]] 1 baseline: q[1]: 1.5 must be a number in [0, 1]"),
    ("q = [0.25, 0.35]", "q = [0.25, 0.35], sarsa = [0.1, 0.1]",
     "[[rung]] 1 baseline: sarsa: unknown key"),
    ('task = "a"', 'task = "a"\nlearner = 1', "[[rung]] 1: learner: unknown key"),
    ("window = 10", 'window = 10\nconfig = "missing.toml"',
     "(top level): config: cannot read config file"),
    ("window = 10", 'window = 10\nconfig = "base.toml"',
     "config base.toml: experiment.improve_at: the study sets it"),
]


@pytest.mark.parametrize(("old", "new", "expected"), REFUSALS,
                         ids=[r[2][:40] for r in REFUSALS])
def test_each_refusal_is_one_line_naming_the_file_table_and_key(
        tmp_path: Path, old: str, new: str, expected: str) -> None:
    (tmp_path / "base.toml").write_text("[experiment]\nimprove_at = 5\n")
    assert old in TINY
    study = _study(tmp_path, TINY.replace(old, new, 1))
    with pytest.raises(StudyFileError) as caught:
        read_study(study)
    message = str(caught.value)
    assert message.startswith(f"{study}: ")
    assert "\n" not in message
    assert expected in message


def test_a_duplicate_rung_and_a_file_that_is_not_toml_are_refused(tmp_path: Path) -> None:
    rung = TINY[TINY.index("[[rung]]"):]
    with pytest.raises(StudyFileError, match=r"\[\[rung\]\]: scenario, task: .*each rung once"):
        read_study(_study(tmp_path, TINY + "\n" + rung))
    with pytest.raises(StudyFileError, match="^study file .* is not valid TOML"):
        read_study(_study(tmp_path, "trials = = 3"))


def test_a_refused_study_exits_2_and_writes_nothing(tmp_path: Path,
                                                    capsys: pytest.CaptureFixture[str]) -> None:
    study = _study(tmp_path, TINY.replace("seeds = 2", "seeds = 1"))
    assert _study_cmd(study, tmp_path / "out") == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("pursuit-bn study: error: ") and "seeds" in err
    assert not (tmp_path / "out").exists()


def test_the_config_file_sits_under_the_scenario_and_the_learners_set(tmp_path: Path) -> None:
    (tmp_path / "base.toml").write_text("[sim]\ne_ca0 = 500.0\nvr = 100.0\n"
                                        "[learning]\nalpha = 0.9\n")
    text = TINY.replace("window = 10", 'window = 10\nconfig = "base.toml"').replace(
        'scenario = "low-energy"', 'scenario = "short-sight"')
    spec = read_study(_study(tmp_path, text))
    ps, q = (spec.baselines[(0, m)] for m in ("ps", "q"))
    assert (ps.sim.vr, ps.sim.e_ca0, ps.learning.alpha) == (70.0, 500.0, 0.9)  # the scenario's
    assert q.learning.alpha == 0.3  # the learner's set
    assert (q.experiment.trials, q.experiment.improve_at, str(q.experiment.method)) == (
        60, 40, "q")  # the baseline's shadow network at the last improve_at
    assert [c.experiment.improve_at for c in spec.run_configs(0, q.experiment.method)] == [
        40, 20, 40]


def test_a_rung_s_set_is_a_variant_of_its_scenario(tmp_path: Path) -> None:
    """A rung's ``set`` sits over its scenario (stage 2's variants: less energy), names the
    rung, and may not set a key a learner's ``set`` sets too."""
    text = TINY.replace('task = "a"\n', 'task = "a"\nset = { "sim.e_ca0" = 500.0 }\n')
    spec = read_study(_study(tmp_path, text))
    assert spec.baselines[(0, "ps")].sim.e_ca0 == 500.0  # over low-energy's 1000
    assert spec.rungs[0].label == "low-energy [sim.e_ca0=500.0] (a)"
    both = text.replace('set = { "learning.alpha" = 0.3 }',
                        'set = { "learning.alpha" = 0.3, "sim.e_ca0" = 400.0 }')
    with pytest.raises(StudyFileError, match=r"\[\[learner\]\] 2 set: sim.e_ca0: .*"
                                             r"\[\[rung\]\] 1 sets it too"):
        read_study(_study(tmp_path, both))


def test_the_family_is_every_rung_learner_improve_at_and_window(tmp_path: Path) -> None:
    spec = read_study(_study(tmp_path))
    members = spec.members()
    assert [m.name for m in members[:4]] == [
        "low-energy (a) ps @20 t21-30", "low-energy (a) ps @20 t31-60",
        "low-energy (a) ps @40 t41-50", "low-energy (a) ps @40 t51-60"]
    assert len(members) == 1 * 2 * 2 * 2
    # max(floor, relative * (1 - b)): q's b at 40 is 0.35; the floor where 0.1 (1 - b) is less
    assert [m.margin for m in members if m.name.startswith("low-energy (a) q @40")] == [
        pytest.approx(0.065)] * 2
    floored = read_study(_study(tmp_path, TINY.replace("floor = 0.02", "floor = 0.5")))
    assert {m.margin for m in floored.members()} == {0.5}


def test_a_member_s_own_margin_decides_its_tost_and_negligibly() -> None:
    diffs = (0.01, -0.01, 0.02, 0.0, -0.02, 0.01, 0.0, 0.01)
    wide, narrow = Member("wide", diffs, margin=0.1), Member("narrow", diffs, margin=0.001)
    verdicts = judge_family([wide, narrow])
    assert [v.verdict for v in verdicts] == ["no effect", "inconclusive"]
    assert verdicts[0].tost_p < verdicts[1].tost_p
    same = judge_family([Member("wide", diffs), Member("narrow", diffs)], delta=0.1)
    assert same[0].tost_p == verdicts[0].tost_p  # margin 0.1 = the family's delta 0.1
    with pytest.raises(ValueError, match="margin = 0"):
        judge_family([Member("x", diffs, margin=0)])


# -- the runs -----------------------------------------------------------------------------------

def _trial_rows(folder: Path) -> list[str]:
    return (folder / "trials.csv").read_text().splitlines()


def test_a_tiny_study_writes_its_runs_report_and_csvs(tiny: tuple[Path, Path]) -> None:
    _, out = tiny
    runs = sorted(p.name for p in out.iterdir() if p.is_dir() and p.name != "figures")
    # 1 rung x 2 learners x 2 seeds x (baseline + 2 improve_at)
    assert len(runs) == 12
    assert {n.rsplit("-", 1)[0] for n in runs} == {
        f"a-{m}-s{s}" for m in ("ps", "ps+bn", "q", "q+bn") for s in (0, 1)}
    report = (out / "report.md").read_text()
    for heading in ("## The family", "## The baselines before each improve_at",
                    "## The networks learned at each improve_at", "## Success per set"):
        assert heading in report
    assert sorted(p.name for p in (out / "figures").iterdir()) == [
        "study-low-energy-a-ps.png", "study-low-energy-a-q.png"]
    assert (out / "differences.csv").read_text().count("\n") == 1 + 8 * 2
    page = (out / "report.html").read_text()  # the same report as one page, figures inlined
    assert "<h2>The family" in page and page.count('src="data:image/png;base64,') == 2
    assert (out / "sets.csv").read_text().count("\n") == 1 + 12  # 60 trials: one set a run
    # `pursuit-bn report` (one config's report) points at the study command instead.
    before = report
    with pytest.raises(ValueError, match=r"a study's folder .*pursuit-bn study STUDY.toml"):
        report_command(out)
    assert (out / "report.md").read_text() == before


def test_each_run_with_the_improvement_is_its_baseline_up_to_improve_at(
        tiny: tuple[Path, Path], tmp_path: Path) -> None:
    study, out = tiny
    spec = read_study(study)
    from experiments.commands.study import study_jobs

    _, folders = study_jobs(spec, out)
    for (_, learner, at, seed), name in folders.items():
        if at is None:
            continue
        boosted = _trial_rows(out / name)
        baseline = _trial_rows(out / folders[(0, learner, None, seed)])
        assert boosted[:1 + at] == baseline[:1 + at]  # the header and trials 1..at
    # Every forked run is the same files as that run made on its own.
    for learner in spec.learners:
        for at, config in zip((None, *spec.improve_at),
                              spec.run_configs(0, learner.method), strict=True):
            alone = write_run(run(config, 1), tmp_path)
            forked = out / folders[(0, learner.method.name, at, 1)]
            assert alone.name == forked.name
            names = sorted(f.name for f in alone.iterdir() if f.name != "timing.json")
            assert names == sorted(f.name for f in forked.iterdir() if f.name != "timing.json")
            for name in names:
                assert (alone / name).read_bytes() == (forked / name).read_bytes(), name


def test_no_trial_of_a_job_runs_twice(tiny: tuple[Path, Path], tmp_path: Path,
                                     monkeypatch: pytest.MonkeyPatch) -> None:
    """Per job the prefix to trial 40 (a copy kept at 20), then +bn@20 from 20, +bn@40 and
    the baseline from 40: 40 + 40 + 20 + 20 trials, and the same files."""
    from experiments.run.runner import Runner

    study, out = tiny
    played: list[int] = []
    plain_run_trials = Runner.run_trials

    def counting(self: Runner, upto: int, **kwargs: object) -> None:
        played.append(upto - self.done)
        plain_run_trials(self, upto, **kwargs)  # type: ignore[arg-type]

    monkeypatch.setattr(Runner, "run_trials", counting)
    assert _study_cmd(study, tmp_path / "out", "--workers", "1") == 0
    assert sum(played) == 2 * 2 * (40 + 40 + 20 + 20)
    assert snapshot(tmp_path / "out") == snapshot(out)


def test_the_same_bytes_twice_and_after_removing_run_folders(
        tiny: tuple[Path, Path], tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    study, out = tiny
    again = tmp_path / "out"  # the same name: report.md shows the command
    assert _study_cmd(study, again, "--workers", "2") == 0
    assert snapshot(again) == snapshot(out)
    baseline = next(again.glob("a-ps-s0-*"))
    shutil.rmtree(baseline)  # a baseline and a run that forks from its prefix
    shutil.rmtree(sorted(again.glob("a-ps+bn-s0-*"))[0])
    (again / "report.md").unlink()
    capsys.readouterr()
    assert _study_cmd(study, again, "--workers", "1") == 0
    assert "2 runs done, 10 already complete" in capsys.readouterr().out
    assert snapshot(again) == snapshot(out)


@pytest.mark.slow
def test_a_dask_cluster_gives_the_same_bytes(tiny: tuple[Path, Path], tmp_path: Path) -> None:
    """The continuations at each improve_at from a prefix that stays on the cluster."""
    distributed = pytest.importorskip("distributed")
    from experiments.commands.study import run_study

    study, out = tiny
    with distributed.LocalCluster(n_workers=2, processes=True, threads_per_worker=1,
                                  dashboard_address=None) as cluster:
        outcome = run_study(read_study(study), tmp_path / "out", workers=1,
                            scheduler=cluster.scheduler_address, quiet=True)
    assert len(outcome.ran) == 12
    assert snapshot(tmp_path / "out") == snapshot(out)


def test_a_killed_study_resumes_to_the_same_bytes(tiny: tuple[Path, Path],
                                                  tmp_path: Path) -> None:
    study, out = tiny
    again = tmp_path / "out"
    argv = command("study", str(study), "--out", str(again), "--workers", "1", "--quiet")
    proc = subprocess.Popen(argv, cwd=ROOT, start_new_session=True,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        deadline = time.monotonic() + 120
        while not any((d / "run.json").exists() for d in again.glob("a-*")):
            assert proc.poll() is None, "the command ended before it could be killed"
            assert time.monotonic() < deadline
            time.sleep(0.01)
        os.killpg(proc.pid, signal.SIGKILL)
    finally:
        proc.wait()
    done = [d for d in again.glob("a-*") if (d / "run.json").exists()]
    assert 0 < len(done) < 12 and not (again / "report.md").exists()
    result = subprocess.run(argv, cwd=ROOT, capture_output=True, text=True, check=True)
    assert f"{len(done)} already complete" in result.stdout
    assert snapshot(again) == snapshot(out)


def test_the_example_study_file_reads(tmp_path: Path) -> None:
    spec = read_study(ROOT / "docs" / "examples" / "study.toml")
    assert len(spec.members()) == len(spec.rungs) * len(spec.learners) * 2 * 2
    assert spec.run_configs(0, spec.learners[1].method)[0].learning.alpha == 0.3


def test_a_folder_with_another_study_s_runs_is_refused(
        tiny: tuple[Path, Path], tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    _, out = tiny
    other = _study(tmp_path, TINY.replace("seed_start = 0", "seed_start = 5"))
    before = snapshot(out)
    assert _study_cmd(other, out, "--workers", "1") == 2
    assert "holds 12 run folders this command does not make" in capsys.readouterr().err
    assert snapshot(out) == before


def test_the_table_again_from_differences_csv_alone(
        tiny: tuple[Path, Path], capsys: pytest.CaptureFixture[str]) -> None:
    study, out = tiny
    spec = read_study(study)
    csv_path = out / "differences.csv"
    lines = table_from_csv(csv_path, spec)
    report = (out / "report.md").read_text()
    assert "\n".join(lines) in report
    assert sum(line.startswith("| low-energy (a)") for line in lines) == 8
    members = read_members(csv_path, spec)
    assert members_csv(members) == csv_path.read_text()  # repr floats round trip exactly
    assert study_table(spec, members) == lines
    capsys.readouterr()
    assert main(["study", "--table", str(csv_path), str(study)]) == 0
    assert capsys.readouterr().out == "\n".join(lines) + "\n"


def test_a_csv_of_another_study_is_refused(tiny: tuple[Path, Path], tmp_path: Path) -> None:
    study, out = tiny
    spec = read_study(study)
    text = (out / "differences.csv").read_text()
    for bad, expected in ((text.replace("@40 t51-60", "@40 t51-61"), "is not one of"),
                          ("\n".join(line for line in text.splitlines()
                                     if "@20 t21-30" not in line) + "\n", "no rows for member"),
                          (text.replace(",1,", ",7,", 1), "has seeds other than"),
                          ("member,seed\n", "the header is not")):
        path = tmp_path / "differences.csv"
        path.write_text(bad)
        with pytest.raises(ValueError, match=expected):
            read_members(path, spec)


def test_table_and_out_together_are_a_usage_error(tiny: tuple[Path, Path],
                                                  capsys: pytest.CaptureFixture[str]) -> None:
    study, out = tiny
    assert main(["study", "--table", str(out / "differences.csv"), str(study), "--out",
                 str(out)]) == 2
    assert "drop --out" in capsys.readouterr().err
    assert main(["study", str(study)]) == 2
    assert "give --out DIR" in capsys.readouterr().err
