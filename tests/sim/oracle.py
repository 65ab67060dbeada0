"""The oracle: docs/design.md §2's step written plainly on pymunk's public API, one step per call,
with the actions chosen by the caller (the steppable trial of round 2, before the kernel). Nothing
in it is shared with sim.kernel but the tables (``prepare``), the sensing and the result type;
the tests play the kernel against it, float for float."""

from __future__ import annotations

import random

from sim.actions import N_ACTIONS, STAY
from sim.escape import EscapeStrategy
from sim.kernel import Event, prepare
from sim.params import WorldParams
from sim.sensing import inputs_of
from sim.stepper import StepResult
from sim.trial import TrialResult
from sim.world import World

__all__ = ["PlainTrial"]


class PlainTrial:
    """One trial, one step at a time.

    Each ``step(ca_action, ea_action=None)`` plays one time step of docs/design.md §2: the agents
    act (the CA plays ``ca_action``; the EA plays ``ea_action`` if given, else its
    ``EscapeStrategy`` selects with ``ea_rng`` when the paper's rule says so and keeps its
    action otherwise), ``space.step(1.0)``, the CA is charged, the step's events are found,
    and the end is checked. The caller selects for the CA; ``ca_must_select`` says when the
    paper's rule (inputs changed since the last step, the hold limit reached, or the first
    step) asks for a selection, so a caller that holds its action in between plays exactly
    ``run_trial``'s trial. An agent counts as having selected at a step when the rule asked
    for it or its action changed (that restarts its hold count).

    >>> import random
    >>> from sim import WorldParams, make_escape_strategy
    >>> params = WorldParams()
    >>> trial = PlainTrial(params, make_escape_strategy("flee", params), random.Random(0))
    >>> trial.ca_must_select, trial.ca_input_names
    (True, ('nothing',))
    >>> result = trial.step(3)  # walk east
    >>> result.done, result.energy, trial.steps
    (False, 1999.0, 1)
    """

    def __init__(
        self,
        params: WorldParams,
        escape: EscapeStrategy | None = None,
        ea_rng: random.Random | None = None,
        starts: tuple[tuple[float, float], tuple[float, float]] | None = None,
    ) -> None:
        self.params = params
        self.escape = escape
        self.ea_rng = ea_rng
        self._rules = rules = prepare(params)
        # Without a strategy (the caller plays the EA) it moves at the world's speeds.
        self._ea_velocity = escape.velocity_table if escape is not None else rules.ca_velocity
        # An EA that selects at every step has a hold limit of one step (as in run_trial).
        self._ea_hold = 1 if escape is not None and escape.selects_every_step else rules.hold
        self._world = World(params, starts=starts)  # obstacles too: the world builds them
        self._start()

    def reset(self, *, ea_rng: random.Random | None = None) -> None:
        """Start the trial again: both bodies at their starts, full energy, no history;
        ``ea_rng`` replaces the EA's random stream (an environment's seeding)."""
        if ea_rng is not None:
            self.ea_rng = ea_rng
        self._world.reset()
        self._start()

    def _start(self) -> None:
        self.steps = 0
        self.energy = self.params.e_ca0
        self.wall_touches = 0
        self.events: list[tuple[int, Event]] = []
        self.captured = False
        self.done = False
        self.ca_action = self.ea_action = STAY
        self._ca_held = self._ea_held = 0
        self._ca_changed = self._ea_changed = True  # the first step always selects
        (cx, cy), (ex, ey) = self._world.starts
        self.ca_inputs, self.ea_inputs, self.visible = self._rules.sensor.sense(cx, cy, ex, ey)
        self.first_seen = 0 if self.visible else -1

    # ---- what the caller may look at ----

    @property
    def ca_input_names(self) -> tuple[str, ...]:
        """The CA's current inputs, by the layout's state names."""
        names = self._rules.sensor.layout.state_names
        return tuple(names[i] for i in inputs_of(self.ca_inputs))

    @property
    def ea_input_names(self) -> tuple[str, ...]:
        """The EA's current inputs, by the layout's state names."""
        names = self._rules.sensor.layout.state_names
        return tuple(names[i] for i in inputs_of(self.ea_inputs))

    @property
    def ca_must_select(self) -> bool:
        """Whether the paper's rule asks the CA to select at the next step."""
        return self._must_select(self._ca_changed, self._ca_held, self._rules.hold)

    @property
    def ea_must_select(self) -> bool:
        """Whether the paper's rule asks the EA to select at the next step."""
        return self._must_select(self._ea_changed, self._ea_held, self._ea_hold)

    @property
    def ca_position(self) -> tuple[float, float]:
        """The CA's centre now."""
        x, y = self._world.ca.position
        return (x, y)

    @property
    def ea_position(self) -> tuple[float, float]:
        """The EA's centre now."""
        x, y = self._world.ea.position
        return (x, y)

    def result(self) -> TrialResult:
        """The trial so far, as ``run_trial`` reports it (without a trajectory)."""
        return TrialResult(
            success=self.captured,
            steps=self.steps,
            energy_left=self.energy,
            wall_touches=self.wall_touches,
            events=tuple(self.events),
            first_seen=self.first_seen,
        )

    @staticmethod
    def _must_select(changed: bool, held: int, hold: int) -> bool:
        return changed or held == hold

    # ---- one step ----

    def step(self, ca_action: int, ea_action: int | None = None) -> StepResult:
        """Play one step: the CA plays ``ca_action``; the EA plays ``ea_action``, or, when it
        is None, what its strategy selects (or keeps) by the paper's rule."""
        if self.done:
            raise RuntimeError("the trial has ended: call reset() first")
        for name, action in (("ca_action", ca_action), ("ea_action", ea_action)):
            if action is not None and not (isinstance(action, int) and 0 <= action < N_ACTIONS):
                raise ValueError(f"{name} = {action!r}: must be an action index 0..16")
        # 2. Select (the CA's by the caller), then the EA's.
        if self.ca_must_select or ca_action != self.ca_action:
            self._ca_held = 0
        self._ca_held += 1
        self.ca_action = ca_action
        self.ea_action = ea_action = self._ea_plays(ea_action)
        self._ca_changed = self._ea_changed = False
        cx, cy, ex, ey = self._act(ca_action, ea_action)
        events, touches = self._events(cx, cy, ex, ey)
        return StepResult(
            events=tuple(events),
            wall_touches=touches,
            ca_action=ca_action,
            ea_action=ea_action,
            ca_inputs=self.ca_inputs,
            ea_inputs=self.ea_inputs,
            visible=self.visible,
            energy=self.energy,
            captured=self.captured,
            done=self.done,
        )

    def _ea_plays(self, ea_action: int | None) -> int:
        """The EA's action of this step: the caller's, or its strategy's by the paper's rule
        (a static EA stays); its hold counter follows."""
        if ea_action is not None:
            if self.ea_must_select or ea_action != self.ea_action:
                self._ea_held = 0
            self._ea_held += 1
            return ea_action
        escape = self.escape
        if escape is None:
            raise ValueError("ea_action is None and this trial has no EA strategy")
        if not escape.uses_inputs:
            return STAY
        if self.ea_must_select:
            ea_action = escape.select(inputs_of(self.ea_inputs), self._rng())
            self._ea_held = 0
        else:
            ea_action = self.ea_action
        self._ea_held += 1
        return ea_action

    def _act(self, ca_action: int, ea_action: int) -> tuple[float, float, float, float]:
        """3. Act (every step: writing the velocity a body already has changes nothing) and
        4. charge; the positions after the step."""
        rules, world, log = self._rules, self._world, self._world.log
        world.ea.velocity = self._ea_velocity[ea_action]
        world.ca.velocity = rules.ca_velocity[ca_action]
        log.ca_dirty = log.ea_dirty = False
        world.space.step(1.0)
        self.steps += 1
        cx, cy = world.ca.position
        ex, ey = world.ea.position
        cost = rules.costs[ca_action]
        if log.ca_contacts > 0:
            cost += rules.e_wall
        self.energy = self.energy - cost if self.energy > cost else 0.0
        return cx, cy, ex, ey

    def _events(self, cx: float, cy: float, ex: float, ey: float) -> tuple[list[Event], int]:
        """5. The step's events (in docs/design.md §2's order) and wall touches; 7. whether it ends
        (a capture wins even when the energy ran out in the same step)."""
        rules, log = self._rules, self._world.log
        ca_inputs, ea_inputs, visible = rules.sensor.sense(cx, cy, ex, ey)
        self._ca_changed = ca_inputs != self.ca_inputs
        self._ea_changed = ea_inputs != self.ea_inputs
        events: list[Event] = []
        captured = log.captured
        if captured:
            events.extend(rules.capture_events)
        if visible and not self.visible:
            if self.first_seen < 0 or rules.detect_every:
                events.extend(rules.see_events)
            if self.first_seen < 0:
                self.first_seen = self.steps
        touches = log.wall_touches
        log.wall_touches = 0
        self.wall_touches += touches
        if rules.touch_event:
            events.extend([Event.WALL_TOUCH] * touches)
        if rules.touch_each and log.ca_contacts > 0:
            events.append(Event.WALL_TOUCH)
        if self.visible and not visible:
            events.extend(rules.lose_events)
        self.ca_inputs, self.ea_inputs, self.visible = ca_inputs, ea_inputs, visible
        self.events.extend((self.steps, e) for e in events)
        self.captured = captured
        self.done = captured or self.energy <= 0.0
        return events, touches

    def _rng(self) -> random.Random:
        if self.ea_rng is None:
            raise ValueError("the EA's strategy selects and this trial has no ea_rng")
        return self.ea_rng
