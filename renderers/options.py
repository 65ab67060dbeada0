"""What a video shows and how it is encoded: two small frozen, validated dataclasses, the
colours, and the arithmetic of frame sizes and frame steps. Imports no pygame, so anything
(the CLI, a config loader) can use it cheaply. The fields are checked by the project's
``sim.validation`` constraints each field declares, so the messages read as everywhere else
(``video.fps = 0: must be > 0 and <= 240``)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from sim.params import param
from sim.validation import Choice, Flag, Interval, check_declared

__all__ = [
    "BACKGROUND_COLOR",
    "CAPTURE_COLOR",
    "CA_COLOR",
    "EA_COLOR",
    "OVERLAY_HEIGHT",
    "PRESETS",
    "WALL_COLOR",
    "WALL_TOUCH_COLOR",
    "VideoLabel",
    "VideoOptions",
    "frame_count",
    "frame_size",
    "frame_steps",
]

RGB = tuple[int, int, int]

#: The chasing agent's body (trail and sensor circle are lighter shades of it).
CA_COLOR: RGB = (220, 40, 40)
#: The escaping agent's body.
EA_COLOR: RGB = (30, 90, 220)
#: The arena's floor.
BACKGROUND_COLOR: RGB = (245, 245, 238)
#: The four walls.
WALL_COLOR: RGB = (40, 40, 40)
#: Marks where the CA touched a wall (the contact point on the wall).
WALL_TOUCH_COLOR: RGB = (240, 150, 0)
#: Ring around the point of capture.
CAPTURE_COLOR: RGB = (20, 170, 60)

#: Height of the text strip under the arena, in pixels at scale 1 (times the scale).
OVERLAY_HEIGHT = 60

#: libx264 presets, fastest first.
PRESETS: tuple[str, ...] = (
    "ultrafast",
    "superfast",
    "veryfast",
    "faster",
    "fast",
    "medium",
    "slow",
    "slower",
    "veryslow",
)


@dataclass(frozen=True)
class VideoLabel:
    """Which trial a video shows; written in the overlay.

    Parameters
    ----------
    task : str
        The EA's strategy / the paper's task (e.g. ``"a"`` or ``"static"``).
    method : str
        The CA's learning method (e.g. ``"ps"`` or ``"ps+bn"``).
    seed : int
        The run's seed.
    trial : int
        The trial's number within the run (>= 0).
    """

    task: str
    method: str
    # No default (``param`` gives one): the constraint alone, which check_declared reads.
    seed: int = field(metadata={"constraint": Interval(0, integer=True)})
    trial: int = field(metadata={"constraint": Interval(0, integer=True)})

    def __post_init__(self) -> None:
        # Any string: nothing to declare but the type.
        for name in ("task", "method"):
            if not isinstance(getattr(self, name), str):
                raise ValueError(f"label.{name} = {getattr(self, name)!r}: must be a string")
        check_declared(self, "label")

    @property
    def text(self) -> str:
        """The overlay's first line."""
        return f"task {self.task}   method {self.method}   seed {self.seed}   trial {self.trial}"


@dataclass(frozen=True)
class VideoOptions:
    """How a trajectory becomes a video. Every field is validated when built.

    Parameters
    ----------
    fps : float
        Frames per second of the output, > 0 and <= 240. Default 30.
    frame_skip : int
        Draw every k-th step (1 = every step), 1..10000; the first and the last step of the
        trial are always drawn. Default 1.
    scale : float
        Pixels per world unit, > 0 and <= 8 (integer or not). Default 1.0.
    trail : int
        Length of each body's fading trail, in steps; 0 draws none. Default 150.
    overlay : bool
        Whether to add the text strip (task, step, energy, ...) under the arena. Default True.
    crf : int
        libx264 constant rate factor, 0 (lossless) .. 51 (worst). Default 23. MP4 only.
    preset : str
        libx264 preset, one of ``PRESETS``. Default ``"veryfast"``: on a 2-core machine
        about 300 frames/s end to end at 500 x 560 against about 500 for ``"ultrafast"``, at a
        quarter of its file size (``benchmarks/render_speed.py``). MP4 only.
    """

    fps: float = param(30.0, "frames per second", Interval(0, 240, low_open=True))
    frame_skip: int = param(1, "draw every k-th step", Interval(1, 10_000, integer=True))
    scale: float = param(1.0, "pixels per world unit", Interval(0, 8, low_open=True))
    trail: int = param(150, "trail length in steps", Interval(0, integer=True))
    overlay: bool = param(True, "the text strip under the arena", Flag())
    crf: int = param(23, "libx264 constant rate factor", Interval(0, 51, integer=True))
    preset: str = param("veryfast", "libx264 preset", Choice(PRESETS))

    def __post_init__(self) -> None:
        check_declared(self, "video")


def _even(x: float) -> int:
    """The smallest even integer >= x (x rounded to 6 decimals first, so 500 * 1.1 is 550)."""
    return 2 * math.ceil(round(x, 6) / 2)


def frame_size(arena_size: float, options: VideoOptions) -> tuple[int, int]:
    """(width, height) in pixels of every frame, both even (H.264 with yuv420p needs that).

    ``width = even(arena_size * scale)`` and ``height = width + even(OVERLAY_HEIGHT * scale)``
    with the overlay (``width`` without), where ``even(x)`` rounds up to an even integer.
    The arena fills the top ``width x width`` square; the overlay strip is below it.

    >>> frame_size(500.0, VideoOptions())
    (500, 560)
    >>> frame_size(500.0, VideoOptions(scale=1.5, overlay=False))
    (750, 750)
    >>> frame_size(500.0, VideoOptions(scale=0.333))
    (168, 188)
    """
    width = _even(arena_size * options.scale)
    strip = _even(OVERLAY_HEIGHT * options.scale) if options.overlay else 0
    return width, width + strip


def frame_steps(steps: int, frame_skip: int) -> range | list[int]:
    """The steps drawn for a trial of ``steps`` steps: 0 (the start), every ``frame_skip``-th
    step, and always the last step.

    >>> list(frame_steps(10, 4))
    [0, 4, 8, 10]
    >>> list(frame_steps(8, 4))
    [0, 4, 8]
    """
    if steps < 0 or frame_skip < 1:
        raise ValueError(f"steps = {steps}, frame_skip = {frame_skip}: need steps >= 0, skip >= 1")
    drawn = range(0, steps + 1, frame_skip)
    if steps % frame_skip:
        return [*drawn, steps]
    return drawn


def frame_count(steps: int, frame_skip: int = 1) -> int:
    """How many frames a trial of ``steps`` steps yields (see ``frame_steps``).

    >>> frame_count(1000), frame_count(1000, 3), frame_count(0, 5)
    (1001, 335, 1)
    """
    return len(frame_steps(steps, frame_skip))
