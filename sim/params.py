"""The world's parameters (docs/design.md §2): one frozen, validated dataclass, named after the
paper's symbols where it has them. Fields marked (reconstruction) are our choices where the paper is
silent; each is a field so it can be swept and ablated."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

from sim.obstacles import Obstacle, check_obstacles
from sim.validation import (
    Constraint,
    check_bool,
    check_choice,
    check_int,
    check_number,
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


def param(default: Any, doc: str, allowed: str | Constraint, *,
          omit_default: bool = False) -> Any:
    """A dataclass field with its one-line meaning and allowed range (``pursuit-bn config``):
    a text, or a constraint (``sim.validation.Interval``, ...) giving the text and the check
    (``check_declared``). ``omit_default``: a key added after the golden digests (issue 26's
    readings) is left out of a run's resolved config while it has its default."""
    rule, text = (None, allowed) if isinstance(allowed, str) else (allowed, allowed.allowed)
    return field(default=default, metadata={"doc": doc, "allowed": text, "constraint": rule,
                                            "omit_default": omit_default})


@dataclass(frozen=True)
class WorldParams:
    """Everything that defines the physical world and the reward events.

    Units: one unit is the distance an agent walks in one time step (the paper's definition).
    Coordinates: origin at the south-west corner, y up (north).
    """

    arena_size: float = param(500.0, "side of the square arena (paper)", "> 2 * radius")
    radius: float = param(5.0, "radius of the CA and EA bodies (paper)", "> 0, < arena_size / 2")
    walk_speed: float = param(1.0, "low speed, units per step (paper: 1)", "> 0, < radius")
    run_speed: float = param(
        2.0,
        "high speed, units per step (reconstruction: the paper gives none; 3 is a candidate, "
        "E_run = 3 * E_walk)",
        "> 0, < radius",
    )
    vr: float = param(140.0, "sensor range Vr (paper)", "> 0")
    near_fraction: float = param(
        0.5, "'near' means within near_fraction * Vr (reconstruction)", "> 0, <= 1"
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
        "split, walls8, other_split_walls8, other16",
    )
    ca_start: tuple[float, float] = param(
        (150.0, 250.0), "CA start position, every trial (reconstruction)", "inside the arena"
    )
    ea_start: tuple[float, float] = param(
        (350.0, 250.0), "EA start position, every trial (reconstruction)", "inside the arena"
    )
    e_ca0: float = param(2000.0, "CA's initial energy E_ca0 (paper)", "> 0")
    e_run: float = param(3.0, "energy per step running E_run (paper)", "> 0")
    e_walk: float = param(1.0, "energy per step walking E_walk (paper)", "> 0")
    e_tired: float = param(1.0, "energy per step staying E_tired (paper)", "> 0")
    e_wall: float = param(3.0, "extra energy per step in contact with a wall E_- (paper)", ">= 0")
    hold_limit: int = param(
        20,
        "select anew after this many steps with unchanged inputs; 0 = never (reconstruction, "
        "calibrated: docs/reconstruction.md)",
        "integer >= 0",
    )
    reward_capture: bool = param(True, "positive reward on capture (paper)", "true/false")
    reward_detect: bool = param(
        True, "positive reward when the EA comes within Vr (reconstruction)", "true/false"
    )
    reward_wall_touch: bool = param(
        True, "negative reward when a CA-wall contact begins (reconstruction)", "true/false"
    )
    detect_trigger: str = param(
        "enter",
        "what triggers the detect reward (reconstruction of 'positive reward when it detects "
        "... a target'): enter = every time the EA comes within Vr; first = only the first "
        "time in a trial",
        "enter, first",
        omit_default=True,
    )
    wall_touch_trigger: str = param(
        "begin",
        "what triggers the wall-touch reward (reconstruction of 'negative reward when it "
        "touches a wall'): begin = once when a CA-wall contact begins; per_step = at every "
        "step the CA is in contact with a wall (once a step)",
        "begin, per_step",
        omit_default=True,
    )
    reward_lose_sight: bool = param(
        True, "negative reward when the EA leaves Vr (reconstruction)", "true/false"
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
        "away3, all17, roulette",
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
        "> 0, < radius (all17, roulette, random_speed flee: 2 * flee_speed < radius)",
    )
    random_redraw: str = param(
        "on_change",
        "random EA (task c; reconstruction of 'it selects actions randomly'): on_change = a new "
        "uniform action when its inputs change or at the hold limit (the paper's rule for every "
        "agent); every_step = a new uniform action every step",
        "on_change, every_step",
    )
    random_speed: str = param(
        "ca",
        "random EA (task c): its speeds (reconstruction of 'every agent has high speed, low "
        "speed and staying'): ca = the CA's, walk_speed and run_speed; flee = the flee EA's, "
        "walking at flee_speed and running at 2 * flee_speed",
        "ca, flee (flee: 2 * flee_speed < radius)",
        omit_default=True,
    )
    random_actions: str = param(
        "all17",
        "random EA (task c): the actions it draws from, uniformly: all17 = all 17 (stay, walk "
        "and run in 8 directions); walk9 = stay or walk in 8 directions (never runs, as the "
        "away3 flee EA)",
        "all17, walk9",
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
        "fixed, random",
        omit_default=True,
    )
    start_distance: float = param(
        0.0, "random starts: the least distance between the two centres (and always more "
        "than 2 * radius)", ">= 0, < arena_size", omit_default=True,
    )

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        set_(
            self,
            "arena_size",
            check_number("sim.arena_size", self.arena_size, low=0.0, low_open=True),
        )
        set_(
            self,
            "radius",
            check_number(
                "sim.radius",
                self.radius,
                low=0.0,
                high=self.arena_size / 2,
                low_open=True,
                high_open=True,
            ),
        )
        # Faster than the radius per step and a body could pass through a wall in one step.
        for name in ("walk_speed", "run_speed", "flee_speed"):
            set_(
                self,
                name,
                check_number(
                    f"sim.{name}",
                    getattr(self, name),
                    low=0.0,
                    high=self.radius,
                    low_open=True,
                    high_open=True,
                ),
            )
        set_(self, "vr", check_number("sim.vr", self.vr, low=0.0, low_open=True))
        set_(
            self,
            "near_fraction",
            check_number("sim.near_fraction", self.near_fraction, low=0.0, high=1.0, low_open=True),
        )
        inside = (self.radius, self.arena_size - self.radius)
        ca = check_point("sim.ca_start", self.ca_start, low=inside[0], high=inside[1])
        ea = check_point("sim.ea_start", self.ea_start, low=inside[0], high=inside[1])
        if math.dist(ca, ea) <= 2 * self.radius:
            raise ValueError(
                f"sim.ca_start = {list(ca)} and sim.ea_start = {list(ea)}: the bodies must not "
                f"touch at the start (centres more than 2 * radius = {2 * self.radius:g} apart)"
            )
        set_(self, "ca_start", ca)
        set_(self, "ea_start", ea)
        self._check_layout(ca, ea)
        set_(self, "e_ca0", check_number("sim.e_ca0", self.e_ca0, low=0.0, low_open=True))
        # Every per-step cost > 0, so every trial ends.
        for name in ("e_run", "e_walk", "e_tired"):
            set_(
                self, name, check_number(f"sim.{name}", getattr(self, name), low=0.0, low_open=True)
            )
        set_(self, "e_wall", check_number("sim.e_wall", self.e_wall, low=0.0))
        check_int("sim.hold_limit", self.hold_limit, low=0)
        for name in ("reward_capture", "reward_detect", "reward_wall_touch", "reward_lose_sight"):
            check_bool(f"sim.{name}", getattr(self, name))
        set_(self, "flee_weights", check_weights("sim.flee_weights", self.flee_weights, length=3))
        check_choice("sim.sensor_layout", self.sensor_layout, SENSOR_LAYOUT_NAMES)
        check_choice("sim.flee_mode", self.flee_mode, FLEE_MODES)
        check_choice("sim.random_redraw", self.random_redraw, RANDOM_REDRAWS)
        check_choice("sim.random_speed", self.random_speed, RANDOM_SPEEDS)
        check_choice("sim.random_actions", self.random_actions, RANDOM_ACTIONS)
        check_choice("sim.detect_trigger", self.detect_trigger, DETECT_TRIGGERS)
        check_choice("sim.wall_touch_trigger", self.wall_touch_trigger, WALL_TOUCH_TRIGGERS)
        for key, value, running in (("flee_mode", self.flee_mode, ("all17", "roulette")),
                                    ("random_speed", self.random_speed, ("flee",))):
            if value in running and not 2 * self.flee_speed < self.radius:
                raise ValueError(
                    f"sim.flee_speed = {self.flee_speed:g}: with sim.{key} = \"{value}\" the "
                    f"EA runs at 2 * flee_speed = {2 * self.flee_speed:g}, which must be < "
                    f"radius = {self.radius:g}"
                )

    def _check_layout(self, ca: tuple[float, float], ea: tuple[float, float]) -> None:
        """The obstacles (sim.obstacles validates them) and the starts' keys."""
        set_ = object.__setattr__
        fixed = check_choice("sim.starts", self.starts, STARTS) == "fixed"
        starts = {"sim.ca_start": ca, "sim.ea_start": ea} if fixed else {}
        set_(self, "obstacles", check_obstacles("sim.obstacles", self.obstacles, self.arena_size,
                                                self.radius, starts))
        set_(self, "start_distance", check_number("sim.start_distance", self.start_distance,
                                                  low=0.0, high=self.arena_size, high_open=True))

    @property
    def near(self) -> float:
        """The 'near' distance: near_fraction * Vr."""
        return self.near_fraction * self.vr
