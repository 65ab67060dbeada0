"""The Learner protocol: every built-in learner and a user's class satisfy it, by name too;
a state round-trip forks a run that continues byte for byte as the unforked one; bad names
and non-learners are one clear error."""

from __future__ import annotations

import copy
import pickle
import random
import re
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from learning_loop import run_trials

from learning import (
    BUILTIN_LEARNERS,
    Learner,
    LearningParams,
    SampleRecorder,
    learner_class,
    make_learner,
)
from sim import N_ACTIONS, N_STATES

HERE = Path(__file__).parent
USER = "my_learner:AverageReward"
SPECS = [*BUILTIN_LEARNERS, USER]


@pytest.fixture(autouse=True)
def _user_module_importable(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.syspath_prepend(str(HERE))


def fingerprint(driver: Any, results: list[Any]) -> bytes:
    """Everything observable: trial results, the value table, the whole state."""
    return pickle.dumps(([(r.success, r.steps, r.energy_left, r.events) for r in results],
                         driver.learner.value_table().tobytes(), driver.to_state()))


@pytest.mark.parametrize("spec", SPECS)
def test_every_learner_satisfies_the_protocol(spec: str) -> None:
    learner = make_learner(spec, LearningParams(), random.Random(0))
    assert isinstance(learner, Learner)
    table = learner.value_table()
    assert table.shape == (N_STATES, N_ACTIONS) and table.dtype == np.float64
    assert isinstance(learner.value_name, str)
    table[0, 0] = 1e9  # a copy: the learner's values are untouched
    assert learner.value_table()[0, 0] != 1e9


@pytest.mark.parametrize("spec", SPECS)
def test_a_fork_through_to_state_continues_byte_for_byte(spec: str) -> None:
    params = LearningParams()
    whole = SampleRecorder(make_learner(spec, params, random.Random(11)), params, until=6)
    ea = random.Random(5)
    run_trials(whole, 4, task="random", ea_rng=ea)
    state, ea_state = pickle.dumps(whole.to_state()), ea.getstate()
    copied = copy.deepcopy(whole)  # experiments/run.py forks by deepcopy today
    tail = run_trials(whole, 4, task="random", ea_rng=ea)
    expected = fingerprint(whole, tail)

    fork = SampleRecorder(make_learner(spec, params, random.Random()), params, until=6)
    fork.from_state(pickle.loads(state))
    ea.setstate(ea_state)
    assert fingerprint(fork, run_trials(fork, 4, task="random", ea_rng=ea)) == expected
    ea.setstate(ea_state)
    assert fingerprint(copied, run_trials(copied, 4, task="random", ea_rng=ea)) == expected


@pytest.mark.parametrize("spec", SPECS)
def test_the_state_shares_nothing_with_the_learner(spec: str) -> None:
    learner = make_learner(spec, LearningParams(), random.Random(3))
    run_trials(learner, 2)
    state = learner.to_state()
    frozen = pickle.dumps(state)
    run_trials(learner, 2)
    assert pickle.dumps(state) == frozen


def test_the_user_example_is_the_one_in_the_docs() -> None:
    docs = (HERE.parent.parent / "docs" / "learners.md").read_text()
    assert (HERE / "my_learner.py").read_text() in docs



def test_the_docs_python_blocks_compile() -> None:
    docs = (HERE.parent.parent / "docs" / "learners.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", docs, flags=re.S)
    assert len(blocks) >= 4
    for block in blocks:
        compile(block, "docs/learners.md", "exec")


@pytest.mark.parametrize(
    ("spec", "match"),
    [("qlearn", "must be one of ps, q, sarsa or package.module:Class"),
     ("no_such_module_xyz:Foo", "cannot import 'no_such_module_xyz'"),
     ("my_learner:Nope", "'my_learner' has no 'Nope'"),
     ("my_learner:N_STATES", "N_STATES is not a class"),
     ("collections:OrderedDict", "OrderedDict is not a learning.Learner: it has no select"),
     (":Foo", "package.module:Class"), (3, "must be a string")],
)
def test_bad_learner_names_are_one_clear_error(spec: Any, match: str) -> None:
    with pytest.raises(ValueError, match=match):
        learner_class(spec)


def test_a_learner_that_fails_to_build_is_one_clear_error(tmp_path: Path,
                                                          monkeypatch: pytest.MonkeyPatch,
                                                          ) -> None:
    (tmp_path / "broken_learner_mod.py").write_text(
        "from my_learner import AverageReward\n"
        "class Broken(AverageReward):\n"
        "    def __init__(self, params, rng):\n"
        "        raise RuntimeError('no GPU')\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    with pytest.raises(ValueError, match=r"Broken\(params, rng\) failed \(RuntimeError: no GPU"):
        make_learner("broken_learner_mod:Broken", LearningParams(), random.Random(0))
    sys.modules.pop("broken_learner_mod", None)
