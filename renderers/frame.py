"""Draws one frame of a recorded trial off-screen with pygame: arena and walls, the CA's
sensor circle, fading trails, wall-touch and capture markers, both bodies, and the text strip;
obstacles (``sim.obstacles``) are drawn filled in the walls' colour.

Speed (a video is drawn frame after frame): the static background is drawn once and blitted;
markers are baked into a copy of it as the frames pass them; trails are a few polylines in
fading colour buckets; text that never changes is rendered once and the rest is cached by
string."""

from __future__ import annotations

import bisect
import sys
from typing import Any

from renderers._pygame import load_pygame
from renderers.options import (
    BACKGROUND_COLOR,
    CA_COLOR,
    CAPTURE_COLOR,
    EA_COLOR,
    RGB,
    WALL_COLOR,
    WALL_TOUCH_COLOR,
    VideoLabel,
    VideoOptions,
    frame_size,
)
from sim.actions import ACTION_NAMES
from sim.obstacles import nearest_point
from sim.params import WorldParams
from sim.trial import Event, Trajectory

__all__ = ["FrameDrawer", "check_trajectory"]

OVERLAY_BACKGROUND: RGB = (28, 30, 36)
TEXT_COLOR: RGB = (235, 235, 235)
ENERGY_COLOR: RGB = (90, 200, 110)
#: Fading trail buckets: oldest first, each a blend of the floor and the body's colour.
TRAIL_BUCKETS = 5
#: A marker is ringed for this many steps after its event.
FLASH_STEPS = 20

_EVENT_TEXT = {
    Event.CAPTURE: "+capture",
    Event.DETECT: "+detect",
    Event.WALL_TOUCH: "-wall touch",
    Event.LOSE_SIGHT: "-lose sight",
}


def _blend(a: RGB, b: RGB, t: float) -> RGB:
    """The colour a fraction ``t`` of the way from ``a`` to ``b``."""
    return (
        round(a[0] + (b[0] - a[0]) * t),
        round(a[1] + (b[1] - a[1]) * t),
        round(a[2] + (b[2] - a[2]) * t),
    )


def check_trajectory(trajectory: Trajectory) -> int:
    """The number of steps of ``trajectory``, after checking its lists agree (ValueError)."""
    steps = trajectory.steps
    per_state = {
        "ca_x": trajectory.ca_x,
        "ca_y": trajectory.ca_y,
        "ea_x": trajectory.ea_x,
        "ea_y": trajectory.ea_y,
        "energy": trajectory.energy,
    }
    for name, values in per_state.items():
        if len(values) != steps + 1:
            raise ValueError(
                f"trajectory.{name} has {len(values)} entries: must have steps + 1 = "
                f"{steps + 1} (was it recorded with run_trial(record=True)?)"
            )
    for name, per_step in (("events", trajectory.events),
                           ("wall_touches", trajectory.wall_touches)):
        if len(per_step) != steps:
            raise ValueError(
                f"trajectory.{name} has {len(per_step)} entries: must have steps = {steps}"
            )
    return steps


class FrameDrawer:
    """Draws the frames of one recorded trajectory; ``draw(step)`` in any order, fastest when
    the steps increase.

    Parameters
    ----------
    trajectory : sim.trial.Trajectory
        From ``run_trial(..., record=True)``.
    params : sim.params.WorldParams
        The world the trajectory was recorded in (arena size, body radius, Vr, E_ca0).
    label : VideoLabel or None
        What the overlay's first line says; None leaves it out.
    options : VideoOptions
        Scale, trail length and whether to draw the overlay (the encoding fields are unused).

    Attributes
    ----------
    size : tuple of int
        (width, height) of every frame, see ``renderers.frame_size``.
    surface : pygame.Surface
        The frame last drawn (32-bit, R, G, B in the masks 0xFF0000, 0xFF00, 0xFF).
    pixel_format : str
        ffmpeg's name of the surface's byte layout (``"bgr0"`` on little-endian machines).

    Examples
    --------
    >>> import random
    >>> from sim import WorldParams, make_escape_strategy, run_trial
    >>> class Stay:
    ...     def select(self, inputs): return 0
    ...     def reward(self, events): pass
    >>> params = WorldParams(e_ca0=10.0)
    >>> result = run_trial(params, Stay(), make_escape_strategy("static", params),
    ...                    random.Random(0), record=True)
    >>> drawer = FrameDrawer(result.trajectory, params, VideoLabel("a", "ps", 0, 1))
    >>> drawer.draw(result.steps).get_size() == drawer.size == (500, 560)
    True
    """

    def __init__(
        self,
        trajectory: Trajectory,
        params: WorldParams,
        label: VideoLabel | None = None,
        options: VideoOptions | None = None,
    ) -> None:
        pg = load_pygame()
        self._pg = pg
        options = options if options is not None else VideoOptions()
        self.steps = check_trajectory(trajectory)
        self.trajectory = trajectory
        self.params = params
        self.label = label
        self.options = options
        self.size = frame_size(params.arena_size, options)
        width = self.size[0]
        self.scale = scale = options.scale
        arena = params.arena_size
        self.pixel_format = "bgr0" if sys.byteorder == "little" else "0rgb"
        self.surface: Any = pg.Surface(self.size, 0, 32, (0xFF0000, 0xFF00, 0xFF, 0))
        # Screen coordinates: pymunk's origin is south-west with y up; the screen's is
        # north-west with y down.
        self._ca = [
            (x * scale, (arena - y) * scale)
            for x, y in zip(trajectory.ca_x, trajectory.ca_y, strict=True)
        ]
        self._ea = [
            (x * scale, (arena - y) * scale)
            for x, y in zip(trajectory.ea_x, trajectory.ea_y, strict=True)
        ]
        self._radius = params.radius * scale
        self._vr = params.vr * scale
        self._line = max(1, round(scale))
        self._dot = max(2.0, 3.0 * scale)  # wall-touch marker radius
        self._arena_rect = pg.Rect(0, 0, width, width)
        self._wall = max(2, round(2 * scale))
        self._interior = self._arena_rect.inflate(-2 * self._wall, -2 * self._wall)
        self._ca_trail = [
            _blend(BACKGROUND_COLOR, CA_COLOR, 0.15 + 0.55 * (b + 1) / TRAIL_BUCKETS)
            for b in range(TRAIL_BUCKETS)
        ]
        self._ea_trail = [
            _blend(BACKGROUND_COLOR, EA_COLOR, 0.15 + 0.55 * (b + 1) / TRAIL_BUCKETS)
            for b in range(TRAIL_BUCKETS)
        ]
        self._sensor_color = _blend(BACKGROUND_COLOR, CA_COLOR, 0.35)
        self._markers = self._find_markers()
        self._marker_steps = [m[0] for m in self._markers]
        self._texts: dict[str, Any] = {}
        self._font: Any = None
        if options.overlay:
            self._font = pg.font.Font(None, max(8, round(16 * scale)))
            self._last_reward = self._last_reward_texts()
        self._background = self._draw_background()
        self._marked = self._background.copy()
        self._marked_until = -1  # markers of steps <= this are baked into _marked

    # -- preparation ----------------------------------------------------------------------

    def _find_markers(self) -> list[tuple[int, RGB, float, float]]:
        """(step, colour, screen x, screen y) of every wall touch and capture, in step order
        (from the trajectory's contacts, so they show even when those events earn no reward).
        A wall touch is marked at the contact point on the nearest wall(s); a capture midway
        between the bodies."""
        markers: list[tuple[int, RGB, float, float]] = []
        for step in range(1, self.trajectory.steps + 1):
            markers.extend(self._markers_at(step))
        return markers

    def _markers_at(self, step: int) -> list[tuple[int, RGB, float, float]]:
        """The markers of one step (see ``_find_markers``)."""
        arena, scale = self.params.arena_size, self.scale
        touches = self.trajectory.wall_touches[step - 1]
        captured = step == self.trajectory.steps and self.trajectory.captured
        if not touches and not captured:
            return []
        markers = []
        cx, cy = self._ca[step]
        if touches:
            x, y = cx / scale, arena - cy / scale  # world coordinates again
            walls = sorted(
                [
                    (arena - y, (x, arena)),  # N
                    (arena - x, (arena, y)),  # E
                    (y, (x, 0.0)),  # S
                    (x, (0.0, y)),  # W
                    # Obstacles are walls: their nearest points compete with the arena's.
                    *(nearest_point(o.vertices, x, y) for o in self.params.obstacles),
                ]
            )
            for _, (wx, wy) in walls[:touches]:
                markers.append((step, WALL_TOUCH_COLOR, wx * scale, (arena - wy) * scale))
        if captured:
            ex, ey = self._ea[step]
            markers.append((step, CAPTURE_COLOR, (cx + ex) / 2, (cy + ey) / 2))
        return markers

    def extend(self) -> int:
        """Take in the steps appended to the trajectory since it was last read (a trajectory
        that grows while it is shown, e.g. an environment's: append a step, set ``captured``
        if it captured, then ``extend`` and ``draw``); the number of steps now."""
        old = self.steps
        self.steps = steps = check_trajectory(self.trajectory)
        arena, scale, traj = self.params.arena_size, self.scale, self.trajectory
        for t in range(old + 1, steps + 1):
            self._ca.append((traj.ca_x[t] * scale, (arena - traj.ca_y[t]) * scale))
            self._ea.append((traj.ea_x[t] * scale, (arena - traj.ea_y[t]) * scale))
            new = self._markers_at(t)
            self._markers.extend(new)
            self._marker_steps.extend(m[0] for m in new)
            if self._font is not None:
                events = traj.events[t - 1]
                self._last_reward.append(
                    f"last reward: {' '.join(_EVENT_TEXT[e] for e in events)} (step {t})"
                    if events else self._last_reward[-1])
        return steps

    def _last_reward_texts(self) -> list[str]:
        """Per state index 0..steps: the overlay's text on the latest reward events so far."""
        texts = ["last reward: none"]
        current = texts[0]
        for step, events in enumerate(self.trajectory.events, start=1):
            if events:
                words = " ".join(_EVENT_TEXT[e] for e in events)
                current = f"last reward: {words} (step {step})"
            texts.append(current)
        return texts

    def _draw_background(self) -> Any:
        """The parts that never change: floor, walls, overlay strip and its fixed text."""
        pg = self._pg
        width, height = self.size
        surface = self.surface.copy()
        surface.fill(BACKGROUND_COLOR)
        pg.draw.rect(surface, WALL_COLOR, self._arena_rect, self._wall)
        arena, scale = self.params.arena_size, self.scale
        for obstacle in self.params.obstacles:  # drawn as the walls are, filled
            pg.draw.polygon(surface, WALL_COLOR,
                            [(x * scale, (arena - y) * scale) for x, y in obstacle.vertices])
        if self.options.overlay:
            strip = pg.Rect(0, width, width, height - width)
            surface.fill(OVERLAY_BACKGROUND, strip)
            if self.label is not None:
                surface.blit(self._text(self.label.text), self._text_position(0))
            bar = self._energy_bar()
            pg.draw.rect(surface, TEXT_COLOR, bar.inflate(2, 2), 1)
        return surface

    def _text_position(self, line: int) -> tuple[int, int]:
        width, height = self.size
        pad = max(2, round(6 * self.scale))
        line_height = (height - width - 2 * pad) / 3
        return pad, width + pad + round(line * line_height)

    def _energy_bar(self) -> Any:
        """The rectangle of the full energy bar, right half of the overlay's second line."""
        width = self.size[0]
        x, y = self._text_position(1)
        bar_height = max(3, round(10 * self.scale))
        return self._pg.Rect(width // 2, y + 1, width // 2 - x, bar_height)

    def _text(self, text: str) -> Any:
        found = self._texts.get(text)
        if found is None:
            found = self._font.render(text, True, TEXT_COLOR, OVERLAY_BACKGROUND)
            if len(self._texts) > 4096:  # step and energy texts of a long video
                self._texts.clear()
            self._texts[text] = found
        return found

    # -- drawing --------------------------------------------------------------------------

    def _bake_markers(self, step: int) -> None:
        """Make ``_marked`` the background with every marker of steps <= ``step``."""
        if step < self._marked_until:
            self._marked = self._background.copy()
            self._marked_until = -1
        circle = self._pg.draw.circle
        dot = self._dot
        ring = max(1, round(2 * self.scale))
        for when, color, x, y in self._markers:
            if self._marked_until < when <= step:
                if color == CAPTURE_COLOR:
                    circle(self._marked, color, (x, y), 3 * self._radius, ring)
                else:
                    circle(self._marked, color, (x, y), dot)
        self._marked_until = step

    def _trail(self, points: list[tuple[float, float]], colors: list[RGB], step: int) -> None:
        trail = self.options.trail
        first = max(0, step - trail)
        if step - first < 1:
            return
        lines, surface, width = self._pg.draw.lines, self.surface, self._line
        # Bucket b covers the b-th fifth of the trail's full length, oldest first; the buckets
        # share their end points so the polyline has no gaps.
        for b, color in enumerate(colors):
            start = max(first, step - trail + (trail * b) // TRAIL_BUCKETS)
            stop = min(step, step - trail + (trail * (b + 1)) // TRAIL_BUCKETS)
            if stop > start:
                lines(surface, color, False, points[start : stop + 1], width)

    def draw(self, step: int) -> Any:
        """Draw the state after ``step`` (0 = the start, ``steps`` = the end) into
        ``self.surface`` and return it."""
        if isinstance(step, bool) or not isinstance(step, int) or not 0 <= step <= self.steps:
            raise ValueError(f"step = {step!r}: must be an integer from 0 to {self.steps}")
        pg = self._pg
        circle = pg.draw.circle
        surface = self.surface
        if step != self._marked_until:
            self._bake_markers(step)
        surface.blit(self._marked, (0, 0))
        ca, ea = self._ca[step], self._ea[step]

        # Sensor circle and trails stay off the walls; the bodies may overlap them (pymunk's
        # contacts are soft), but never the overlay strip.
        surface.set_clip(self._interior)
        circle(surface, self._sensor_color, ca, self._vr, self._line)
        if self.options.trail:
            self._trail(self._ea, self._ea_trail, step)
            self._trail(self._ca, self._ca_trail, step)
        surface.set_clip(self._arena_rect)
        circle(surface, EA_COLOR, ea, self._radius)
        circle(surface, CA_COLOR, ca, self._radius)
        # Fresh events on top of the bodies (a touching CA would hide its wall mark), as a
        # growing ring that stays clear of the body centres.
        for when, color, x, y in self._recent_markers(step):
            if color == WALL_TOUCH_COLOR:
                circle(surface, color, (x, y), self._dot)
            circle(surface, color, (x, y), 2.5 * self._radius + 3 * (step - when) / 4, self._line)
        surface.set_clip(None)

        if self._font is not None:
            self._draw_overlay(step)
        return surface

    def _recent_markers(self, step: int) -> list[tuple[int, RGB, float, float]]:
        lo = bisect.bisect_right(self._marker_steps, step - FLASH_STEPS)
        hi = bisect.bisect_right(self._marker_steps, step)
        return self._markers[lo:hi]

    def _draw_overlay(self, step: int) -> None:
        surface, traj = self.surface, self.trajectory
        energy = traj.energy[step]
        blit = surface.blit
        blit(self._text(f"step {step}/{self.steps}   energy {energy:.0f}"), self._text_position(1))
        bar = self._energy_bar()
        fraction = min(1.0, max(0.0, energy / self.params.e_ca0))
        if fraction > 0.0:
            bar.width = max(1, round(bar.width * fraction))
            surface.fill(ENERGY_COLOR, bar)
        action = ACTION_NAMES[traj.ca_action[step - 1]] if step > 0 else "-"
        blit(
            self._text(f"action {action}   {self._last_reward[step]}"),
            self._text_position(2),
        )

    def rgb_array(self) -> Any:
        """The frame last drawn as a new ``numpy`` array of shape (height, width, 3),
        ``uint8`` RGB, rows top to bottom (Gymnasium's ``rgb_array`` render mode)."""
        import numpy as np

        # tobytes is the fastest way out of the surface (~1 ms at 500 x 560, surfarray's
        # array3d ~2.5); the bytearray makes the array writable.
        pixels = bytearray(self._pg.image.tobytes(self.surface, "RGB"))
        width, height = self.size
        return np.frombuffer(pixels, dtype=np.uint8).reshape(height, width, 3)

    def frame_bytes(self) -> Any:
        """The raw pixels of the frame last drawn (``pixel_format``, rows top to bottom) as a
        buffer that stays valid until the next ``draw``: a copy, so the surface is not left
        locked."""
        return self.surface.get_buffer().raw
