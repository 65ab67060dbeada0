"""The world's parameters (docs/design.md §2): one frozen, validated dataclass, named after the
paper's symbols where it has them. Fields marked (reconstruction) are our choices where the paper is
silent; each is a field so it can be swept and ablated."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

from sim.obstacles import Obstacle, check_obstacles
from sim.validation import (
    Choice,
    Constraint,
    Flag,
    Interval,
    check_declared,
    check_point,
    check_weights,
)

__all__ = [
    "DETECT_TRIGGERS",
    "FLEE_MODES",
    "RANDOM_ACTIONS",
    "RANDOM_REDRAWS",
    "RANDOM_SPEEDS",
    "SENSOR_LAYOUT_NAMES",
    "STARTS",
    "WALL_TOUCH_TRIGGERS",
    "WorldParams",
    "param",
]

#: The fleeing EA's readings (``sim.flee_mode``; docs/reconstruction.md, "Readings").
FLEE_MODES: tuple[str, ...] = ("away3", "all17", "roulette")
#: The random EA's readings (``sim.random_redraw``).
RANDOM_REDRAWS: tuple[str, ...] = ("on_change", "every_step")
#: The random EA's speeds (``sim.random_speed``) and action mixes (``sim.random_actions``).
RANDOM_SPEEDS: tuple[str, ...] = ("ca", "flee")
RANDOM_ACTIONS: tuple[str, ...] = ("all17", "walk9")
#: What triggers the detect reward (``sim.detect_trigger``) and the wall-touch reward
#: (``sim.wall_touch_trigger``).
DETECT_TRIGGERS: tuple[str, ...] = ("enter", "first")
WALL_TOUCH_TRIGGERS: tuple[str, ...] = ("begin", "per_step")
#: The sensor layouts (``sim.sensor_layout``), named here so that this module needs nothing of
#: ``sim.sensing``, which builds them (its ``SENSOR_LAYOUTS`` has exactly these keys).
SENSOR_LAYOUT_NAMES: tuple[str, ...] = ("split", "walls8", "other_split_walls8", "other16")
#: Where the bodies start (``sim.starts``).
STARTS: tuple[str, ...] = ("fixed", "random")
#: The constraint most numbers share (every per-step cost > 0, so every trial ends).
POSITIVE = Interval(0.0, low_open=True)


def param(default: Any, doc: str, allowed: str | Constraint, also: str = "", *,
          omit_default: bool = False) -> Any:
    """A dataclass field with its one-line meaning and allowed range (``pursuit-bn config``):
    a constraint (``sim.validation.Interval``, ...) giving the text and the check
    (``check_declared``), or a text alone for a structured value checked by hand. ``also``:
    the text of a cross-field rule the class checks by hand (``"< radius"``), appended to the
    constraint's (after a space when it opens with a parenthesis, else after a comma).
    ``omit_default``: a key added after the golden digests (issue 26's readings) is left out of
    a run's resolved config while it has its default."""
    if isinstance(allowed, str):
        rule, text = None, allowed
    else:
        rule, text = allowed, allowed.allowed
    if also:
        text += f" {also}" if also.startswith("(") else f", {also}"
    return field(default=default, metadata={"doc": doc, "allowed": text, "constraint": rule,
                                            "omit_default": omit_default})


@dataclass(frozen=True)
class WorldParams:
    """Everything that defines the physical world and the reward events.

    Units: one unit is the distance an agent walks in one time step (the paper's definition).
    Coordinates: origin at the south-west corner, y up (north).
    """

    arena_size: float = param(500.0, "side of the square arena (paper)", POSITIVE,
                             "> 2 * radius")
    radius: float = param(5.0, "radius of the CA and EA bodies (paper)", POSITIVE,
                         "< arena_size / 2")
    walk_speed: float = param(1.0, "low speed, units per step (paper: 1)", POSITIVE,
                             "< radius")
    run_speed: float = param(
        2.0,
        "high speed, units per step (reconstruction: the paper gives none; 3 is a candidate, "
        "E_run = 3 * E_walk)",
        POSITIVE,
        "< radius",
    )
    vr: float = param(140.0, "sensor range Vr (paper)", POSITIVE)
    near_fraction: float = param(
        0.5, "'near' means within near_fraction * Vr (reconstruction)",
        Interval(0.0, 1.0, low_open=True),
    )
    sensor_layout: str = param(
        "other16",
        "the agents' 25 inputs (reconstruction of 'CA and EA can detect the other agent or a "
        "wall within distance Vr', with the paper's 26 network nodes): split = the other agent "
        "in 8 sectors x near/far, the 4 walls x near/far, nothing; walls8 = the other agent in "
        "8 sectors, a wall within Vr along each of the 8 move directions x near/far, nothing; "
        "other_split_walls8 = the other agent in 8 sectors x near/far, a wall within Vr along "
        "each of the 8 directions, nothing; other16 = the other agent in 16 sectors (no "
        "near/far), the 4 walls x near/far, nothing (docs/reconstruction.md, Readings)",
        Choice(SENSOR_LAYOUT_NAMES),
    )
    ca_start: tuple[float, float] = param(
        (150.0, 250.0), "CA start position, every trial (reconstruction)", "inside the arena"
    )
    ea_start: tuple[float, float] = param(
        (350.0, 250.0), "EA start position, every trial (reconstruction)", "inside the arena"
    )
    e_ca0: float = param(2000.0, "CA's initial energy E_ca0 (paper)", POSITIVE)
    e_run: float = param(3.0, "energy per step running E_run (paper)", POSITIVE)
    e_walk: float = param(1.0, "energy per step walking E_walk (paper)", POSITIVE)
    e_tired: float = param(1.0, "energy per step staying E_tired (paper)", POSITIVE)
    e_wall: float = param(3.0, "extra energy per step in contact with a wall E_- (paper)",
                          Interval(0.0))
    hold_limit: int = param(
        20,
        "select anew after this many steps with unchanged inputs; 0 = never (reconstruction, "
        "calibrated: docs/reconstruction.md)",
        Interval(0, integer=True),
    )
    reward_capture: bool = param(True, "positive reward on capture (paper)", Flag())
    reward_detect: bool = param(
        True, "positive reward when the EA comes within Vr (reconstruction)", Flag()
    )
    reward_wall_touch: bool = param(
        True, "negative reward when a CA-wall contact begins (reconstruction)", Flag()
    )
    detect_trigger: str = param(
        "enter",
        "what triggers the detect reward (reconstruction of 'positive reward when it detects "
        "... a target'): enter = every time the EA comes within Vr; first = only the first "
        "time in a trial",
        Choice(DETECT_TRIGGERS),
        omit_default=True,
    )
    wall_touch_trigger: str = param(
        "begin",
        "what triggers the wall-touch reward (reconstruction of 'negative reward when it "
        "touches a wall'): begin = once when a CA-wall contact begins; per_step = at every "
        "step the CA is in contact with a wall (once a step)",
        Choice(WALL_TOUCH_TRIGGERS),
        omit_default=True,
    )
    reward_lose_sight: bool = param(
        True, "negative reward when the EA leaves Vr (reconstruction)", Flag()
    )
    flee_mode: str = param(
        "away3",
        "flee EA (task b) while it detects the CA (reconstruction of 'EA selects actions "
        "stochastically in proportion to the strength of each state-action pair to escape from "
        "CA'): away3 = straight away or one of its two neighbouring directions by "
        "flee_weights, walking at flee_speed; all17 = any of the 17 actions, each move weighted "
        "1 + cos(its angle to straight away), stay weighted 1, walking at flee_speed and "
        "running at 2 * flee_speed; roulette = the paper's roulette over the EA's own fixed "
        "strength table of (input, action) pairs, every current input included (walls too), "
        "walking at flee_speed and running at 2 * flee_speed (sim.escape.roulette_strengths)",
        Choice(FLEE_MODES),
    )
    flee_weights: tuple[float, float, float] = param(
        (2.0, 1.0, 1.0),
        "flee EA, away3: roulette weights of straight away, and each neighbouring direction "
        "(reconstruction)",
        "3 numbers >= 0, sum > 0",
    )
    flee_speed: float = param(
        0.25,
        "flee EA: walking speed while fleeing, units per step; all17 and roulette run at "
        "twice it, and so does the random EA at random_speed = flee (reconstruction, "
        "calibrated: docs/reconstruction.md; the literal reading is the walk speed 1)",
        POSITIVE,
        "< radius (all17, roulette, random_speed flee: 2 * flee_speed < radius)",
    )
    random_redraw: str = param(
        "on_change",
        "random EA (task c; reconstruction of 'it selects actions randomly'): on_change = a new "
        "uniform action when its inputs change or at the hold limit (the paper's rule for every "
        "agent); every_step = a new uniform action every step",
        Choice(RANDOM_REDRAWS),
    )
    random_speed: str = param(
        "ca",
        "random EA (task c): its speeds (reconstruction of 'every agent has high speed, low "
        "speed and staying'): ca = the CA's, walk_speed and run_speed; flee = the flee EA's, "
        "walking at flee_speed and running at 2 * flee_speed",
        Choice(RANDOM_SPEEDS),
        "(flee: 2 * flee_speed < radius)",
        omit_default=True,
    )
    random_actions: str = param(
        "all17",
        "random EA (task c): the actions it draws from, uniformly: all17 = all 17 (stay, walk "
        "and run in 8 directions); walk9 = stay or walk in 8 directions (never runs, as the "
        "away3 flee EA)",
        Choice(RANDOM_ACTIONS),
        omit_default=True,
    )

    obstacles: tuple[Obstacle, ...] = param(
        (),
        "static obstacles, walls in every sense the arena's are (a touch, E_-, the wall "
        "inputs by rays: docs/design.md §9): a list of tables {kind = \"polygon\", points = "
        "[[x, y], ...]} (convex, corners in order) or {kind = \"segment\", points = [[x, y], "
        "[x, y]], thickness = t} (a rectangle t wide around the segment)",
        "inside the arena, clear of the starts, not degenerate",
        omit_default=True,
    )
    starts: str = param(
        "fixed",
        "fixed = every trial at ca_start and ea_start (the paper); random = each trial's starts "
        "drawn uniformly from a stream of their own, clear of the obstacles and at least "
        "start_distance apart (recorded in trials.csv)",
        Choice(STARTS),
        omit_default=True,
    )
    start_distance: float = param(
        0.0, "random starts: the least distance between the two centres (and always more "
        "than 2 * radius)", Interval(0.0), "< arena_size", omit_default=True,
    )

    def __post_init__(self) -> None:
        check_declared(self, "sim")  # every field declared with a constraint
        # What is left is checked by hand: rules across fields, and structured values.
        # Cross-field: the body must fit in the arena.
        if not self.radius < self.arena_size / 2:
            raise ValueError(f"sim.radius = {self.radius:g}: must be < arena_size / 2 = "
                             f"{self.arena_size / 2:g}")
        # Cross-field: faster than the radius per step and a body could pass through a wall in
        # one step.
        for name in ("walk_speed", "run_speed", "flee_speed"):
            if not getattr(self, name) < self.radius:
                raise ValueError(f"sim.{name} = {getattr(self, name):g}: must be < radius = "
                                 f"{self.radius:g}")
        # Structured (a point inside the arena, which depends on arena_size and radius).
        inside = (self.radius, self.arena_size - self.radius)
        ca = check_point("sim.ca_start", self.ca_start, low=inside[0], high=inside[1])
        ea = check_point("sim.ea_start", self.ea_start, low=inside[0], high=inside[1])
        # Cross-field: the two starts apart.
        if math.dist(ca, ea) <= 2 * self.radius:
            raise ValueError(
                f"sim.ca_start = {list(ca)} and sim.ea_start = {list(ea)}: the bodies must not "
                f"touch at the start (centres more than 2 * radius = {2 * self.radius:g} apart)"
            )
        set_ = object.__setattr__
        set_(self, "ca_start", ca)
        set_(self, "ea_start", ea)
        self._check_layout(ca, ea)
        # Structured (a list of weights).
        set_(self, "flee_weights", check_weights("sim.flee_weights", self.flee_weights, length=3))
        # Cross-field: an EA that runs runs at twice flee_speed.
        for key, value, running in (("flee_mode", self.flee_mode, ("all17", "roulette")),
                                    ("random_speed", self.random_speed, ("flee",))):
            if value in running and not 2 * self.flee_speed < self.radius:
                raise ValueError(
                    f"sim.flee_speed = {self.flee_speed:g}: with sim.{key} = \"{value}\" the "
                    f"EA runs at 2 * flee_speed = {2 * self.flee_speed:g}, which must be < "
                    f"radius = {self.radius:g}"
                )

    def _check_layout(self, ca: tuple[float, float], ea: tuple[float, float]) -> None:
        """The obstacles (structured: sim.obstacles validates them against the arena and the
        fixed starts) and start_distance (cross-field: below arena_size)."""
        starts = {"sim.ca_start": ca, "sim.ea_start": ea} if self.starts == "fixed" else {}
        object.__setattr__(self, "obstacles", check_obstacles(
            "sim.obstacles", self.obstacles, self.arena_size, self.radius, starts))
        if not self.start_distance < self.arena_size:
            raise ValueError(f"sim.start_distance = {self.start_distance:g}: must be < "
                             f"arena_size = {self.arena_size:g}")

    @property
    def near(self) -> float:
        """The 'near' distance: near_fraction * Vr."""
        return self.near_fraction * self.vr
