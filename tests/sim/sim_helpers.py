"""What the sim tests share (imported as ``sim_helpers``, from this folder): a CA policy and
an EA that log every call, a trial played straight through the kernel (either loop) and all
it shows, the EA readings every loop test plays, and the Hypothesis strategy of worlds that
exercise the segment planner."""

from __future__ import annotations

import math
import random
from typing import Any

from hypothesis import strategies as st

from sim import N_ACTIONS, Event, TrialResult, WorldParams, make_escape_strategy
from sim.escape import EscapeStrategy
from sim.kernel import TrialKernel, prepare
from sim.sensing import SENSOR_LAYOUTS, SensorLayout
from sim.world import World

__all__ = ["READINGS", "Logged", "LoggedEA", "Outcome", "configs", "play"]


class Logged:
    """A CA policy: sticks to a favourite action with probability ``stick``, else uniform;
    logs every select (with its inputs) and every reward."""

    def __init__(self, seed: int, stick: float = 0.0) -> None:
        self.rng = random.Random(seed)
        self.stick = stick
        self.favourite = self.rng.randrange(N_ACTIONS)
        self.calls: list[Any] = []

    def select(self, inputs: tuple[int, ...]) -> int:
        action = self.favourite if self.rng.random() < self.stick else self.rng.randrange(
            N_ACTIONS)
        self.calls.append(("select", inputs, action))
        return action

    def reward(self, events: tuple[Event, ...]) -> None:
        self.calls.append(("reward", events))


class LoggedEA(EscapeStrategy):
    """Wraps a strategy and logs its calls (inputs, the action chosen)."""

    def __init__(self, inner: EscapeStrategy) -> None:
        super().__init__(inner.params)
        self.inner = inner
        self.uses_inputs = inner.uses_inputs  # type: ignore[misc]
        self.selects_every_step = inner.selects_every_step
        self.calls: list[tuple[tuple[int, ...], int]] = []

    def select(self, inputs: tuple[int, ...], rng: random.Random) -> int:
        action = self.inner.select(inputs, rng)
        self.calls.append((inputs, action))
        return action

    def velocities(self) -> tuple[tuple[float, float], ...]:
        return self.inner.velocities()


class Outcome:
    """Everything a trial shows: its result, the calls, the EA's rng afterwards and both
    bodies' final positions and velocities."""

    def __init__(self, result: TrialResult, policy: Logged, ea: LoggedEA, rng: random.Random,
                 world: World) -> None:
        self.result = result
        self.calls = policy.calls
        self.ea_calls = ea.calls
        self.rng_state = rng.getstate()
        self.bodies = (tuple(world.ca.position), tuple(world.ea.position),
                       tuple(world.ca.velocity), tuple(world.ea.velocity))

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Outcome) and vars(self) == vars(other)


def play(params: WorldParams, task: str, seed: int, *, layout: SensorLayout | None = None,
         stick: float = 0.0, segments: bool, check: bool = False) -> Outcome:
    """The trial driven straight through the kernel, so that the segment loop runs even where
    run_trial would play step by step (an agent that selects at every step)."""
    policy = Logged(seed, stick)
    ea = LoggedEA(make_escape_strategy(task, params))
    rng = random.Random(seed + 1)
    world = World(params)
    kernel = TrialKernel(prepare(params, layout), world, ea, rng)
    # With a policy the kernel hands back only once, at the end.
    assert list(kernel.play(policy.select, policy.reward, segments=segments, check=check)) == [None]
    assert kernel.done
    result = TrialResult(success=kernel.captured, steps=kernel.steps, energy_left=kernel.energy,
                         wall_touches=kernel.wall_touches, events=tuple(kernel.history),
                         first_seen=kernel.first_seen)
    return Outcome(result, policy, ea, rng, world)


#: Each EA with each of its readings: (task, WorldParams keys).
READINGS: list[tuple[str, dict[str, Any]]] = [
    ("static", {}),
    ("flee", {"flee_mode": "away3"}),
    ("flee", {"flee_mode": "all17"}),
    ("flee", {"flee_mode": "roulette"}),
    ("random", {"random_redraw": "on_change"}),
    ("random", {"random_redraw": "every_step"}),
    ("random", {"random_speed": "flee", "random_actions": "walk9"}),
    ("random", {"detect_trigger": "first", "wall_touch_trigger": "per_step"}),
    ("flee", {"run_speed": 3.0, "wall_touch_trigger": "per_step"}),
]


@st.composite
def configs(draw: st.DrawFn) -> WorldParams:
    """Worlds that exercise the planner: any Vr and near fraction, speeds up to the radius,
    starts anywhere (on boundary lines too), hold limits, integer and non-integer energies."""
    radius = 5.0
    speed = st.one_of(st.floats(0.05, radius * 0.999), st.sampled_from([0.25, 1.0, 2.0, 4.5]))
    vr = draw(st.one_of(st.floats(15.0, 400.0), st.sampled_from([140.0, 70.0, 35.5])))
    on_line = st.sampled_from([vr, 500.0 - vr, vr / 2, 10.0, 250.0])
    inside = st.one_of(st.floats(radius, 500.0 - radius), on_line)
    ca = (draw(inside), draw(inside))
    ea = draw(st.tuples(inside, inside).filter(lambda p: math.dist(p, ca) > 2 * radius + 1e-6))
    cost = st.one_of(st.sampled_from([1.0, 3.0, 0.7, 0.1]), st.floats(0.3, 5.0))
    integral = draw(st.booleans())
    e_ca0 = draw(st.sampled_from([600.0, 1500.0]) if integral else st.floats(20.0, 1200.0))
    e_run, e_walk, e_tired = draw(cost), draw(cost), draw(cost)
    if integral:
        e_run, e_walk, e_tired = (float(max(1, round(c))) for c in (e_run, e_walk, e_tired))
    flee_mode = draw(st.sampled_from(["away3", "all17", "roulette"]))
    random_speed = draw(st.sampled_from(["ca", "flee"]))
    # all17, roulette and the random EA at the flee speeds run at twice the flee speed,
    # which must stay below the radius.
    runs = flee_mode != "away3" or random_speed == "flee"
    flee_speed = draw(speed.filter(lambda v: v < radius / 2) if runs else speed)
    return WorldParams(
        vr=vr,
        near_fraction=draw(st.one_of(st.floats(0.05, 1.0), st.sampled_from([0.5, 1.0]))),
        sensor_layout=draw(st.sampled_from(sorted(SENSOR_LAYOUTS))),
        walk_speed=draw(speed),
        run_speed=draw(speed),
        flee_speed=flee_speed,
        flee_mode=flee_mode,
        random_redraw=draw(st.sampled_from(["on_change", "every_step"])),
        random_speed=random_speed,
        random_actions=draw(st.sampled_from(["all17", "walk9"])),
        detect_trigger=draw(st.sampled_from(["enter", "first"])),
        wall_touch_trigger=draw(st.sampled_from(["begin", "per_step"])),
        ca_start=ca,
        ea_start=ea,
        e_ca0=e_ca0,
        e_run=e_run,
        e_walk=e_walk,
        e_tired=e_tired,
        e_wall=draw(st.sampled_from([3.0, 0.0, 1.5])),
        hold_limit=draw(st.sampled_from([0, 1, 2, 7, 20, 57])),
        flee_weights=draw(st.sampled_from([(2.0, 1.0, 1.0), (1.0, 0.0, 0.0)])),
        reward_detect=draw(st.booleans()),
    )
