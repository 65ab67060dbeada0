"""A steppable trial: the trial kernel (``sim.kernel``) driven by the caller's actions, one step
or one held decision per call, for environments (Gymnasium, PettingZoo) and anything else that
cannot hand the loop a ``Policy``. It plays ``run_trial``'s trial, float for float, for the
same actions (tests/sim/test_sim_stepper.py), and it pickles and copies mid-trial: a copy is
rebuilt from the parameters, the EA's stream at the start and the commands so far, since
pymunk does not save Chipmunk's contact state."""

from __future__ import annotations

import random
from dataclasses import dataclass
from typing import Any

from sim.actions import N_ACTIONS
from sim.escape import EscapeStrategy
from sim.kernel import NO_LIMIT, Event, TrialKernel, TrialRules, trial_rules
from sim.params import WorldParams
from sim.sensing import inputs_of
from sim.trial import TrialResult
from sim.world import Starts, World

__all__ = ["StepResult", "TrialStepper"]


@dataclass(frozen=True)
class StepResult:
    """What one step did. Inputs are bit masks (``sim.sensing.inputs_of`` lists them)."""

    #: The reward events of the step, in ``Event`` order (the enabled ones only).
    events: tuple[Event, ...]
    #: New CA-wall contacts in the step, counted whether or not they are rewarded.
    wall_touches: int
    #: The actions the two agents played in the step.
    ca_action: int
    ea_action: int
    #: Both agents' inputs after the step, and whether they see each other.
    ca_inputs: int
    ea_inputs: int
    visible: bool
    #: The CA's energy after the step.
    energy: float
    #: The CA touched the EA in this step (the trial ends, a success).
    captured: bool
    #: The trial ended: captured, or the energy is exhausted.
    done: bool


class TrialStepper(TrialKernel):
    """One trial, played by the caller's actions.

    ``step(ca_action, ea_action=None)`` plays one time step of docs/design.md §2; ``advance`` plays
    world steps with the CA's action held until the paper's rule asks the CA to select, the
    trial ends or a given step (with ``segments=True`` in segments between: the paper's held
    actions at ``run_trial``'s speed). The EA plays ``ea_action`` if given, else its
    ``EscapeStrategy`` selects with ``ea_rng`` when the paper's rule says so. The state after
    a call is in ``TrialKernel``'s attributes (``steps``, ``energy``, ``cx``... ,
    ``ca_must_select``); a caller that selects only when ``ca_must_select`` is true and
    holds its action in between plays exactly ``run_trial``'s trial. An agent counts as
    having selected at a step when the rule asked for it or its action changed (that
    restarts its hold count).

    >>> import random
    >>> from sim import WorldParams, make_escape_strategy
    >>> params = WorldParams()
    >>> trial = TrialStepper(params, make_escape_strategy("flee", params), random.Random(0))
    >>> trial.ca_must_select, trial.ca_input_names
    (True, ('nothing',))
    >>> result = trial.step(3)  # walk east
    >>> result.done, result.energy, trial.steps
    (False, 1999.0, 1)
    """

    __slots__ = (
        "_commands",
        "_ea_missing",
        "_events",
        "_game",
        "_own_rules",
        "_segments",
        "_start_rng",
        "params",
    )

    def __init__(
        self,
        params: WorldParams,
        escape: EscapeStrategy | None = None,
        ea_rng: random.Random | None = None,
        *,
        segments: bool = False,
        rules: TrialRules | None = None,
        world: World | None = None,
        starts: Starts | None = None,
    ) -> None:
        self.params = params
        self._segments = segments
        self._own_rules = rules is not None
        rules = trial_rules(params) if rules is None else rules
        if world is None:
            world = World(params, starts=starts)
        super().__init__(rules, world, escape, ea_rng)
        self._begin()

    def _begin(self) -> None:
        self._events: list[Event] = []
        self._commands: list[tuple[int, int, int]] = []
        self._start_rng = None if self.ea_rng is None else self.ea_rng.getstate()
        escape = self.escape
        # Why the EA cannot play by its strategy here ("": it can), checked once a trial.
        self._ea_missing = (
            "ea_action is None and this trial has no EA strategy" if escape is None
            else "the EA's strategy selects and this trial has no ea_rng"
            if self.ea_rng is None and escape.uses_inputs else "")
        single = self.rules.hold == 1 or (escape is not None and escape.uses_inputs
                                          and escape.selects_every_step)
        self._game = self.play(None, self._events.extend,
                               segments=self._segments and not single)
        next(self._game)

    def reset(self, *, ea_rng: random.Random | None = None, starts: Starts | None = None) -> None:
        """Start the trial again: both bodies at ``starts`` (default: the fixed ones), full
        energy, no history; ``ea_rng`` replaces the EA's random stream (an environment's
        seeding)."""
        self._game.close()
        self.world.reset(starts)
        TrialKernel.__init__(self, self.rules, self.world, self.escape,
                             self.ea_rng if ea_rng is None else ea_rng)
        self._begin()

    def advance(self, ca_action: int, ea_action: int | None = None,
                until: int = NO_LIMIT) -> tuple[Event, ...]:
        """Play world steps, at least one, with the CA playing ``ca_action`` until the paper's
        rule asks it to select, the trial ends, or step ``until`` is played; the reward
        events of those steps, in order. The EA plays ``ea_action``, or, when it is None,
        what its strategy selects (or keeps) by the paper's rule."""
        if self.done:
            raise RuntimeError("the trial has ended: call reset() first")
        if ca_action.__class__ is not int or not 0 <= ca_action < N_ACTIONS:
            raise ValueError(f"ca_action = {ca_action!r}: must be an action index 0..16")
        if ea_action is None:
            if self._ea_missing:
                raise ValueError(self._ea_missing)
            command = (ca_action, -1, until)
        elif ea_action.__class__ is not int or not 0 <= ea_action < N_ACTIONS:
            raise ValueError(f"ea_action = {ea_action!r}: must be an action index 0..16")
        else:
            command = (ca_action, ea_action, until)
        self._commands.append(command)
        self._game.send(command)
        events = self._events
        if not events:
            return ()
        played = tuple(events)
        events.clear()
        return played

    def step(self, ca_action: int, ea_action: int | None = None) -> StepResult:
        """Play one step: the CA plays ``ca_action``; the EA plays ``ea_action``, or, when it
        is None, what its strategy selects (or keeps) by the paper's rule."""
        touches = self.wall_touches
        events = self.advance(ca_action, ea_action, self.steps + 1)
        return StepResult(
            events=events, wall_touches=self.wall_touches - touches,
            ca_action=self.ca_action, ea_action=self.ea_action,
            ca_inputs=self.ca_inputs, ea_inputs=self.ea_inputs, visible=self.visible,
            energy=self.energy, captured=self.captured, done=self.done)

    # ---- what the caller may look at ----

    @property
    def ca_input_names(self) -> tuple[str, ...]:
        """The CA's current inputs, by the layout's state names."""
        names = self.rules.sensor.layout.state_names
        return tuple(names[i] for i in inputs_of(self.ca_inputs))

    @property
    def ea_input_names(self) -> tuple[str, ...]:
        """The EA's current inputs, by the layout's state names."""
        names = self.rules.sensor.layout.state_names
        return tuple(names[i] for i in inputs_of(self.ea_inputs))

    @property
    def ca_position(self) -> tuple[float, float]:
        """The CA's centre now."""
        return (self.cx, self.cy)

    @property
    def ea_position(self) -> tuple[float, float]:
        """The EA's centre now."""
        return (self.ex, self.ey)

    def result(self) -> TrialResult:
        """The trial so far, as ``run_trial`` reports it (without a trajectory)."""
        return TrialResult(success=self.captured, steps=self.steps, energy_left=self.energy,
                           wall_touches=self.wall_touches, events=tuple(self.history),
                           first_seen=self.first_seen)

    # ---- pickling and copying: rebuilt, then replayed ----

    def __getstate__(self) -> dict[str, Any]:
        if self._own_rules:
            raise TypeError("a TrialStepper built with its own rules cannot be pickled")
        return {"params": self.params, "escape": self.escape, "start_rng": self._start_rng,
                "segments": self._segments, "commands": list(self._commands),
                "starts": self.world.starts}

    def __setstate__(self, state: dict[str, Any]) -> None:
        rng = None
        if state["start_rng"] is not None:
            rng = random.Random()
            rng.setstate(state["start_rng"])
        TrialStepper.__init__(self, state["params"], state["escape"], rng,
                              segments=state["segments"], starts=state.get("starts"))
        for ca_action, ea, until in state["commands"]:
            self.advance(ca_action, None if ea < 0 else ea, until)
