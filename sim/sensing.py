"""The agents' 25 inputs (docs/design.md §2, reconstruction; ``sim.sensor_layout`` chooses how they
are read): the other agent within Vr by direction sector (and near/far), a wall within Vr, or
nothing. An agent's inputs at a step are the set of all that apply, kept as a bit mask (bit i =
state i) so "unchanged" is one compare.

A sensor layout is *declared*: the distances from a wall line at which a wall input changes,
the centre-to-centre distances and the number of direction sectors at which an other-agent
input changes, and which input bits each quantised reading gives. ``Sensor`` computes the
readings from these declarations alone, so a layout cannot depend on a boundary it did not
declare, and the segment planner (``sim.segments``) reads the same declarations to know how
long nothing can change."""

from __future__ import annotations

import math
from bisect import bisect_left
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from functools import lru_cache

from sim.actions import DIRECTIONS
from sim.params import SENSOR_LAYOUT_NAMES, WorldParams

__all__ = [
    "ALL_RAYS",
    "AXIS_RAYS",
    "BEARINGS16",
    "DEFAULT_LAYOUT",
    "NOTHING",
    "N_STATES",
    "SENSOR_LAYOUTS",
    "SQRT_HALF",
    "STATE_NAMES",
    "WALLS",
    "ObstacleSensor",
    "Sensor",
    "SensorLayout",
    "inputs_of",
    "layout_of",
    "make_sensor",
    "make_sensor_layout",
    "other16",
    "other_split_walls8",
    "other_state",
    "ray_bits",
    "ray_thresholds",
    "ray_within",
    "sector_of",
    "split",
    "split_wall_inputs",
    "state_names",
    "wall_state",
    "walls8",
]

#: The four walls in the order their states are numbered.
WALLS: tuple[str, ...] = ("N", "E", "S", "W")

N_STATES = 25
#: State 24: neither the other agent nor a wall within Vr (in every registered layout).
NOTHING = 24

#: The ``split`` layout's state names (round 1's, the default). The configured layout's
#: names are ``state_names(params)``: use those for anything that names states.
STATE_NAMES: tuple[str, ...] = (
    *(f"other_near_{d}" for d in DIRECTIONS),
    *(f"other_far_{d}" for d in DIRECTIONS),
    *(f"wall_near_{w}" for w in WALLS),
    *(f"wall_far_{w}" for w in WALLS),
    "nothing",
)

_EIGHTH = math.pi / 8
_QUARTER = math.pi / 4


def other_state(sector: int, near: bool) -> int:
    """``split``'s state index of seeing the other agent in ``sector`` (0..7, N clockwise),
    near or far."""
    return sector if near else 8 + sector


def wall_state(wall: int, near: bool) -> int:
    """``split``'s state index of a wall (0..3 = N, E, S, W) within Vr, near or far."""
    return 16 + wall if near else 20 + wall


def split_wall_inputs(bands: Sequence[int]) -> int:
    """The input mask of the 4 walls' distance bands (0 near, 1 far, 2 out of range) as
    ``split`` and ``other16`` sense them: each wall within Vr, near or far."""
    mask = 0
    for wall, band in enumerate(bands):
        if band < 2:
            mask |= 1 << wall_state(wall, band == 0)
    return mask


def sector_of(dx: float, dy: float) -> int:
    """The 45° sector (0 = N, clockwise) of the offset (dx, dy); sector k covers bearings
    [45k - 22.5°, 45k + 22.5°), so a bearing exactly on a boundary belongs to the sector
    clockwise of it.

    >>> sector_of(0.0, 1.0), sector_of(1.0, 1.0), sector_of(0.0, -1.0), sector_of(-1.0, 0.0)
    (0, 1, 4, 6)
    """
    return int((math.atan2(dx, dy) + _EIGHTH) // _QUARTER) % 8


_INPUTS: dict[int, tuple[int, ...]] = {}


def inputs_of(mask: int) -> tuple[int, ...]:
    """The sorted state indices set in an input mask (cached: masks repeat a lot).

    >>> inputs_of((1 << 3) | (1 << 16))
    (3, 16)
    """
    found = _INPUTS.get(mask)
    if found is None:
        found = tuple(i for i in range(N_STATES) if mask >> i & 1)
        _INPUTS[mask] = found
    return found


@dataclass(frozen=True)
class SensorLayout:
    """A sensor layout (docs/design.md §7: every one has 25 inputs), as declarations.

    An agent's wall reading is one *band* per wall (N, E, S, W): how many of
    ``wall_distances`` the distance from its centre to that wall's line exceeds (so band 0
    means within the smallest one; distances are compared with ``<=``, "within"). Its reading
    of the other agent, when their centres are within the last of ``other_distances`` (the
    layout's reach), is a *ring* (how many of ``other_distances`` the distance exceeds) and,
    if ``sectors`` > 0, a *sector*: ``sectors`` equal sectors, sector 0 centred on north,
    numbered clockwise, a bearing exactly on a boundary belonging to the sector clockwise of
    it; the EA sees the CA in the opposite sector (so ``sectors`` is even). Beyond the reach
    the other agent gives no input. ``wall_inputs(bands)`` and ``other_inputs(ring, sector)``
    give the input bits of a reading; an agent with no bit set has the input ``nothing``.
    """

    name: str
    state_names: tuple[str, ...]
    wall_distances: tuple[float, ...]
    other_distances: tuple[float, ...]
    sectors: int
    wall_inputs: Callable[[tuple[int, int, int, int]], int]
    other_inputs: Callable[[int, int], int]
    nothing: int
    #: How the layout reads walls as rays (obstacles are read only this way): the move
    #: directions of its rays (0..7 = N, NE, ..., NW), the distances D along them, and the
    #: input bits of a band per ray (how many of ``ray_distances`` the nearest wall along it
    #: lies beyond). The arena's walls read by rays must give ``wall_inputs`` (a test checks
    #: it for every registered layout); a layout without rays cannot see obstacles.
    rays: tuple[int, ...] = ()
    ray_distances: tuple[float, ...] = ()
    ray_inputs: Callable[[tuple[int, ...]], int] | None = None

    def __post_init__(self) -> None:
        if len(self.state_names) != N_STATES:
            raise ValueError(f"sensor layout {self.name!r}: {len(self.state_names)} state names, "
                             f"every layout has {N_STATES}")
        for field in ("wall_distances", "other_distances"):
            values = getattr(self, field)
            if any(not (math.isfinite(v) and v > 0) for v in values) or list(values) != sorted(
                values
            ):
                raise ValueError(f"sensor layout {self.name!r}: {field} = {values!r} must be "
                                 "finite numbers > 0 in increasing order")
        if self.sectors < 0 or self.sectors % 2:
            raise ValueError(f"sensor layout {self.name!r}: sectors = {self.sectors} must be an "
                             "even number >= 0 (0: no direction)")
        if not 0 <= self.nothing < N_STATES:
            raise ValueError(f"sensor layout {self.name!r}: nothing = {self.nothing} is not an "
                             f"input index 0..{N_STATES - 1}")

    @property
    def reach(self) -> float:
        """How far the other agent is sensed (0: never)."""
        return self.other_distances[-1] if self.other_distances else 0.0

    def sector_bearings(self) -> tuple[float, ...]:
        """Bearings (radians, clockwise from north, of the offset to the other agent) of the
        sector boundaries, in (-pi, pi]."""
        n = self.sectors
        return tuple(math.remainder(m * 2 * math.pi / n - math.pi / n, 2 * math.pi)
                     for m in range(n))

    def other_sectors(self) -> tuple[int, ...]:
        """For each input, the sector of the other agent it signals, or -1 for an input that
        signals no sector (a wall, nothing; every other-agent input when ``sectors`` is 0).
        ValueError when an input signals two sectors (it says no direction)."""
        found = [-1] * N_STATES
        for ring in range(len(self.other_distances)):
            for sector in range(self.sectors):
                mask = self.other_inputs(ring, sector)
                for i in range(N_STATES):
                    if mask >> i & 1:
                        if found[i] not in (-1, sector):
                            raise ValueError(f"sensor layout {self.name!r}: input "
                                             f"{self.state_names[i]!r} signals sectors "
                                             f"{found[i]} and {sector}")
                        found[i] = sector
        return tuple(found)


def split(params: WorldParams) -> SensorLayout:
    """``split``, round 1's layout (docs/design.md §2): the other agent within Vr in one of 8
    sectors x near (within near_fraction * Vr) or far (within Vr, not near): 16 inputs; each of
    the 4 walls (N, E, S, W) within Vr of the centre, near or far: 8; nothing: 1."""
    near, vr = params.near, params.vr

    def other_inputs(ring: int, sector: int) -> int:
        return 1 << other_state(sector, ring == 0)

    return SensorLayout(
        name="split",
        state_names=STATE_NAMES,
        wall_distances=(near, vr),
        other_distances=(near, vr),
        sectors=8,
        wall_inputs=split_wall_inputs,
        other_inputs=other_inputs,
        nothing=NOTHING,
        rays=AXIS_RAYS,
        ray_distances=(near, vr),
        ray_inputs=split_wall_inputs,
    )


#: sqrt(1/2): along a diagonal, a wall line at distance g from the centre is met after
#: g / SQRT_HALF = sqrt(2) * g.
SQRT_HALF = math.sqrt(0.5)


def ray_thresholds(distances: Sequence[float]) -> tuple[float, ...]:
    """The wall distances a ray-cast wall reading declares: each of ``distances`` (for the
    N, E, S, W rays) and each times ``SQRT_HALF`` (for the diagonals), sorted, once each.

    >>> ray_thresholds([70.0, 140.0])
    (49.49747468305833, 70.0, 98.99494936611666, 140.0)
    """
    return tuple(sorted({*distances, *(t * SQRT_HALF for t in distances)}))


def ray_within(bands: tuple[int, int, int, int], direction: int, distance: float,
               thresholds: Sequence[float]) -> bool:
    """Whether a wall is within ``distance`` along ``direction`` (0..7 = N, NE, ..., NW) of a
    point whose wall bands over ``thresholds`` (``ray_thresholds``) are ``bands``.

    The ray from the centre along direction d meets a wall within D when: for N, E, S, W,
    the distance from the centre to that wall's line is <= D; for a diagonal (NE: the N and
    E walls, SE: E and S, SW: S and W, NW: W and N), the smaller of the distances to its two
    walls' lines is <= D * SQRT_HALF (the ray meets the first of them after sqrt(2) times
    that distance; a corner counts once). The thresholds compared are the declared floats,
    so the segment planner knows every boundary.

    >>> ts = ray_thresholds([70.0, 140.0])
    >>> bands = (4, 4, 4, 1)  # 60 from the W wall line (beyond 49.5, within 70), far from the rest
    >>> [ray_within(bands, d, t, ts) for d, t in ((6, 70.0), (5, 70.0), (5, 140.0))]
    [True, False, True]
    """
    if direction % 2 == 0:  # N, E, S, W: that wall
        band, limit = bands[direction // 2], distance
    else:  # a diagonal: the nearer of its two walls
        band, limit = min(bands[direction // 2], bands[(direction // 2 + 1) % 4]), \
            distance * SQRT_HALF
    # A band counts the thresholds below the distance: distance <= t iff band <= index of t.
    return band <= thresholds.index(limit)


#: The rays of the layouts that read the 4 walls (N, E, S, W) and of those that read 8.
AXIS_RAYS: tuple[int, ...] = (0, 2, 4, 6)
ALL_RAYS: tuple[int, ...] = tuple(range(8))


def ray_bits(bands: Sequence[int], first_bits: Sequence[int]) -> int:
    """The input mask of 8 rays' bands when band b of ray d is bit ``first_bits[b] + d``
    (a band beyond the last: no bit).

    >>> bin(ray_bits((0, 1, 2, 2, 2, 2, 2, 2), (8, 16)))
    '0b100000000100000000'
    """
    mask = 0
    for d, band in enumerate(bands):
        if band < len(first_bits):
            mask |= 1 << (first_bits[band] + d)
    return mask


def walls8(params: WorldParams) -> SensorLayout:
    """``walls8``: the other agent within Vr in one of 8 sectors (no near/far): 8 inputs; a
    wall within Vr along each of the 8 move directions (``ray_within``), near (within
    near_fraction * Vr) or far (within Vr, not near): 16; nothing: 1."""
    near, vr = params.near, params.vr
    ts = ray_thresholds((near, vr))

    def wall_inputs(bands: tuple[int, int, int, int]) -> int:
        mask = 0
        for d in range(8):
            if ray_within(bands, d, near, ts):
                mask |= 1 << (8 + d)
            elif ray_within(bands, d, vr, ts):
                mask |= 1 << (16 + d)
        return mask

    return SensorLayout(
        name="walls8",
        state_names=(
            *(f"other_{d}" for d in DIRECTIONS),
            *(f"wall_near_{d}" for d in DIRECTIONS),
            *(f"wall_far_{d}" for d in DIRECTIONS),
            "nothing",
        ),
        wall_distances=ts,
        other_distances=(vr,),
        sectors=8,
        wall_inputs=wall_inputs,
        other_inputs=lambda ring, sector: 1 << sector,
        nothing=NOTHING,
        rays=ALL_RAYS,
        ray_distances=(near, vr),
        ray_inputs=lambda bands: ray_bits(bands, (8, 16)),
    )


def other_split_walls8(params: WorldParams) -> SensorLayout:
    """``other_split_walls8``: the other agent within Vr in one of 8 sectors x near (within
    near_fraction * Vr) or far (within Vr, not near): 16 inputs; a wall within Vr along each
    of the 8 move directions (``ray_within``; no near/far): 8; nothing: 1."""
    near, vr = params.near, params.vr
    ts = ray_thresholds((vr,))

    def wall_inputs(bands: tuple[int, int, int, int]) -> int:
        mask = 0
        for d in range(8):
            if ray_within(bands, d, vr, ts):
                mask |= 1 << (16 + d)
        return mask

    return SensorLayout(
        name="other_split_walls8",
        state_names=(
            *(f"other_near_{d}" for d in DIRECTIONS),
            *(f"other_far_{d}" for d in DIRECTIONS),
            *(f"wall_{d}" for d in DIRECTIONS),
            "nothing",
        ),
        wall_distances=ts,
        other_distances=(near, vr),
        sectors=8,
        wall_inputs=wall_inputs,
        other_inputs=lambda ring, sector: 1 << (sector if ring == 0 else 8 + sector),
        nothing=NOTHING,
        rays=ALL_RAYS,
        ray_distances=(vr,),
        ray_inputs=lambda bands: ray_bits(bands, (16,)),
    )


#: The 16 bearings of ``other16``, clockwise from north (N, NNE, NE, ENE, ...).
BEARINGS16: tuple[str, ...] = ("N", "NNE", "NE", "ENE", "E", "ESE", "SE", "SSE",
                               "S", "SSW", "SW", "WSW", "W", "WNW", "NW", "NNW")


def other16(params: WorldParams) -> SensorLayout:
    """``other16`` (issue 26, reading 1): the other agent within Vr in one of 16 sectors of
    22.5° (sector 0 centred on north, no near/far): 16 inputs; each of the 4 walls within Vr
    of the centre, near or far (as ``split``): 8; nothing: 1. Finer aim in the chase with
    ``split``'s wall inputs (the fleeing EA maps a bearing to its 8 move directions:
    ``sim.escape.away_direction``)."""
    near, vr = params.near, params.vr

    return SensorLayout(
        name="other16",
        state_names=(
            *(f"other_{b}" for b in BEARINGS16),
            *(f"wall_near_{w}" for w in WALLS),
            *(f"wall_far_{w}" for w in WALLS),
            "nothing",
        ),
        wall_distances=(near, vr),
        other_distances=(vr,),
        sectors=16,
        wall_inputs=split_wall_inputs,
        other_inputs=lambda ring, sector: 1 << sector,
        nothing=NOTHING,
        rays=AXIS_RAYS,
        ray_distances=(near, vr),
        ray_inputs=split_wall_inputs,
    )


#: The sensor layouts by name (``sim.sensor_layout``); add yours here and its name to
#: ``sim.params.SENSOR_LAYOUT_NAMES`` (every one has 25 inputs; docs/segments.md says what a
#: layout declares).
SENSOR_LAYOUTS: dict[str, Callable[[WorldParams], SensorLayout]] = {
    "split": split,
    "walls8": walls8,
    "other_split_walls8": other_split_walls8,
    "other16": other16,
}
DEFAULT_LAYOUT = "other16"
assert tuple(SENSOR_LAYOUTS) == SENSOR_LAYOUT_NAMES, "sim.params names every layout"


def make_sensor_layout(name: str, params: WorldParams) -> SensorLayout:
    """Build the named layout for ``params``; ValueError names the ones that exist."""
    try:
        factory = SENSOR_LAYOUTS[name]
    except KeyError:
        raise ValueError(
            f"unknown sensor layout {name!r}: choose one of {', '.join(SENSOR_LAYOUTS)}"
        ) from None
    return factory(params)


@lru_cache(maxsize=64)
def layout_of(params: WorldParams) -> SensorLayout:
    """The configured layout, ``params.sensor_layout``, built for ``params``."""
    return make_sensor_layout(params.sensor_layout, params)


def state_names(params: WorldParams) -> tuple[str, ...]:
    """The names of the 25 inputs of the configured layout (network nodes, strength-table
    rows, figures): ``split``'s are ``STATE_NAMES``.

    >>> state_names(WorldParams(sensor_layout="walls8"))[:2]
    ('other_N', 'other_NE')
    """
    return layout_of(params).state_names


class Sensor:
    """Computes both agents' input masks from their centres, by a layout's declarations
    (distances centre to centre for the other agent, centre to the wall line for walls;
    within means <=). Visibility (the other agent within Vr, for the detect and lose-sight
    events) is the world's rule, the same for every layout."""

    __slots__ = (
        "_arena",
        "_bands",
        "_half",
        "_nothing",
        "_other",
        "_reach2",
        "_rings2",
        "_sectors",
        "_top",
        "_vr2",
        "_wall_far",
        "_wall_max",
        "_wall_ts",
        "_walls",
        "_width",
        "layout",
    )

    def __init__(self, params: WorldParams, layout: SensorLayout | None = None) -> None:
        if layout is None:
            layout = layout_of(params)
        self.layout = layout
        self._arena = params.arena_size
        self._vr2 = params.vr * params.vr
        ts = layout.wall_distances
        self._wall_ts = list(ts)
        self._wall_max = ts[-1] if ts else -math.inf
        self._bands = b = len(ts) + 1  # per wall: nearer than each distance, or beyond all
        # Every combination of the four bands, indexed ((N * b + E) * b + S) * b + W.
        self._walls = tuple(
            layout.wall_inputs((i // b**3, i // b**2 % b, i // b % b, i % b)) for i in range(b**4)
        )
        self._wall_far = self._walls[-1]  # every wall beyond the largest distance
        self._rings2 = [d * d for d in layout.other_distances]
        self._reach2 = self._rings2[-1] if self._rings2 else -1.0
        n = max(layout.sectors, 1)
        self._sectors = n
        self._half = math.pi / n if layout.sectors else 0.0
        self._width = 2 * math.pi / n
        self._top = n // 2 if layout.sectors else 0
        self._other = tuple(
            layout.other_inputs(ring, sector)
            for ring in range(len(layout.other_distances))
            for sector in range(n)
        )
        self._nothing = 1 << layout.nothing

    def walls(self, x: float, y: float) -> int:
        """Mask of the wall inputs of the point (x, y)."""
        ts, top, arena = self._wall_ts, self._wall_max, self._arena
        # Most points are far from every wall: one table entry (the same comparisons as the
        # bisections below, t < distance).
        if x > top and y > top and arena - x > top and arena - y > top:
            return self._wall_far
        b = len(ts) + 1
        return self._walls[
            ((bisect_left(ts, arena - y) * b + bisect_left(ts, arena - x)) * b
             + bisect_left(ts, y)) * b + bisect_left(ts, x)
        ]

    def sense(self, cx: float, cy: float, ex: float, ey: float) -> tuple[int, int, bool]:
        """(CA's input mask, EA's input mask, whether they see each other)."""
        # ``walls`` inlined for both agents: this runs at every step that needs Python.
        ts, top, arena, b, table = (
            self._wall_ts, self._wall_max, self._arena, self._bands, self._walls)
        if cx > top and cy > top and arena - cx > top and arena - cy > top:
            ca_mask = self._wall_far
        else:
            ca_mask = table[((bisect_left(ts, arena - cy) * b + bisect_left(ts, arena - cx)) * b
                             + bisect_left(ts, cy)) * b + bisect_left(ts, cx)]
        if ex > top and ey > top and arena - ex > top and arena - ey > top:
            ea_mask = self._wall_far
        else:
            ea_mask = table[((bisect_left(ts, arena - ey) * b + bisect_left(ts, arena - ex)) * b
                             + bisect_left(ts, ey)) * b + bisect_left(ts, ex)]
        dx = ex - cx
        dy = ey - cy
        d2 = dx * dx + dy * dy
        if d2 <= self._reach2:
            n = self._sectors
            row = bisect_left(self._rings2, d2) * n
            if self._half:
                sector = int((math.atan2(dx, dy) + self._half) // self._width) % n
                # The EA sees the CA in the opposite sector, by definition (no second atan2).
                ca_mask |= self._other[row + sector]
                ea_mask |= self._other[row + (sector + self._top) % n]
            else:
                ca_mask |= self._other[row]
                ea_mask |= self._other[row]
        if not ca_mask:
            ca_mask = self._nothing
        if not ea_mask:
            ea_mask = self._nothing
        return ca_mask, ea_mask, d2 <= self._vr2


class ObstacleSensor(Sensor):
    """``Sensor`` in a world with obstacles (docs/design.md §9): an agent's wall inputs are
    the layout's ``ray_inputs`` of one band per ray, the nearer of the arena's (the same
    comparisons with the same declared floats as ``wall_inputs``: along N, E, S, W the
    distance to that wall's line against each D; along a diagonal the nearer of its two
    walls' against D * SQRT_HALF) and the obstacles' (``sim.obstacles.ObstacleField``: the
    ray D long meets one). An agent far from every obstacle reads as in ``Sensor``."""

    __slots__ = ("_axis_ts", "_diag_ts", "_ray_cache", "_wall_bits", "field")

    def __init__(self, params: WorldParams, layout: SensorLayout | None = None) -> None:
        super().__init__(params, layout)
        from sim.obstacles import ObstacleField

        layout = self.layout
        if layout.ray_inputs is None or not layout.rays:
            raise ValueError(f"sensor layout {layout.name!r} declares no rays: it cannot see "
                             "obstacles (sim.obstacles)")
        self._axis_ts = list(layout.ray_distances)
        self._diag_ts = [d * SQRT_HALF for d in layout.ray_distances]
        #: Every bit a wall reading can set: an agent near an obstacle keeps its other bits.
        bits = 0
        for i in range(len(self._walls)):
            bits |= self._walls[i]
        for mask in self._other:
            if mask & bits:
                raise ValueError(f"sensor layout {layout.name!r}: its wall and other-agent "
                                 "inputs share bits; it cannot see obstacles")
        self._wall_bits = bits | self._nothing
        self._ray_cache: dict[tuple[int, ...], int] = {}
        self.field = ObstacleField(params.obstacles, layout.rays, layout.ray_distances,
                                   params.radius, 0.0)

    def ray_walls(self, x: float, y: float) -> int:
        """The wall input bits of an agent at (x, y), arena and obstacles by rays."""
        arena, axis = self._arena, self._axis_ts
        # N, E, S, W: the distances to the wall lines (the order of ``WALLS``).
        gaps = (arena - y, arena - x, y, x)
        near = self.field.bands(x, y)
        bands = near
        if min(gaps) <= axis[-1]:  # else the arena's walls are beyond every ray's reach
            bands = self._arena_rays(gaps, near)
        key = tuple(bands)
        found = self._ray_cache.get(key)
        if found is None:
            assert self.layout.ray_inputs is not None  # checked in __init__
            found = self._ray_cache[key] = self.layout.ray_inputs(key)
        return found

    def _arena_rays(self, gaps: tuple[float, float, float, float], near: list[int]) -> list[int]:
        """Per ray, the nearer band of the arena's walls and of the obstacles' (``near``)."""
        axis, diag = self._axis_ts, self._diag_ts
        bands = []
        for r, d in enumerate(self.layout.rays):
            if d % 2 == 0:
                band = bisect_left(axis, gaps[d // 2])
            else:
                band = bisect_left(diag, min(gaps[d // 2], gaps[(d // 2 + 1) % 4]))
            bands.append(near[r] if near[r] < band else band)
        return bands

    def sense(self, cx: float, cy: float, ex: float, ey: float) -> tuple[int, int, bool]:
        ca_mask, ea_mask, visible = Sensor.sense(self, cx, cy, ex, ey)
        is_near = self.field.is_near
        if is_near(cx, cy):
            ca_mask = (ca_mask & ~self._wall_bits) | self.ray_walls(cx, cy) or self._nothing
        if is_near(ex, ey):
            ea_mask = (ea_mask & ~self._wall_bits) | self.ray_walls(ex, ey) or self._nothing
        return ca_mask, ea_mask, visible


def make_sensor(params: WorldParams, layout: SensorLayout | None = None) -> Sensor:
    """The sensor of ``params``' world: an ``ObstacleSensor`` when it has obstacles."""
    return ObstacleSensor(params, layout) if params.obstacles else Sensor(params, layout)
