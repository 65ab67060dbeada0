"""Headless videos of recorded trials: pygame-ce draws each frame off-screen (plain surfaces: no
video driver, no window), imageio-ffmpeg's bundled ffmpeg encodes MP4 (libx264, yuv420p) and
Pillow writes GIF. ``import renderers`` does not import pygame: the first drawing
does."""

from __future__ import annotations

from renderers.frame import FrameDrawer
from renderers.options import (
    BACKGROUND_COLOR,
    CA_COLOR,
    CAPTURE_COLOR,
    EA_COLOR,
    OVERLAY_HEIGHT,
    PRESETS,
    WALL_COLOR,
    WALL_TOUCH_COLOR,
    VideoLabel,
    VideoOptions,
    frame_count,
    frame_size,
    frame_steps,
)
from renderers.video import VIDEO_FORMATS, render_trial

__all__ = [
    "BACKGROUND_COLOR",
    "CAPTURE_COLOR",
    "CA_COLOR",
    "EA_COLOR",
    "OVERLAY_HEIGHT",
    "PRESETS",
    "VIDEO_FORMATS",
    "WALL_COLOR",
    "WALL_TOUCH_COLOR",
    "FrameDrawer",
    "VideoLabel",
    "VideoOptions",
    "frame_count",
    "frame_size",
    "frame_steps",
    "render_trial",
]
