"""Static obstacles inside the arena (``sim.obstacles``, issue 27): convex polygons and line
segments with a thickness, walls in every sense the arena's walls are. This module validates
them, gives their geometry as half-planes, and holds ``ObstacleField``: what the sensing and the
segment planner need of them (docs/design.md §9, docs/segments.md "Obstacles").

Every obstacle is a convex polygon: a segment of thickness t from a to b is the rectangle of
width t with that segment as its centre line (square ends). A sensor layout reads an obstacle
by rays (``SensorLayout.rays``): an obstacle is a wall within D along a ray's direction when
the ray from the agent's centre, D long, meets it. For the convex polygon C that holds exactly
when the centre lies in the convex polygon hull(C, C - D u) (u the ray's unit vector), so each
reading is a membership test in half-planes, and the planner's boundaries are those same
half-planes.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

__all__ = [
    "OBSTACLE_KINDS",
    "Obstacle",
    "ObstacleField",
    "Planes",
    "check_obstacles",
    "check_start_clear",
    "convex_hull",
    "half_planes",
    "nearest_point",
    "parse_obstacle",
]

#: The kinds of obstacle a config table can name (its ``kind``).
OBSTACLE_KINDS: tuple[str, ...] = ("polygon", "segment")

Point = tuple[float, float]
#: A convex polygon as half-planes (nx, ny, c), unit outward normals: inside iff
#: nx * x + ny * y <= c for every one.
Planes = tuple[tuple[float, float, float], ...]


@dataclass(frozen=True)
class Obstacle:
    """One static obstacle: a convex ``polygon`` (its corners, in either order) or a
    ``segment`` from ``points[0]`` to ``points[1]`` with a ``thickness`` (a rectangle)."""

    kind: str
    points: tuple[Point, ...]
    thickness: float = 0.0

    @property
    def vertices(self) -> tuple[Point, ...]:
        """The polygon's corners, counter-clockwise (a segment's rectangle)."""
        if self.kind == "segment":
            (ax, ay), (bx, by) = self.points
            length = math.hypot(bx - ax, by - ay)
            # The half thickness across the segment, to its left.
            half = self.thickness / 2 / length
            nx, ny = -(by - ay) * half, (bx - ax) * half
            return ((ax - nx, ay - ny), (bx - nx, by - ny), (bx + nx, by + ny), (ax + nx, ay + ny))
        return _counter_clockwise(self.points)

    def to_table(self) -> dict[str, Any]:
        """The obstacle as a config table (``sim.obstacles`` holds a list of them)."""
        table: dict[str, Any] = {"kind": self.kind, "points": [list(p) for p in self.points]}
        if self.kind == "segment":
            table["thickness"] = self.thickness
        return table


def _cross(o: Point, a: Point, b: Point) -> float:
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])


def _area2(points: Sequence[Point]) -> float:
    """Twice the signed area (positive: counter-clockwise)."""
    return sum(x0 * y1 - x1 * y0 for (x0, y0), (x1, y1)
               in zip(points, (*points[1:], points[0]), strict=True))


def _counter_clockwise(points: Sequence[Point]) -> tuple[Point, ...]:
    return tuple(points) if _area2(points) > 0 else tuple(reversed(points))


def convex_hull(points: Sequence[Point]) -> tuple[Point, ...]:
    """The convex hull, counter-clockwise, without collinear points (Andrew's monotone chain).

    >>> convex_hull([(0, 0), (2, 0), (1, 1), (2, 2), (0, 2), (1, 0)])
    ((0, 0), (2, 0), (2, 2), (0, 2))
    """
    pts = sorted(set(points))
    if len(pts) < 3:
        return tuple(pts)
    lower: list[Point] = []
    upper: list[Point] = []
    for p in pts:
        while len(lower) >= 2 and _cross(lower[-2], lower[-1], p) <= 0:
            lower.pop()
        lower.append(p)
    for p in reversed(pts):
        while len(upper) >= 2 and _cross(upper[-2], upper[-1], p) <= 0:
            upper.pop()
        upper.append(p)
    return tuple(lower[:-1] + upper[:-1])


def half_planes(vertices: Sequence[Point], offset: float = 0.0) -> Planes:
    """The half-planes of a counter-clockwise convex polygon, each pushed out by ``offset``.

    >>> half_planes([(0.0, 0.0), (2.0, 0.0), (2.0, 2.0), (0.0, 2.0)])
    ((0.0, -1.0, 0.0), (1.0, 0.0, 2.0), (0.0, 1.0, 2.0), (-1.0, 0.0, 0.0))
    """
    planes = []
    for (x0, y0), (x1, y1) in zip(vertices, (*vertices[1:], vertices[0]), strict=True):
        length = math.hypot(x1 - x0, y1 - y0)
        nx, ny = (y1 - y0) / length, -(x1 - x0) / length
        planes.append((nx + 0.0, ny + 0.0, nx * x0 + ny * y0 + offset))
    return tuple(planes)


def nearest_point(vertices: Sequence[Point], x: float, y: float) -> tuple[float, Point]:
    """(distance, point) of the polygon's boundary nearest (x, y)."""
    best = (math.inf, (x, y))
    for (x0, y0), (x1, y1) in zip(vertices, (*vertices[1:], vertices[0]), strict=True):
        dx, dy = x1 - x0, y1 - y0
        t = max(0.0, min(1.0, ((x - x0) * dx + (y - y0) * dy) / (dx * dx + dy * dy)))
        px, py = x0 + t * dx, y0 + t * dy
        d = math.hypot(x - px, y - py)
        if d < best[0]:
            best = (d, (px, py))
    return best


def _inside(planes: Planes, x: float, y: float) -> bool:
    for nx, ny, c in planes:  # noqa: SIM110 - all() over a generator costs twice this
        if nx * x + ny * y > c:
            return False
    return True


# ---- validation: one line naming the obstacle -------------------------------------------------


def _point(where: str, value: Any) -> Point:
    if (isinstance(value, str | bytes) or not isinstance(value, Sequence) or len(value) != 2
            or not all(isinstance(v, numbers.Real) and not isinstance(v, bool)
                       and math.isfinite(v) for v in value)):
        raise ValueError(f"{where}: {value!r} must be a point [x, y] of finite numbers")
    return (float(value[0]), float(value[1]))


def parse_obstacle(where: str, value: Any) -> Obstacle:
    """An ``Obstacle`` from a config table (or an Obstacle), checked for its own shape only:
    ValueError, starting with ``where`` and its kind, for a degenerate one."""
    if isinstance(value, Obstacle):
        value = value.to_table()
    if not isinstance(value, Mapping):
        raise ValueError(f"{where} = {value!r}: must be a table " + "{kind = \"polygon\", "
                         "points = [[x, y], ...]} or {kind = \"segment\", points = [a, b], "
                         "thickness = t}")
    kind = value.get("kind")
    if kind not in OBSTACLE_KINDS:
        raise ValueError(f"{where}: kind = {kind!r} must be one of {', '.join(OBSTACLE_KINDS)}")
    where = f"{where} ({kind})"
    allowed = {"kind", "points"} | ({"thickness"} if kind == "segment" else set())
    if set(value) - allowed:
        raise ValueError(f"{where}: unknown keys {sorted(set(value) - allowed)}; a {kind} has "
                         f"{', '.join(sorted(allowed))}")
    raw = value.get("points")
    if isinstance(raw, str | bytes) or not isinstance(raw, Sequence):
        raise ValueError(f"{where}: points = {raw!r} must be a list of points [x, y]")
    points = tuple(_point(f"{where} points[{i}]", p) for i, p in enumerate(raw))
    if kind == "segment":
        return _segment(where, points, value.get("thickness"))
    if len(points) < 3:
        raise ValueError(f"{where}: {len(points)} points; a polygon needs at least 3")
    hull = convex_hull(points)
    if len(hull) != len(points) or abs(_area2(points)) <= 1e-9:
        raise ValueError(f"{where}: points {[list(p) for p in points]} are not the corners of a "
                         "convex polygon with an area (in order, none repeated, none in line "
                         "with its neighbours)")
    ordered = _counter_clockwise(points)
    if not all(_cross(a, b, c) > 0 for a, b, c in
               zip(ordered, (*ordered[1:], ordered[0]), (*ordered[2:], *ordered[:2]), strict=True)):
        raise ValueError(f"{where}: points {[list(p) for p in points]} are not in order around "
                         "the polygon")
    return Obstacle("polygon", points)


def _segment(where: str, points: tuple[Point, ...], thickness: Any) -> Obstacle:
    if len(points) != 2:
        raise ValueError(f"{where}: {len(points)} points; a segment has 2 (its ends)")
    if points[0] == points[1]:
        raise ValueError(f"{where}: both ends are {list(points[0])}; a segment needs length")
    if (isinstance(thickness, bool) or not isinstance(thickness, numbers.Real)
            or not (math.isfinite(thickness) and float(thickness) > 0)):
        raise ValueError(f"{where}: thickness = {thickness!r} must be a number > 0")
    return Obstacle("segment", points, float(thickness))


def check_obstacles(field: str, value: Any, arena_size: float, radius: float = 0.0,
                    starts: Mapping[str, Point] | None = None) -> tuple[Obstacle, ...]:
    """The obstacles of ``sim.obstacles`` (a list of tables), each checked for its shape, for
    lying inside the arena (its corners within [0, arena_size], touching a wall allowed) and
    for leaving room for a body of ``radius`` at each of ``starts`` (by field name)."""
    if isinstance(value, str | bytes | Mapping) or not isinstance(value, Sequence):
        raise ValueError(f"{field} = {value!r}: must be a list of tables (obstacles)")
    found = []
    for i, table in enumerate(value):
        obstacle = parse_obstacle(f"{field}[{i}]", table)
        for x, y in obstacle.vertices:
            if not (-1e-9 <= x <= arena_size + 1e-9 and -1e-9 <= y <= arena_size + 1e-9):
                raise ValueError(f"{field}[{i}] ({obstacle.kind}): corner ({x:g}, {y:g}) is "
                                 f"outside the arena [0, {arena_size:g}]^2")
        found.append(obstacle)
    for name, start in (starts or {}).items():
        check_start_clear(name, found, start, radius)
    return tuple(found)


def check_start_clear(field: str, obstacles: Sequence[Obstacle], start: Point,
                      radius: float) -> None:
    """ValueError naming the obstacle when a body at ``start`` would touch or overlap it."""
    for i, obstacle in enumerate(obstacles):
        if touches(obstacle.vertices, start, radius):
            raise ValueError(f"sim.obstacles[{i}] ({obstacle.kind}) covers {field} = "
                             f"{list(start)}: a body there (radius {radius:g}) touches it")


def touches(vertices: Sequence[Point], at: Point, radius: float) -> bool:
    """Whether a circle of ``radius`` at ``at`` touches or overlaps the convex polygon."""
    if _inside(half_planes(vertices), *at):
        return True
    return nearest_point(vertices, *at)[0] <= radius


# ---- the field: what the sensing and the planner read ---------------------------------------


class ObstacleField:
    """The obstacles of one world, for a sensor layout's rays and distances and the bodies'
    radius. For each obstacle: the contact set (its half-planes pushed out by the radius: it
    holds every centre at which a body touches it) and, per ray direction d and ray distance
    D, the set hull(C, C - D u_d) of the centres whose ray meets it within D (nested in D);
    each with a box around it, one unit wider than it on every side, to skip it quickly.

    ``bands(x, y)``: per ray, how many of the distances the nearest obstacle along it lies
    beyond (``len(distances)``: none within the largest). ``steps(...)``: how many steps a
    centre moving at constant velocity is certain to stay more than ``delta`` (in the
    half-planes' distance) from every set's boundary, and out of every contact set.
    """

    __slots__ = ("_contacts", "_sensed", "_sensed_at", "delta", "distances", "near", "rays")

    def __init__(self, obstacles: Sequence[Obstacle], rays: Sequence[int],
                 distances: Sequence[float], radius: float, delta: float) -> None:
        self.rays = tuple(rays)
        self.distances = tuple(distances)
        self.delta = delta
        contacts = []
        sensed = []
        near = []
        for obstacle in obstacles:
            core = obstacle.vertices
            contacts.append((*_box(core, radius + 1.0), half_planes(core, radius)))
            widest: list[Point] = []
            for r, d in enumerate(self.rays):
                ux, uy = math.sin(math.radians(45 * d)), math.cos(math.radians(45 * d))
                hulls = [convex_hull([*core, *((x - D * ux, y - D * uy) for x, y in core)])
                         for D in self.distances]
                sensed.append((r, *_box(hulls[-1], 1.0), tuple(half_planes(h) for h in hulls)))
                widest.extend(hulls[-1])
            near.append(_box(widest, 1.0))
        self._contacts: tuple[tuple[float, float, float, float, Planes], ...] = tuple(contacts)
        #: (ray index, box, the sets of each distance), every obstacle's, flat.
        self._sensed: tuple[tuple[int, float, float, float, float, tuple[Planes, ...]], ...] = (
            tuple(sensed))
        #: Per obstacle, a box around all its sets: elsewhere it is sensed by no ray.
        self.near = tuple(near)
        #: The sensed sets by grid cell (``_CELL`` units square, keyed by ``_cell``): those
        #: whose box meets the cell or its neighbours, so that ``bands`` tests a few boxes
        #: instead of every obstacle's for every ray (the sensing's hot path).
        cells: dict[tuple[int, int], list[tuple[int, float, float, float, float,
                                                tuple[Planes, ...]]]] = {}
        for entry in self._sensed:
            _, x0, y0, x1, y1, _ = entry
            for i in range(_cell(x0) - 1, _cell(x1) + 2):
                for j in range(_cell(y0) - 1, _cell(y1) + 2):
                    cells.setdefault((i, j), []).append(entry)
        self._sensed_at = {key: tuple(entries) for key, entries in cells.items()}

    def is_near(self, x: float, y: float) -> bool:
        """Whether (x, y) is inside some obstacle's box (else no obstacle is sensed there)."""
        for x0, y0, x1, y1 in self.near:  # noqa: SIM110 - a plain loop: the sensing's hot path
            if x0 < x < x1 and y0 < y < y1:
                return True
        return False

    def bands(self, x: float, y: float) -> list[int]:
        """Per ray of ``rays``: the number of ``distances`` the nearest obstacle along it is
        beyond (the sets are nested in D: the first D whose set holds (x, y))."""
        found = [len(self.distances)] * len(self.rays)
        for r, x0, y0, x1, y1, sets in self._sensed_at.get((int(x // _CELL), int(y // _CELL)),
                                                           ()):
            if x0 < x < x1 and y0 < y < y1:
                # From the widest set in: once outside one, outside every smaller one.
                for band in range(found[r] - 1, -1, -1):
                    if not _inside(sets[band], x, y):
                        break
                    found[r] = band
        return found

    def steps(self, x: float, y: float, vx: float, vy: float, k: float) -> float:
        """The bound k (at most the given one) for a centre at (x, y) moving by (vx, vy) a
        step: no sensed set's boundary within delta, no contact set entered (0: none). A set
        whose box the path's box over k steps misses stays more than a unit away."""
        delta = self.delta
        lx, ly, hx, hy = _path_box(x, y, vx, vy, k)
        for x0, y0, x1, y1, planes in self._contacts:
            if hx > x0 and lx < x1 and hy > y0 and ly < y1:
                n = _entry(planes, x, y, vx, vy, delta)
                if n < k:
                    if n < 1.0:
                        return 0.0
                    k = n
                    lx, ly, hx, hy = _path_box(x, y, vx, vy, k)
        for _, x0, y0, x1, y1, sets in self._sensed:
            if hx > x0 and lx < x1 and hy > y0 and ly < y1:
                for planes in sets:
                    n = _crossing(planes, x, y, vx, vy, delta)
                    if n < k:
                        if n < 1.0:
                            return 0.0
                        k = n
                        lx, ly, hx, hy = _path_box(x, y, vx, vy, k)
        return k


#: The side of ``ObstacleField``'s grid cells (a box spans a few: the sets are a ray long).
_CELL = 25.0


def _cell(v: float) -> int:
    """The grid cell of a coordinate (as ``bands`` computes it)."""
    return int(v // _CELL)


def _box(points: Sequence[Point], pad: float) -> tuple[float, float, float, float]:
    xs, ys = [p[0] for p in points], [p[1] for p in points]
    return (min(xs) - pad, min(ys) - pad, max(xs) + pad, max(ys) + pad)


def _path_box(x: float, y: float, vx: float, vy: float,
              k: float) -> tuple[float, float, float, float]:
    """The box of the path from (x, y) over k steps of (vx, vy)."""
    ex, ey = x + k * vx, y + k * vy
    return (min(x, ex), min(y, ey), max(x, ex), max(y, ey))


def _entry(planes: Planes, x: float, y: float, vx: float, vy: float, delta: float) -> float:
    """Steps before (x, y) + s (vx, vy) can come within delta of the polygon (the half-planes
    pushed out by delta contain every point within delta of it): 0 when it is there now."""
    lo, hi = 0.0, math.inf
    outside = False
    for nx, ny, c in planes:
        e = nx * x + ny * y - c - delta
        rate = nx * vx + ny * vy
        if e > 0.0:
            outside = True
        if rate == 0.0:
            if e > 0.0:
                return math.inf  # moving along this side, beyond it: never enters
            continue
        t = -e / rate
        if rate < 0.0:
            if t > lo:
                lo = t
        elif t < hi:
            hi = t
    if not outside:
        return 0.0
    return lo if lo <= hi else math.inf


def _crossing(planes: Planes, x: float, y: float, vx: float, vy: float, delta: float) -> float:
    """Steps before (x, y) + s (vx, vy) can come within delta of the polygon's boundary, from
    inside (the distance to the boundary is the nearest side's) or from outside (``_entry``)."""
    worst = -math.inf
    for nx, ny, c in planes:
        e = nx * x + ny * y - c
        if e > worst:
            worst = e
    if worst > -delta:
        return _entry(planes, x, y, vx, vy, delta)
    n = math.inf
    for nx, ny, c in planes:
        rate = nx * vx + ny * vy
        if rate > 0.0:
            t = (c - delta - nx * x - ny * y) / rate
            if t < n:
                n = t
    return n
