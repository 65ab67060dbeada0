"""Writes a recorded trial as a video file: MP4 (libx264, yuv420p, through the ffmpeg binary
that the imageio-ffmpeg wheel ships, so it works offline) or GIF (Pillow), chosen by the
file's extension. Files appear atomically: frames go to a temporary file beside the target,
which is renamed over it only when complete."""

from __future__ import annotations

import contextlib
import os
import tempfile
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from renderers.frame import FrameDrawer
from renderers.options import VideoLabel, VideoOptions, frame_steps
from sim.params import WorldParams
from sim.trial import Trajectory

__all__ = ["VIDEO_FORMATS", "render_trial"]

#: The file extensions ``render_trial`` writes.
VIDEO_FORMATS: tuple[str, ...] = (".mp4", ".gif")


def render_trial(
    trajectory: Trajectory,
    params: WorldParams,
    path: str | os.PathLike[str],
    label: VideoLabel | None = None,
    options: VideoOptions | None = None,
) -> Path:
    """Draw every ``options.frame_skip``-th step of ``trajectory`` (always its first and last)
    and write the frames to ``path``.

    Parameters
    ----------
    trajectory : sim.trial.Trajectory
        From ``run_trial(..., record=True)``.
    params : sim.params.WorldParams
        The world the trajectory was recorded in.
    path : str or os.PathLike
        Where to write; the extension chooses the format (``VIDEO_FORMATS``). Missing parent
        folders are created. An existing file is replaced, only once the new one is complete.
    label : VideoLabel or None
        Task, method, seed and trial for the overlay.
    options : VideoOptions or None
        Frame rate, frame skip, scale, trail, overlay, x264 settings; default ``VideoOptions()``.

    Returns
    -------
    pathlib.Path
        ``path``. The video has ``frame_count(trajectory.steps, options.frame_skip)`` frames
        of ``frame_size(params.arena_size, options)`` pixels.

    Notes
    -----
    MP4: H.264 (libx264, ``options.preset``, CRF ``options.crf``), yuv420p, ``options.fps``;
    frames go to ffmpeg as raw bytes straight from the surface. GIF: one palette of at most
    256 colours for all frames, no dithering, looping; every frame is held in memory until
    the end (width x height bytes each), so use a frame skip for long trials; GIF stores
    durations in hundredths of a second, so 30 fps plays at about 33 fps.
    """
    options = options if options is not None else VideoOptions()
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in VIDEO_FORMATS:
        raise ValueError(
            f"path = {str(path)!r}: the extension must be one of {', '.join(VIDEO_FORMATS)}"
        )
    drawer = FrameDrawer(trajectory, params, label, options)
    steps = frame_steps(drawer.steps, options.frame_skip)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, name = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".part")
    os.close(fd)
    temporary = Path(name)
    try:
        if suffix == ".mp4":
            _write_mp4(drawer, steps, temporary, options)
        else:
            _write_gif(drawer, steps, temporary, options)
        os.chmod(temporary, 0o644)  # mkstemp makes it private to the user
        os.replace(temporary, path)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            temporary.unlink()
        raise
    return path


def _write_mp4(
    drawer: FrameDrawer, steps: Sequence[int], path: Path, options: VideoOptions
) -> None:
    import imageio_ffmpeg

    writer = imageio_ffmpeg.write_frames(
        str(path),
        drawer.size,
        pix_fmt_in=drawer.pixel_format,
        pix_fmt_out="yuv420p",
        fps=options.fps,
        codec="libx264",
        quality=None,  # the CRF below instead
        macro_block_size=1,  # sizes are even already: never let it rescale
        ffmpeg_log_level="error",
        output_params=["-preset", options.preset, "-crf", str(options.crf), "-f", "mp4"],
    )
    writer.send(None)
    try:
        for step in steps:
            drawer.draw(step)
            writer.send(drawer.frame_bytes())
    finally:
        writer.close()  # waits for ffmpeg to finish the file
    if path.stat().st_size == 0:
        raise RuntimeError(f"ffmpeg wrote nothing to {path} (see its messages above)")


def _palette(drawer: FrameDrawer, steps: Sequence[int]) -> Any:
    """A palette image (Pillow 'P' mode) fit to the last and first frames: between them they
    show every kind of thing drawn (trails, markers, bodies, text)."""
    from PIL import Image

    width, height = drawer.size
    sample = Image.new("RGB", (width, 2 * height))
    for row, step in enumerate((steps[-1], steps[0])):
        drawer.draw(step)
        frame = Image.frombuffer("RGB", drawer.size, drawer.frame_bytes(), "raw", "BGRX", 0, 1)
        sample.paste(frame, (0, row * height))
    return sample.quantize(colors=256, method=Image.Quantize.MEDIANCUT)


def _write_gif(
    drawer: FrameDrawer, steps: Sequence[int], path: Path, options: VideoOptions
) -> None:
    from PIL import Image

    palette = _palette(drawer, steps)
    frames = []
    for step in steps:
        drawer.draw(step)
        frame = Image.frombuffer("RGB", drawer.size, drawer.frame_bytes(), "raw", "BGRX", 0, 1)
        frames.append(frame.quantize(palette=palette, dither=Image.Dither.NONE))
    frames[0].save(
        path,
        format="GIF",
        save_all=True,
        append_images=frames[1:],
        duration=round(1000 / options.fps),
        loop=0,
    )
