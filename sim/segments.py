"""Segment planning: how many of the next steps are certain to need no Python at all (no input
of either agent changes, no contact begins or ends, no hold limit and no energy runs out), so
the trial loop can call ``space.step`` that many times with no reads or writes (issue 17,
docs/segments.md).

Between two such steps both bodies move at constant velocity, so each condition is the first
crossing of a line or a circle by a point moving in a straight line. The planner gets the
lines and circles from the sensor layout's declarations (``sim.sensing.SensorLayout``) and
the world's own rules (the contact distances and Vr), never from the sensing code, and keeps
a safety margin ``delta`` from every one of them that is many orders of magnitude above any
rounding the simulation or the sensing can do. When a bound cannot be computed it answers 0.
"""

from __future__ import annotations

import math
from bisect import bisect_right
from math import inf, sqrt  # plain names: plan runs at every step that needs Python

from sim.obstacles import ObstacleField
from sim.params import WorldParams
from sim.sensing import SensorLayout

__all__ = ["MARGIN", "MAX_SEGMENT", "SegmentPlanner", "energy_steps"]

#: The longest segment planned at once. It bounds the rounding a position can gather inside
#: one segment: each ``p += v`` of pymunk errs by at most 2**-53 * |p|, so after at most
#: 2**20 steps a coordinate is within 2**-33 * scale of p0 + k * v.
MAX_SEGMENT = 1 << 20

#: The safety margin, relative to the world's scale (arena side plus the largest declared
#: distance): 2**-30 * scale, 8 times the worst rounding over a whole segment above, and far
#: above the rounding of the sensing (a subtraction, a square, an atan2: ~1e-16 relative).
MARGIN = 2.0**-30


def energy_steps(energy: float, cost: float) -> int:
    """How many steps are certain to start with ``energy > cost`` (so that none of them ends
    the trial) when each subtracts ``cost`` from ``energy`` in floating point.

    After j subtractions the energy is within j * 2**-53 * energy of ``energy - j * cost``;
    the bound keeps two steps of headroom above that.

    >>> energy_steps(10.0, 1.0), energy_steps(2000.0, 3.0), energy_steps(1.0, 3.0)
    (7, 664, 0)
    """
    if not cost > 0.0:
        return 0
    n = int(energy / (cost * _COST_UP + energy * _ROUNDING)) - 2
    return min(max(n, 0), MAX_SEGMENT)


_COST_UP = 1.0 + 2.0**-50
_ROUNDING = 2.0**-52


class SegmentPlanner:
    """The boundaries of one world and sensor layout, and ``plan``: how many steps both
    agents can move at their velocities with nothing of interest happening.

    The boundaries, for each agent's own centre: the lines at each declared wall distance and
    at the radius (a wall contact) from each wall line; for the offset between the centres
    (the same for both agents, up to its sign): the circles at each declared distance, at Vr
    (detect, lose sight) and at twice the radius (capture), and, while within the layout's
    reach, the lines through the origin along the sector boundaries (a line covers the ray
    and its opposite, which is conservative for both agents).
    """

    __slots__ = ("_cells", "_rings", "delta", "lines", "normals", "obstacles", "radii", "reach")

    def __init__(self, params: WorldParams, layout: SensorLayout) -> None:
        arena, radius = params.arena_size, params.radius
        walls = {radius, *layout.wall_distances}
        #: Coordinates (x or y: the arena is a square) of the own-centre lines, sorted.
        self.lines: tuple[float, ...] = tuple(sorted(walls | {arena - t for t in walls}))
        self._cells = (-math.inf, *self.lines, math.inf)
        radii = {2.0 * radius, params.vr, *layout.other_distances}
        #: Radii of the circles around the offset's origin, sorted.
        self.radii: tuple[float, ...] = tuple(sorted(radii))
        self._rings = (*self.radii, inf)  # the circle above the largest: none
        self.reach = layout.reach if layout.sectors else 0.0
        seen: set[float] = set()
        normals = []
        for b in layout.sector_bearings():
            key = round(math.remainder(b, math.pi), 12)  # b and b + pi: one line
            if key not in seen:
                seen.add(key)
                # The ray at bearing b points along (sin b, cos b); this is its normal.
                normals.append((math.cos(b), -math.sin(b)))
        self.normals: tuple[tuple[float, float], ...] = tuple(normals)
        scale = arena + max(self.radii) + max(walls)
        self.delta = scale * MARGIN
        #: The obstacles' sets (contacts and ray readings; docs/segments.md "Obstacles"), or
        #: None in a world without obstacles.
        self.obstacles: ObstacleField | None = None
        if params.obstacles:
            self.obstacles = ObstacleField(params.obstacles, layout.rays, layout.ray_distances,
                                           radius, self.delta)

    # One function on purpose (STYLE habit 4): it runs at every step that needs Python, and
    # a helper call per coordinate or circle would cost more than the bound it computes.
    def plan(  # noqa: C901 - the declared hot planner (docs/segments.md, "The kernel")
        self,
        cx: float,
        cy: float,
        vcx: float,
        vcy: float,
        ex: float,
        ey: float,
        vex: float,
        vey: float,
        limit: int,
        energy: float,
        cost: float,
    ) -> int:
        """The number of steps, at most ``limit``, in which the CA at (cx, cy) moving by
        (vcx, vcy) per step and the EA at (ex, ey) moving by (vex, vey) are certain to cross
        no boundary, nor come within ``delta`` of one, and the CA's ``energy`` paying
        ``cost`` a step is certain not to run out (``energy_steps``). 0 when they are within
        ``delta`` of a boundary now (unless neither moves: then nothing changes, bit for
        bit)."""
        # energy_steps(energy, cost), inlined (cost > 0 is validated).
        steps = int(energy / (cost * _COST_UP + energy * _ROUNDING)) - 2
        if steps < limit:
            if steps <= 0:
                return 0
            limit = steps
        if not (vcx or vcy or vex or vey):
            return limit  # p + 0.0 == p: nothing can change
        delta = self.delta
        k = float(limit)
        # Own centres: the lines on either side of each moving coordinate must be more than
        # delta away; the one ahead bounds k. A coordinate that does not move (v == 0.0)
        # stays the same float. Unrolled over the four coordinates (this runs at every
        # step that needs Python); ``cells`` has -inf and inf at its ends.
        cells = self._cells
        if vcx:
            i = bisect_right(cells, cx)
            lo = cx - cells[i - 1]
            hi = cells[i] - cx
            if lo <= delta or hi <= delta:
                return 0
            n = (hi - delta) / vcx if vcx > 0.0 else (lo - delta) / -vcx
            if n < k:
                if n < 1.0:
                    return 0
                k = n
        if vcy:
            i = bisect_right(cells, cy)
            lo = cy - cells[i - 1]
            hi = cells[i] - cy
            if lo <= delta or hi <= delta:
                return 0
            n = (hi - delta) / vcy if vcy > 0.0 else (lo - delta) / -vcy
            if n < k:
                if n < 1.0:
                    return 0
                k = n
        if vex:
            i = bisect_right(cells, ex)
            lo = ex - cells[i - 1]
            hi = cells[i] - ex
            if lo <= delta or hi <= delta:
                return 0
            n = (hi - delta) / vex if vex > 0.0 else (lo - delta) / -vex
            if n < k:
                if n < 1.0:
                    return 0
                k = n
        if vey:
            i = bisect_right(cells, ey)
            lo = ey - cells[i - 1]
            hi = cells[i] - ey
            if lo <= delta or hi <= delta:
                return 0
            n = (hi - delta) / vey if vey > 0.0 else (lo - delta) / -vey
            if n < k:
                if n < 1.0:
                    return 0
                k = n
        # The offset between the centres, d + s * w after s steps. Circles: the outer one is
        # left at the positive root of |d + s w|^2 = outer^2 (both of its forms below add
        # non-negative terms: no cancellation). The inner one only when approaching (d.w < 0)
        # with the closest approach inside it, and not before (|d| - inner) / |w| steps: the
        # distance changes by at most |w| a step. Sector lines: the distance to a line is
        # linear in s.
        dx = ex - cx
        dy = ey - cy
        wx = vex - vcx
        wy = vey - vcy
        d2 = dx * dx + dy * dy
        dist = sqrt(d2)
        rings = self._rings
        j = bisect_right(rings, dist)
        if j == 0:
            return 0  # within the contact distance: no segment
        below = rings[j - 1] + delta
        above = rings[j] - delta  # inf beyond the largest circle
        if dist <= below or dist >= above:
            return 0
        w2 = wx * wx + wy * wy
        if w2:
            dw = dx * wx + dy * wy
            if above < inf:
                room = above * above - d2  # > 0
                root = sqrt(dw * dw + w2 * room)
                n = (root - dw) / w2 if dw < 0.0 else room / (dw + root)
            else:  # beyond the largest circle: only the inner one
                n = inf
            # The closest approach may be inside (with slack for its rounding): then the
            # inner circle is not reached before the Lipschitz bound (the distance changes by
            # at most |w| a step), nor before the first root of |d + s w| = pad, the circle
            # padded by another delta that absorbs the root's own rounding. The root's form
            # c / (sqrt(disc) - dw) adds two non-negative terms below (dw < 0), and disc is
            # raised by more than its worst rounding (every term is below
            # 2**-49 (dw^2 + w2 (c + d2))): a larger disc gives an earlier root, never a later
            # one; a disc that stays negative even so means the padded circle is never met.
            if dw < 0.0 and d2 - dw * dw / w2 <= below * below + d2 * 2.0**-48:
                inner = (dist - below) / sqrt(w2)
                pad = below + delta
                c = d2 - pad * pad
                if c > 0.0:
                    disc = dw * dw - w2 * c
                    disc += (dw * dw + w2 * (c + d2)) * 2.0**-46
                    root = c / (sqrt(disc) - dw) if disc >= 0.0 else inf
                    if root > inner:
                        inner = root
                if inner < n:
                    n = inner
            if n < k:
                if n < 1.0:
                    return 0
                k = n
        if dist < self.reach:
            for nx, ny in self.normals:
                side = nx * dx + ny * dy
                rate = nx * wx + ny * wy
                if side < 0.0:  # the normal turned towards the offset: the same distances
                    side = -side
                    rate = -rate
                if side <= delta:
                    return 0
                if rate < 0.0:  # approaching the line
                    n = (side - delta) / -rate
                    if n < k:
                        if n < 1.0:
                            return 0
                        k = n
        obstacles = self.obstacles
        if obstacles is not None:  # each moving centre against every obstacle's sets
            if vcx or vcy:
                k = obstacles.steps(cx, cy, vcx, vcy, k)
            if k >= 1.0 and (vex or vey):
                k = obstacles.steps(ex, ey, vex, vey, k)
        return int(k)
