"""The one place that imports pygame: fonts initialised, without its greeting, and no video
subsystem: frames are drawn on plain surfaces, which need no display and no SDL video driver,
so the process environment is left as it was (a window, for a caller who wants one, is the
caller's own pygame.display under its own driver)."""

from __future__ import annotations

import os
from types import ModuleType

__all__ = ["load_pygame", "restore_environ"]

_PYGAME: ModuleType | None = None
_QUIET = "PYGAME_HIDE_SUPPORT_PROMPT"


def restore_environ(before: dict[str, str]) -> None:
    """Put ``os.environ`` back as ``before`` (keys added removed, keys changed reset)."""
    for key in [k for k in os.environ if k not in before]:
        del os.environ[key]
    for key, value in before.items():
        if os.environ.get(key) != value:
            os.environ[key] = value


def load_pygame() -> ModuleType:
    """Import and initialise pygame once; later calls return the same module."""
    global _PYGAME
    if _PYGAME is None:
        # pygame prints its greeting at import unless this is set; set it only for the
        # import. The import also sets SDL_VIDEO_X11_WMCLASS (to the script's name) when it
        # is unset: every key the import adds or changes is put back.
        before = dict(os.environ)
        os.environ.setdefault(_QUIET, "1")
        try:
            import pygame
        finally:
            restore_environ(before)
        pygame.font.init()
        _PYGAME = pygame
    return _PYGAME
