"""A pygame window that shows frames as they come, for the environments' ``render_mode="human"``.

SDL picks its video driver from the display it finds (X11 or Wayland under ``DISPLAY`` or
``WAYLAND_DISPLAY``, or the driver the caller named in ``SDL_VIDEODRIVER``); the window
changes nothing in ``os.environ`` (what pygame's display calls add there is taken out).
Without a display, opening it raises one ``RuntimeError`` that says so and points to
``render_mode="rgb_array"``."""

from __future__ import annotations

import os
from typing import Any

import numpy as np

from renderers._pygame import load_pygame, restore_environ

__all__ = ["NoDisplayError", "Window"]


class NoDisplayError(RuntimeError):
    """``render_mode="human"`` was asked for where SDL finds no display."""


#: SDL's drivers without a screen: a fallback when no display is found (SDL 2.32 falls back
#: to ``offscreen``), used only when the caller names one in ``SDL_VIDEODRIVER``.
_SCREENLESS = ("offscreen", "dummy", "evdev")


def _open_display() -> Any:
    """pygame with its display initialised (``NoDisplayError`` when SDL finds none), and
    ``os.environ`` as it was."""
    pg = load_pygame()
    if pg.display.get_init():
        return pg
    before = dict(os.environ)
    try:
        pg.display.init()
        driver = pg.display.get_driver()
    except pg.error as error:
        driver, reason = None, str(error)
    finally:
        restore_environ(before)
    if driver in _SCREENLESS and os.environ.get("SDL_VIDEODRIVER") != driver:
        pg.display.quit()
        driver, reason = None, f"its only video driver is {driver!r}, which has no screen"
    if driver is None:
        raise NoDisplayError(
            f"render_mode='human' opens a window, but SDL finds no display ({reason}): "
            "run under a display (DISPLAY or WAYLAND_DISPLAY set, e.g. Xvfb) or use "
            "render_mode='rgb_array'")
    return pg


class Window:
    """A window the size of the first frame shown, paced at ``fps`` frames per second.

    Parameters
    ----------
    title : str
        The window's caption.
    fps : float
        ``show`` waits so that frames come at most this often (0: no wait).

    Notes
    -----
    Construction checks that a display exists (``NoDisplayError`` otherwise) but opens no
    window; the first ``show`` does. A copy (pickle, deepcopy) has no window: it opens its
    own at its first ``show``.
    """

    def __init__(self, title: str = "pursuit-bn", fps: float = 30.0) -> None:
        self.title = title
        self.fps = float(fps)
        _open_display()
        self._screen: Any = None
        self._clock: Any = None

    def show(self, frame: np.ndarray) -> None:
        """Draw ``frame`` (H x W x 3 ``uint8``) in the window, opening it if needed."""
        pg = _open_display()
        height, width = frame.shape[:2]
        if self._screen is None or self._screen.get_size() != (width, height):
            before = dict(os.environ)
            try:  # pygame's set_mode sets SDL_VIDEO_X11_WMCLASS when it is not set
                self._screen = pg.display.set_mode((width, height))
            finally:
                restore_environ(before)
            pg.display.set_caption(self.title)
            self._clock = pg.time.Clock()
        pg.surfarray.blit_array(self._screen, np.ascontiguousarray(frame.swapaxes(0, 1)))
        pg.event.pump()
        pg.display.flip()
        if self.fps > 0:
            self._clock.tick(self.fps)

    @property
    def is_open(self) -> bool:
        """Whether the window is on screen."""
        return self._screen is not None

    def close(self) -> None:
        """Close the window (a later ``show`` opens a new one)."""
        if self._screen is not None:
            load_pygame().display.quit()
            self._screen = self._clock = None

    def __getstate__(self) -> dict[str, Any]:
        return {**vars(self), "_screen": None, "_clock": None}
