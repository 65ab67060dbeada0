"""The environments as Stable-Baselines3 and PettingZoo expect (issue 24 items 1-2; issue 25
item 17): ``info["is_success"]`` on each episode's last step only, PettingZoo's ``max_cycles``,
``state()``/``state_space`` and ``render_mode="human"`` (PettingZoo's render, max-cycles and
state tests), and the refusals: ``step`` before ``reset``, reset options, extra agent keys."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("pettingzoo")

with warnings.catch_warnings():
    warnings.simplefilter("ignore", DeprecationWarning)
    from pettingzoo.test import max_cycles_test, render_test
    from pettingzoo.test.state_test import test_state as state_test
    from pettingzoo.test.state_test import test_state_space as state_space_test

from experiments.envs import PursuitEnv
from experiments.envs import parallel as envs_parallel
from experiments.envs.common import STATE_FIELDS
from experiments.envs.parallel import EA_CHOICES, PursuitParallelEnv, env, parallel_env

RUN_E = 11
CLOSE = {"sim.ea_start": [170.0, 250.0]}  # six runs east capture


def test_is_success_only_on_the_last_step_gymnasium() -> None:
    caught = PursuitEnv(CLOSE)
    _, info = caught.reset(seed=0)
    assert "is_success" not in info
    infos = [caught.step(RUN_E)[4] for _ in range(6)]
    assert ["is_success" in i for i in infos] == [False] * 5 + [True]
    assert infos[-1]["is_success"] is True
    tired = PursuitEnv({"sim.e_ca0": 10.0}, hold_actions=True)
    tired.reset(seed=0)
    _, _, terminated, truncated, info = tired.step(0)
    assert (terminated, truncated, info["is_success"]) == (False, True, False)
    limited = PursuitEnv(max_steps=3)
    limited.reset(seed=0)
    assert [limited.step(0)[4].get("is_success") for _ in range(3)] == [None, None, False]


def test_is_success_per_agent_in_the_parallel_env() -> None:
    both = PursuitParallelEnv(CLOSE, ea="agent")
    both.reset(seed=0)
    for _ in range(5):
        assert all("is_success" not in i for i in both.step({"ca": RUN_E, "ea": 0})[4].values())
    _, _, terminations, _, infos = both.step({"ca": RUN_E, "ea": 0})
    assert terminations == {"ca": True, "ea": True}
    assert {a: i["is_success"] for a, i in infos.items()} == {"ca": True, "ea": False}
    escaped = PursuitParallelEnv(ea="agent", max_cycles=2)
    escaped.reset(seed=0)
    escaped.step({"ca": 0, "ea": 0})
    infos = escaped.step({"ca": 0, "ea": 0})[4]
    assert {a: i["is_success"] for a, i in infos.items()} == {"ca": False, "ea": True}
    one = PursuitParallelEnv(CLOSE, ea="static")
    one.reset(seed=0)
    for _ in range(5):
        one.step({"ca": RUN_E})
    infos = one.step({"ca": RUN_E})[4]
    assert list(infos) == ["ca"] and infos["ca"]["is_success"] is True


def test_max_cycles_is_pettingzoos_name_and_max_steps_its_alias() -> None:
    max_cycles_test(envs_parallel)
    env_ = PursuitParallelEnv(max_steps=7)
    assert (env_.max_cycles, env_.max_steps) == (7, 7)
    assert PursuitParallelEnv(max_cycles=7, max_steps=7).max_cycles == 7
    with pytest.raises(ValueError, match="two names of one option"):
        PursuitParallelEnv(max_cycles=7, max_steps=8)
    with pytest.raises(ValueError, match="max_cycles = 0"):
        PursuitParallelEnv(max_cycles=0)


@pytest.mark.parametrize("ea", EA_CHOICES)
def test_state_and_state_space_pass_pettingzoos_state_test(ea: str) -> None:
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        aec = env(task="c", ea=ea, max_cycles=300)
        state_space_test(aec)
        state_test(aec, num_cycles=400)
    assert [str(w.message) for w in caught] == []


def test_state_holds_positions_velocities_energy_and_steps() -> None:
    both = PursuitParallelEnv(ea="agent")
    both.reset(seed=0)
    both.step({"ca": RUN_E, "ea": 7})  # the CA runs east, the EA walks west
    state = dict(zip(STATE_FIELDS, both.state().tolist(), strict=True))
    # The velocities are the action table's (cos and sin: 1e-16 off the axes).
    assert state == pytest.approx({"ca_x": 152.0, "ca_y": 250.0, "ca_vx": 2.0, "ca_vy": 0.0,
                                   "ea_x": 349.0, "ea_y": 250.0, "ea_vx": -1.0, "ea_vy": 0.0,
                                   "energy": 1997.0, "steps": 1.0}, abs=1e-12)
    assert both.state_space.contains(both.state())
    assert both.state_space.high[-1] == 2000.0  # every step costs at least 1
    static = PursuitParallelEnv(ea="static")
    static.reset(seed=0)
    static.step({"ca": RUN_E})
    assert static.state()[6:8].tolist() == [0.0, 0.0]


def test_render_test_passes_with_the_human_mode(monkeypatch: pytest.MonkeyPatch) -> None:
    # SDL's dummy driver gives the window a display without a screen, on any machine; the
    # window on a real X display is test_a_human_window_appears_under_xvfb's.
    monkeypatch.setenv("SDL_VIDEODRIVER", "dummy")
    render_test(lambda render_mode=None: env(task="c", ea="agent", render_mode=render_mode))
    human = PursuitEnv(render_mode="human")
    human.reset(seed=0)
    human.step(RUN_E)
    assert human.render() is None
    human.close()


WINDOW_SCRIPT = r"""
import os, sys
before = dict(os.environ)
from experiments.envs import PursuitEnv
from experiments.envs.parallel import PursuitParallelEnv
env = PursuitEnv(task="b", render_mode="human")
env.reset(seed=0)
for _ in range(3):
    env.step(11)
import pygame
assert pygame.display.get_driver() == "x11", pygame.display.get_driver()
assert pygame.display.get_surface().get_size() == (500, 560)
assert pygame.display.get_init()
print("window", pygame.display.get_surface().get_size(), flush=True)
env.close()
par = PursuitParallelEnv(task="b", ea="agent", render_mode="human")
par.reset(seed=0)
par.step({"ca": 11, "ea": 0})
assert pygame.display.get_surface().get_size() == (500, 560)
par.close()
assert dict(os.environ) == before, set(os.environ.items()) ^ set(before.items())
print("environ unchanged", flush=True)
"""


def test_a_human_window_appears_under_xvfb(tmp_path: Path) -> None:
    xvfb = shutil.which("Xvfb")
    if xvfb is None:
        pytest.skip("Xvfb is not installed (Debian's xvfb package; .ci/run installs it)")
    # -displayfd: Xvfb picks a free display and writes its number once it accepts clients (a
    # fixed number can collide with another server, and its socket file appears before the
    # server is ready).
    read_end, write_end = os.pipe()
    server = subprocess.Popen([xvfb, "-displayfd", str(write_end), "-screen", "0", "800x600x24",
                               "-nolisten", "tcp"], pass_fds=(write_end,),
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    os.close(write_end)
    try:
        with os.fdopen(read_end) as numbers:
            display = f":{numbers.readline().strip()}"
        assert display != ":", "Xvfb wrote no display number"
        child_env = {k: v for k, v in os.environ.items() if k != "SDL_VIDEODRIVER"}
        child_env["DISPLAY"] = display
        done = subprocess.run([sys.executable, "-c", WINDOW_SCRIPT], env=child_env,
                              cwd=Path(__file__).parents[2], capture_output=True, text=True,
                              timeout=120)
        assert done.returncode == 0, done.stderr
        assert done.stdout.split("\n")[:2] == ["window (500, 560)", "environ unchanged"]
        # With the server up, xwininfo would list the window; pygame's own answer above
        # (an x11 display surface of the frame's size) is the check that needs no X tools.
    finally:
        server.terminate()
        server.wait(timeout=10)


def test_without_a_display_the_human_mode_is_one_clear_error() -> None:
    child_env = {k: v for k, v in os.environ.items()
                 if k not in ("SDL_VIDEODRIVER", "DISPLAY", "WAYLAND_DISPLAY")}
    code = ("from experiments.envs import PursuitEnv\n"
            "try:\n    PursuitEnv(render_mode='human')\n"
            "except RuntimeError as e:\n    print(type(e).__name__, e)\n")
    done = subprocess.run([sys.executable, "-c", code], env=child_env, capture_output=True,
                          text=True, cwd=Path(__file__).parents[2], timeout=120)
    assert done.returncode == 0, done.stderr
    assert done.stdout.startswith("NoDisplayError render_mode='human' opens a window, but SDL "
                                  "finds no display"), done.stdout
    assert "render_mode='rgb_array'" in done.stdout


def test_step_before_reset_and_reset_options_are_refused() -> None:
    for fresh in (PursuitEnv(), PursuitParallelEnv(ea="agent")):
        with pytest.raises(RuntimeError, match=r"call reset\(\) first"):
            fresh.step(0) if isinstance(fresh, PursuitEnv) else fresh.step({"ca": 0, "ea": 0})
        fresh.reset(options={})
        fresh.reset(options=None)
        with pytest.raises(ValueError, match="must be None or a dict"):
            fresh.reset(options=5)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="unknown key 'start'"):
        PursuitEnv().reset(options={"start": 1})
    # PettingZoo's parallel_api_test resets with options={"options": 1} and expects it taken.
    PursuitParallelEnv().reset(options={"start": 1})


def test_extra_agent_keys_and_an_ea_action_for_a_strategy_are_refused() -> None:
    one = PursuitParallelEnv(ea="flee")
    one.reset(seed=0)
    with pytest.raises(ValueError, match="the EA is the 'flee' strategy here"):
        one.step({"ca": 0, "ea": 0})
    both = parallel_env(ea="agent")
    both.reset(seed=0)
    with pytest.raises(ValueError, match="'pursuer_0' not among this episode's agents"):
        both.step({"ca": 0, "ea": 0, "pursuer_0": 1})
    assert np.array_equal(both.step({"ca": 0, "ea": 0})[0]["ca"], both._observe()["ca"])
