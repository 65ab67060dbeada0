"""The trial kernel's contract beyond the float-for-float tests: the fast raw-access path is on
with the installed pymunk, the step rules live in one function, every other function of sim/
is small, and a steppable trial pickles and copies mid-trial (in a wall contact too)."""

from __future__ import annotations

import ast
import copy
import pickle
import random
import subprocess
import sys
from pathlib import Path

import pytest

from sim import STAY, TrialStepper, World, WorldParams, make_escape_strategy
from sim.actions import ACTION_NAMES
from sim.world import RawAccess

SIM = Path(__file__).resolve().parents[2] / "sim"
#: The two declared hot functions (docs/segments.md, "The kernel"): the only ones of sim/
#: allowed above 80 lines (ruff's C901 is checked with only them exempted by noqa).
HOT = {("kernel.py", "play"), ("segments.py", "plan")}


def test_the_fast_raw_access_path_is_on() -> None:
    """With the installed pymunk the kernel calls Chipmunk directly; if pymunk renames its
    private handles this fails (and runs say so once on stderr)."""
    raw = World(WorldParams()).raw()
    assert isinstance(raw, RawAccess) and raw.fast
    assert raw.step.__class__.__name__ != "function"  # a cffi function, not Space.step


def test_the_slow_path_says_so_once_on_stderr() -> None:
    code = ("from sim import World, WorldParams\n"
            "from sim.world import raw_access\n"
            "w = World(WorldParams())\n"
            "raws = [raw_access(w.space, w.ca, w.ea, binding=None) for _ in range(3)]\n"
            "assert not any(r.fast for r in raws)\n"
            "assert World(WorldParams()).raw().fast\n")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          cwd=SIM.parent, check=True)
    lines = done.stderr.splitlines()
    assert len(lines) == 1 and "slower" in lines[0]


def test_functions_outside_the_hot_core_are_short() -> None:
    long = []
    for path in sorted(SIM.glob("*.py")):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
                lines = (node.end_lineno or node.lineno) - node.lineno + 1
                if lines > 80 and (path.name, node.name) not in HOT:
                    long.append(f"{path.name}:{node.name} ({lines} lines)")
    assert long == []


def test_the_step_rules_are_written_once() -> None:
    """The charge (E_- while touching a wall) and the event order appear in one module."""
    holders = [p.name for p in sorted(SIM.glob("*.py"))
               if "e_wall if log.ca_contacts" in p.read_text()
               or "events += see_events" in p.read_text()]
    assert holders == ["kernel.py"]


def play_out(trial: TrialStepper, moves: random.Random, held: bool) -> list[object]:
    out: list[object] = []
    while not trial.done:
        action = moves.randrange(17)
        events = trial.advance(action) if held else trial.step(action).events
        out.append((events, trial.steps, trial.energy, trial.ca_position, trial.ea_position,
                    trial.ca_inputs, trial.ea_inputs, trial.wall_touches))
    out.append(trial.result())
    return out


@pytest.mark.parametrize("task", ["static", "flee", "random"])
@pytest.mark.parametrize("held", [False, True])
@pytest.mark.parametrize("how", ["pickle", "deepcopy"])
def test_a_copy_mid_trial_continues_as_the_original(task: str, held: bool, how: str) -> None:
    params = WorldParams(ca_start=(30.0, 60.0), ea_start=(120.0, 90.0), e_ca0=600.0)
    trial = TrialStepper(params, make_escape_strategy(task, params), random.Random(5),
                         segments=held)
    moves = random.Random(11)
    for _ in range(40):
        if trial.done:
            break
        trial.advance(moves.randrange(17)) if held else trial.step(moves.randrange(17))
    twin = pickle.loads(pickle.dumps(trial)) if how == "pickle" else copy.deepcopy(trial)
    state = moves.getstate()
    original = play_out(trial, moves, held)
    moves.setstate(state)
    assert play_out(twin, moves, held) == original


@pytest.mark.parametrize("how", ["pickle", "deepcopy"])
def test_a_copy_taken_during_a_wall_contact_touches_no_wall_again(how: str) -> None:
    """pymunk saves no contact state: a copy that rebuilt the space from positions would
    begin the contact again (an extra wall touch); the replayed copy does not."""
    params = WorldParams(ca_start=(12.0, 250.0), e_ca0=300.0)
    west = ACTION_NAMES.index("walk_W")
    trial = TrialStepper(params, make_escape_strategy("static", params), random.Random(0))
    for _ in range(10):
        trial.step(west)
    assert trial.world.log.ca_contacts == 1 and trial.wall_touches == 1  # pressed in
    twin = pickle.loads(pickle.dumps(trial)) if how == "pickle" else copy.deepcopy(trial)
    assert twin.world.log.ca_contacts == 1
    for _ in range(20):
        a, b = trial.step(west), twin.step(west)
        assert a == b and a.wall_touches == 0
    trial.step(STAY), twin.step(STAY)
    assert twin.result() == trial.result() and twin.energy == trial.energy
