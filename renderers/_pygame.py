"""The one place that imports pygame: fonts initialised, without its greeting, and no video
subsystem: frames are drawn on plain surfaces, which need no display and no SDL video driver,
so the process environment is left as it was (a window, for a caller who wants one, is the
caller's own pygame.display under its own driver)."""

from __future__ import annotations

import os
from types import ModuleType

__all__ = ["load_pygame"]

_PYGAME: ModuleType | None = None
_QUIET = "PYGAME_HIDE_SUPPORT_PROMPT"


def load_pygame() -> ModuleType:
    """Import and initialise pygame once; later calls return the same module."""
    global _PYGAME
    if _PYGAME is None:
        # pygame prints its greeting at import unless this is set; set it only for the import.
        had = _QUIET in os.environ
        os.environ.setdefault(_QUIET, "1")
        try:
            import pygame
        finally:
            if not had:
                del os.environ[_QUIET]
        pygame.font.init()
        _PYGAME = pygame
    return _PYGAME
