"""The pymunk space: four static walls on the arena's border, the CA and EA circles, and
collision handlers that only record what happened (the rules that act on it are in trial.py)."""

from __future__ import annotations

import sys
from collections.abc import Callable
from enum import IntEnum
from typing import Any, NamedTuple

import pymunk
import pymunk.space

try:  # pymunk's own binding of Chipmunk, for the trial loop's hot path (see RawAccess)
    from pymunk._chipmunk_cffi import lib as _chipmunk
except ImportError:  # pragma: no cover - another pymunk build
    _chipmunk = None

from sim.params import WorldParams

__all__ = ["CollisionType", "ContactLog", "RawAccess", "Starts", "World", "raw_access"]

#: Both bodies' start centres: (CA, EA).
Starts = tuple[tuple[float, float], tuple[float, float]]


class CollisionType(IntEnum):
    """pymunk collision types of the three kinds of shape."""

    WALL = 1
    CA = 2
    EA = 3


class ContactLog:
    """What the contact callbacks saw. ``captured`` and ``wall_touches`` are events of the
    current step (cleared by the trial loop); the contact counts persist across steps."""

    __slots__ = ("ca_contacts", "ca_dirty", "captured", "ea_contacts", "ea_dirty", "wall_touches")

    def __init__(self) -> None:
        self.clear()

    def clear(self) -> None:
        """Forget everything: no events, no contacts."""
        self.captured = False
        self.wall_touches = 0
        self.ca_contacts = 0  # CA-wall contacts in force
        self.ea_contacts = 0  # EA-wall contacts in force
        # A contact began or ended: pymunk may have changed that body's velocity.
        self.ca_dirty = False
        self.ea_dirty = False

    def capture(self, arbiter: pymunk.Arbiter, space: pymunk.Space, data: Any) -> None:
        self.captured = True

    def ca_wall_begin(self, arbiter: pymunk.Arbiter, space: pymunk.Space, data: Any) -> None:
        self.wall_touches += 1
        self.ca_contacts += 1
        self.ca_dirty = True

    def ca_wall_separate(self, arbiter: pymunk.Arbiter, space: pymunk.Space, data: Any) -> None:
        self.ca_contacts -= 1
        self.ca_dirty = True

    def ea_wall_begin(self, arbiter: pymunk.Arbiter, space: pymunk.Space, data: Any) -> None:
        self.ea_contacts += 1
        self.ea_dirty = True

    def ea_wall_separate(self, arbiter: pymunk.Arbiter, space: pymunk.Space, data: Any) -> None:
        self.ea_contacts -= 1
        self.ea_dirty = True


class RawAccess(NamedTuple):
    """Chipmunk's own functions behind pymunk's ``space.step(1.0)``, ``body.position`` and
    ``body.velocity = v``, with the handles they take: ``step(space, 1.0)``,
    ``position(ca).x``, ``set_velocity(ca, (vx, vy))``. The same C calls pymunk makes, without
    its Python wrappers (~0.5 µs each): ``Space.step`` adds bookkeeping for shapes added or
    removed and callbacks registered during a step (none of which the world's callbacks do)
    and checks new bodies' masses (which is why a trial's first step still goes through
    ``space.step``). Falls back to those wrappers when pymunk's binding is not there, when
    the space is threaded, or, for the step, when a subclass overrides ``step``.
    """

    step: Callable[[Any, float], Any]
    space: Any
    position: Callable[[Any], Any]
    set_velocity: Callable[[Any, tuple[float, float]], Any]
    ca: Any
    ea: Any
    #: Chipmunk's own functions are in use (False: pymunk's wrappers, the slow path).
    fast: bool = True


#: Whether the slow path has been announced on stderr (once per process).
_slow_said = False


def _say_slow(why: str) -> None:
    global _slow_said
    if not _slow_said:
        _slow_said = True
        print(f"pursuit-bn: the trial loop runs on pymunk's Python wrappers ({why}): "
              "correct but slower (sim.world.RawAccess)", file=sys.stderr)


def _position(body: pymunk.Body) -> Any:
    return body.position


def _set_velocity(body: pymunk.Body, velocity: tuple[float, float]) -> None:
    body.velocity = velocity


class World:
    """A fresh pymunk space for one trial, with both bodies at their start positions.

    Bodies are dynamic circles with infinite moment, no friction and no bounce, in a space
    without gravity or damping, so a body keeps the velocity the controller set until a
    contact changes it.
    """

    def __init__(self, params: WorldParams, space: pymunk.Space | None = None, *,
                 starts: Starts | None = None) -> None:
        """The world of ``params`` in ``space`` (an empty one: a new ``pymunk.Space`` by
        default; a caller may pass a subclass, e.g. one that counts its steps), the bodies at
        ``starts`` ((CA centre, EA centre); by default ``params``' fixed starts)."""
        self.params = params
        #: The centres the bodies started from (CA, EA).
        self.starts: Starts = (params.ca_start, params.ea_start) if starts is None else starts
        self.space = space = pymunk.Space() if space is None else space
        space.gravity = (0.0, 0.0)
        space.damping = 1.0
        # Push overlaps apart fully in the next step, with no allowed overlap: a body pressed
        # into a wall then overlaps it by exactly its speed into the wall, which the validated
        # speeds (< radius) keep below the radius. With pymunk's defaults (slop 0.1, 99.8%
        # correction) the overlap settles at about 1.002 * speed + 0.1, and from a speed of
        # about 4.89 (radius 5) the centre crosses the wall line and the body falls out.
        space.collision_slop = 0.0
        space.collision_bias = 0.0
        size = params.arena_size
        corners = [(0.0, 0.0), (size, 0.0), (size, size), (0.0, size)]
        self.walls: list[pymunk.Shape] = []
        for a, b in zip(corners, corners[1:] + corners[:1], strict=True):
            wall = pymunk.Segment(space.static_body, a, b, 0.0)
            wall.elasticity = 0.0
            wall.friction = 0.0
            wall.collision_type = CollisionType.WALL
            self.walls.append(wall)
        # Obstacles are walls to the contact rules: the same collision type (docs/design.md §9).
        for obstacle in params.obstacles:
            poly = pymunk.Poly(space.static_body, obstacle.vertices, radius=0.0)
            poly.elasticity = 0.0
            poly.friction = 0.0
            poly.collision_type = CollisionType.WALL
            self.walls.append(poly)
        space.add(*self.walls)
        self.ca = self._add_body(self.starts[0], CollisionType.CA)
        self.ea = self._add_body(self.starts[1], CollisionType.EA)
        self.log = log = ContactLog()
        space.on_collision(CollisionType.CA, CollisionType.EA, begin=log.capture)
        space.on_collision(
            CollisionType.CA,
            CollisionType.WALL,
            begin=log.ca_wall_begin,
            separate=log.ca_wall_separate,
        )
        space.on_collision(
            CollisionType.EA,
            CollisionType.WALL,
            begin=log.ea_wall_begin,
            separate=log.ea_wall_separate,
        )

    def reset(self, starts: Starts | None = None) -> None:
        """Make this world as a fresh one: both bodies at ``starts`` (by default the params'
        fixed starts), at rest, no contact, an empty log; cheaper than a new World (~150 µs)
        and than new bodies.

        The bodies are taken out of the space and put back: removing them removes every
        contact (arbiter) they had, and adding them again in the same order gives their
        shapes new ids as new shapes get, so the space holds what a fresh one holds. The one
        piece of a body's state that a step can leave and pymunk does not expose is
        Chipmunk's bias velocity (set by the contact solver, spent and zeroed by the next
        position update): ``update_position(body, 0.0)`` spends it moving nothing. Tests
        compare trials in reset worlds with trials in fresh ones (after captures and wall
        contacts) and check the bias is gone.
        """
        space = self.space
        bodies = (self.ca, self.ea)
        for body in bodies:
            space.remove(body, *body.shapes)  # may call separate callbacks: cleared below
        self.starts = (self.params.ca_start, self.params.ea_start) if starts is None else starts
        for body, start in zip(bodies, self.starts, strict=True):
            pymunk.Body.update_position(body, 0.0)  # p += (v + v_bias) * 0.0; v_bias = 0
            body.position = start
            body.velocity = (0.0, 0.0)
            space.add(body, *body.shapes)
        self.log.clear()

    def raw(self) -> RawAccess:
        """Direct access to Chipmunk for the trial loop's hot path (see ``RawAccess``)."""
        return raw_access(self.space, self.ca, self.ea)

    def _add_body(self, position: tuple[float, float], kind: CollisionType) -> pymunk.Body:
        body = pymunk.Body(1.0, float("inf"))
        body.position = position
        shape = pymunk.Circle(body, self.params.radius)
        shape.elasticity = 0.0
        shape.friction = 0.0
        shape.collision_type = kind
        self.space.add(body, shape)
        return body


def raw_access(space: pymunk.Space, ca: pymunk.Body, ea: pymunk.Body,
               binding: Any = _chipmunk) -> RawAccess:
    """``RawAccess`` for a space and its two bodies through ``binding`` (pymunk's cffi
    library; None, or handles pymunk no longer keeps where it did: the slow path, said once
    per process on stderr)."""
    handle = getattr(space, "_space", None)
    ca_handle, ea_handle = getattr(ca, "_body", None), getattr(ea, "_body", None)
    if binding is None or handle is None or ca_handle is None or ea_handle is None:
        _say_slow("its cffi binding or the private _space / _body handles are missing")
        return RawAccess(type(space).step, space, _position, _set_velocity, ca, ea, False)
    if type(space).step is not pymunk.space.Space.step or space.threaded:
        # A space whose step does more (a subclass's, or a threaded one's) is stepped
        # through it; the positions and velocities still go straight to Chipmunk.
        return RawAccess(type(space).step, space, binding.cpBodyGetPosition,
                         binding.cpBodySetVelocity, ca_handle, ea_handle, False)
    return RawAccess(binding.cpSpaceStep, handle, binding.cpBodyGetPosition,
                     binding.cpBodySetVelocity, ca_handle, ea_handle)
