"""The one place that imports pygame: headless (SDL's dummy video driver unless the caller
chose another), without its greeting, fonts initialised. No display is ever opened."""

from __future__ import annotations

import os
from types import ModuleType

__all__ = ["load_pygame"]

_PYGAME: ModuleType | None = None


def load_pygame() -> ModuleType:
    """Import and initialise pygame once; later calls return the same module."""
    global _PYGAME
    if _PYGAME is None:
        # SDL reads these when pygame initialises, so they must be set before the import.
        os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
        os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")
        import pygame

        pygame.font.init()
        _PYGAME = pygame
    return _PYGAME
