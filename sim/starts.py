"""Random starts (``sim.starts = "random"``, issue 27): each trial's two start centres, drawn
from a stream of their own that depends only on the run's seed and the trial's number, so a
replay, a fork, a resumed run or a video of trial t draws the same starts without carrying any
state, and the CA's, the EA's and the search's streams do not shift (docs/design.md §9)."""

from __future__ import annotations

import math

import numpy as np

from sim.obstacles import touches
from sim.params import WorldParams
from sim.world import Starts

__all__ = ["MAX_DRAWS", "START_STREAM", "draw_starts", "trial_starts"]

#: The run's ``numpy.random.SeedSequence(seed)`` children 0, 1, 2 are the CA's, the EA's and
#: the search's (``experiments.runner.seed_streams``); child 3 is the starts', and its child t
#: (spawn key (3, t)) trial t's.
START_STREAM = 3
#: Draws of a pair of starts before giving up (a world with no room for them).
MAX_DRAWS = 10_000


def draw_starts(params: WorldParams, rng: np.random.Generator) -> Starts:
    """Both start centres, uniform over the arena (a body's radius from its walls), redrawn
    until neither body touches an obstacle and they are more than ``2 * radius`` and at least
    ``start_distance`` apart. ValueError after ``MAX_DRAWS`` pairs.

    >>> a, b = draw_starts(WorldParams(start_distance=300.0), np.random.default_rng(1))
    >>> round(math.dist(a, b)) >= 300
    True
    """
    low, high, radius = params.radius, params.arena_size - params.radius, params.radius
    shapes = [o.vertices for o in params.obstacles]
    apart = max(params.start_distance, 2 * radius * (1 + 1e-9))
    for _ in range(MAX_DRAWS):
        x0, y0, x1, y1 = (float(v) for v in rng.uniform(low, high, 4))
        ca, ea = (x0, y0), (x1, y1)
        if math.dist(ca, ea) < apart:
            continue
        if any(touches(s, ca, radius) or touches(s, ea, radius) for s in shapes):
            continue
        return ca, ea
    raise ValueError(f"sim.starts = \"random\": no two starts clear of the obstacles and "
                     f"{apart:g} apart in {MAX_DRAWS} draws; lower sim.start_distance or "
                     "make room")


def trial_starts(params: WorldParams, seed: int | tuple[int, ...], trial: int) -> Starts:
    """Trial ``trial``'s starts in the run of ``seed`` (``draw_starts`` from the stream with
    spawn key (START_STREAM, trial) of ``SeedSequence(seed)``)."""
    stream = np.random.SeedSequence(seed, spawn_key=(START_STREAM, trial))
    return draw_starts(params, np.random.default_rng(stream))
