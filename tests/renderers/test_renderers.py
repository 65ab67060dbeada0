"""Videos of real recorded trials, read back: frame counts, sizes, where the bodies are drawn,
a capture's last frame, headless use without SDL_VIDEODRIVER, GIF, atomic writes, options."""

from __future__ import annotations

import dataclasses
import itertools
import math
import os
import random
import subprocess
import sys
from pathlib import Path
from typing import Any

import imageio.v2 as iio
import numpy as np
import pytest

import renderers
from renderers import (
    BACKGROUND_COLOR,
    CA_COLOR,
    EA_COLOR,
    FrameDrawer,
    VideoLabel,
    VideoOptions,
    frame_count,
    frame_size,
    frame_steps,
    render_trial,
)
from sim import ACTION_NAMES, N_ACTIONS, WorldParams, make_escape_strategy, run_trial
from sim.trial import Event, Trajectory, TrialResult

ROOT = Path(__file__).resolve().parents[2]
LABEL = VideoLabel(task="a", method="ps", seed=7, trial=12)


class RandomCA:
    """A seeded CA picking uniformly among the 17 actions."""

    def __init__(self, seed: int) -> None:
        self.rng = random.Random(seed)

    def select(self, inputs: tuple[int, ...]) -> int:
        return self.rng.randrange(N_ACTIONS)

    def reward(self, events: tuple[Event, ...]) -> None:
        pass


class WalkEast:
    """A CA that always walks east: from the default start it runs into the static EA."""

    def select(self, inputs: tuple[int, ...]) -> int:
        return ACTION_NAMES.index("walk_E")

    def reward(self, events: tuple[Event, ...]) -> None:
        pass


def random_trial(params: WorldParams, seed: int = 3, task: str = "flee") -> TrialResult:
    escape = make_escape_strategy(task, params)
    return run_trial(params, RandomCA(seed), escape, random.Random(seed + 1), record=True)


def trajectory_of(result: TrialResult) -> Trajectory:
    assert result.trajectory is not None
    return result.trajectory


@pytest.fixture(scope="module")
def short_params() -> WorldParams:
    # The trajectories these tests draw were chosen in split, rounds 1 and 2's layout.
    return WorldParams(e_ca0=300.0, sensor_layout="split")


@pytest.fixture(scope="module")
def moving(short_params: WorldParams) -> TrialResult:
    """A short trial in which both bodies move: a random CA against the fleeing EA, started
    within sight of each other."""
    params = WorldParams(e_ca0=300.0, ca_start=(200.0, 250.0), ea_start=(300.0, 250.0),
                          sensor_layout="split")
    result = random_trial(params, seed=5)
    traj = trajectory_of(result)
    assert len(set(zip(traj.ea_x, traj.ea_y, strict=True))) > 10, "the EA should move"
    assert len(set(zip(traj.ca_x, traj.ca_y, strict=True))) > 10, "the CA should move"
    return result


@pytest.fixture(scope="module")
def capture() -> tuple[WorldParams, TrialResult]:
    params = WorldParams()
    result = run_trial(
        params, WalkEast(), make_escape_strategy("static", params), random.Random(0), record=True
    )
    assert result.success
    return params, result


def read_frames(path: Path) -> list[np.ndarray]:
    reader: Any = iio.get_reader(path)  # imageio's stubs do not know the ffmpeg reader
    with reader:
        return [np.asarray(frame) for frame in reader]


def patch(frame: np.ndarray, x: float, y: float, arena: float, scale: float) -> np.ndarray:
    """Mean colour of the 3x3 pixels at the world point (x, y), computed independently of
    the renderer: x right, y flipped, the arena in the top-left square."""
    col = int(x * scale)
    row = int((arena - y) * scale)
    return frame[row - 1 : row + 2, col - 1 : col + 2].reshape(-1, 3).mean(axis=0)


def pixels(drawer: FrameDrawer, step: int) -> np.ndarray:
    """Draw ``step`` and return the frame as rows x columns x RGB (from the bgr0 bytes)."""
    drawer.draw(step)
    width, height = drawer.size
    raw = np.frombuffer(drawer.frame_bytes(), np.uint8).reshape(height, width, 4)
    return raw[:, :, 2::-1].copy()


def close(color: np.ndarray, expected: tuple[int, int, int], tolerance: float = 40.0) -> bool:
    """Within ``tolerance`` per channel: allows yuv420p chroma subsampling and H.264 error."""
    return bool(np.max(np.abs(color - np.array(expected))) <= tolerance)


# -- frame arithmetic ---------------------------------------------------------------------


@pytest.mark.parametrize("steps", [0, 1, 2, 9, 10, 11, 100, 997])
@pytest.mark.parametrize("skip", [1, 2, 3, 10, 1000])
def test_frame_steps_start_end_and_spacing(steps: int, skip: int) -> None:
    drawn = list(frame_steps(steps, skip))
    assert drawn[0] == 0
    assert drawn[-1] == steps
    gaps = [b - a for a, b in itertools.pairwise(drawn)]
    assert all(0 < g <= skip for g in gaps)
    assert all(g == skip for g in gaps[:-1])
    assert frame_count(steps, skip) == len(drawn) == math.ceil(steps / skip) + 1


@pytest.mark.parametrize("scale", [0.25, 0.5, 1, 1.1, 2, 3.3])
@pytest.mark.parametrize("overlay", [True, False])
def test_frame_size_even_and_as_documented(scale: float, overlay: bool) -> None:
    width, height = frame_size(500.0, VideoOptions(scale=scale, overlay=overlay))
    assert width % 2 == 0 and height % 2 == 0
    assert 500 * scale <= width < 500 * scale + 2
    strip = height - width
    assert strip == 0 if not overlay else 60 * scale <= strip < 60 * scale + 2


# -- MP4 -----------------------------------------------------------------------------------


@pytest.mark.parametrize(("fps", "skip"), [(30.0, 1), (12.0, 7)])
def test_mp4_frame_count_and_fps(
    tmp_path: Path, moving: TrialResult, short_params: WorldParams, fps: float, skip: int
) -> None:
    path = render_trial(
        trajectory_of(moving),
        short_params,
        tmp_path / "trial.mp4",
        LABEL,
        VideoOptions(fps=fps, frame_skip=skip),
    )
    reader: Any = iio.get_reader(path)
    with reader:
        meta = reader.get_meta_data()
        assert meta["codec"] == "h264"
        assert meta["pix_fmt"].startswith("yuv420p")
        assert meta["fps"] == pytest.approx(fps)
        n = sum(1 for _ in reader)
    assert n == frame_count(moving.steps, skip)


@pytest.mark.parametrize(
    ("scale", "overlay", "size"),
    [(1, True, (500, 560)), (2, False, (1000, 1000)), (0.5, True, (250, 280))],
)
def test_mp4_frame_size(
    tmp_path: Path,
    moving: TrialResult,
    short_params: WorldParams,
    scale: float,
    overlay: bool,
    size: tuple[int, int],
) -> None:
    options = VideoOptions(scale=scale, overlay=overlay, frame_skip=50)
    path = render_trial(trajectory_of(moving), short_params, tmp_path / "s.mp4", LABEL, options)
    frames = read_frames(path)
    assert frame_size(500.0, options) == size
    assert {f.shape for f in frames} == {(size[1], size[0], 3)}


@pytest.mark.parametrize("scale", [1.0, 2.0])
def test_mp4_bodies_drawn_at_recorded_positions(
    tmp_path: Path, moving: TrialResult, short_params: WorldParams, scale: float
) -> None:
    skip = 4
    path = render_trial(
        trajectory_of(moving),
        short_params,
        tmp_path / "p.mp4",
        LABEL,
        VideoOptions(scale=scale, frame_skip=skip),
    )
    frames = read_frames(path)
    steps = list(frame_steps(moving.steps, skip))
    traj = trajectory_of(moving)
    for index in (0, len(frames) // 3, 2 * len(frames) // 3, len(frames) - 1):
        step = steps[index]
        frame = frames[index].astype(float)
        ca = patch(frame, traj.ca_x[step], traj.ca_y[step], 500.0, scale)
        ea = patch(frame, traj.ea_x[step], traj.ea_y[step], 500.0, scale)
        assert close(ca, CA_COLOR), (step, ca)
        assert close(ea, EA_COLOR), (step, ea)
        # And not just anywhere: one frame earlier/later positions differ, the centres fit.
        assert not close(ca, EA_COLOR) and not close(ea, CA_COLOR)


def test_mp4_capture_last_frame_shows_bodies_touching(
    tmp_path: Path, capture: tuple[WorldParams, TrialResult]
) -> None:
    params, result = capture
    traj = trajectory_of(result)
    scale = 2.0
    path = render_trial(
        traj, params, tmp_path / "c.mp4", LABEL, VideoOptions(scale=scale, frame_skip=25)
    )
    last = read_frames(path)[-1].astype(float)
    cx, cy, ex, ey = traj.ca_x[-1], traj.ca_y[-1], traj.ea_x[-1], traj.ea_y[-1]
    assert math.dist((cx, cy), (ex, ey)) <= 2 * params.radius + 1.0
    assert close(patch(last, cx, cy, 500.0, scale), CA_COLOR)
    assert close(patch(last, ex, ey, 500.0, scale), EA_COLOR)
    # Every pixel on the segment between the centres is body, none floor: they touch.
    palette = np.array([CA_COLOR, EA_COLOR, BACKGROUND_COLOR], dtype=float)
    for t in np.linspace(0.0, 1.0, 41):
        x, y = cx + t * (ex - cx), cy + t * (ey - cy)
        pixel = last[int((500.0 - y) * scale), int(x * scale)]
        nearest = int(np.argmin(np.abs(palette - pixel).sum(axis=1)))
        assert nearest != 2, (t, pixel)


def test_frames_do_not_depend_on_drawing_order(
    moving: TrialResult, short_params: WorldParams
) -> None:
    traj = trajectory_of(moving)
    options = VideoOptions(trail=40)
    order = [0, 5, 180, moving.steps, 90, 3, moving.steps - 1, 120]
    mixed = FrameDrawer(traj, short_params, LABEL, options)
    for step in order:
        fresh = FrameDrawer(traj, short_params, LABEL, options)
        for earlier in range(0, step, 17):  # a fresh drawer that came up to step in order
            fresh.draw(earlier)
        fresh.draw(step)
        mixed.draw(step)
        assert mixed.frame_bytes() == fresh.frame_bytes(), step


@pytest.mark.parametrize("rewarded", [True, False])
def test_wall_touches_and_overlay_are_drawn(short_params: WorldParams, rewarded: bool) -> None:
    """A CA that walks into the west wall: the touch marker appears at the contact point once
    the touch happened (also when wall touches earn no reward), the energy bar shrinks."""
    short_params = dataclasses.replace(short_params, reward_wall_touch=rewarded)

    class WalkWest(WalkEast):
        def select(self, inputs: tuple[int, ...]) -> int:
            return ACTION_NAMES.index("run_W")

    result = run_trial(
        short_params,
        WalkWest(),
        make_escape_strategy("static", short_params),
        random.Random(0),
        record=True,
    )
    traj = trajectory_of(result)
    touch = next(i for i, n in enumerate(traj.wall_touches, start=1) if n)
    assert (Event.WALL_TOUCH in traj.events[touch - 1]) is rewarded
    drawer = FrameDrawer(traj, short_params, LABEL, VideoOptions(trail=0))
    before_img = pixels(drawer, touch - 1)
    after_img = pixels(drawer, touch)
    row = int(500.0 - traj.ca_y[touch])
    marker = renderers.WALL_TOUCH_COLOR
    near_wall = (slice(row - 8, row + 9), slice(0, 4))

    def has_marker(img: np.ndarray) -> bool:
        return bool((np.abs(img[near_wall].astype(int) - marker).sum(axis=2) < 30).any())

    assert not has_marker(before_img) and has_marker(after_img)
    # The energy bar: full at the start, empty at the end (the trial ran out of energy).
    bar_row = slice(520, 535)
    full = np.abs(pixels(drawer, 0)[bar_row, 260:490].astype(int) - (90, 200, 110)).sum(axis=2)
    empty = np.abs(pixels(drawer, result.steps)[bar_row, 260:490].astype(int) - (90, 200, 110))
    assert (full < 10).mean() > 0.5
    assert (empty.sum(axis=2) < 10).mean() == 0.0


# -- GIF, atomic writes, headless ----------------------------------------------------------


def test_gif_readable_with_bodies(
    tmp_path: Path, moving: TrialResult, short_params: WorldParams
) -> None:
    skip = 9
    path = render_trial(
        trajectory_of(moving),
        short_params,
        tmp_path / "notes.GIF",
        LABEL,
        VideoOptions(frame_skip=skip, fps=10),
    )
    frames = [np.asarray(f)[:, :, :3].astype(float) for f in iio.mimread(path)]
    assert len(frames) == frame_count(moving.steps, skip)
    assert frames[0].shape == (560, 500, 3)
    traj = trajectory_of(moving)
    step = list(frame_steps(moving.steps, skip))[-1]
    assert close(patch(frames[-1], traj.ca_x[step], traj.ca_y[step], 500.0, 1.0), CA_COLOR, 12)
    assert close(patch(frames[-1], traj.ea_x[step], traj.ea_y[step], 500.0, 1.0), EA_COLOR, 12)


def test_atomic_write_leaves_only_the_video(
    tmp_path: Path, moving: TrialResult, short_params: WorldParams
) -> None:
    options = VideoOptions(frame_skip=30)
    render_trial(trajectory_of(moving), short_params, tmp_path / "out" / "v.mp4", LABEL, options)
    render_trial(trajectory_of(moving), short_params, tmp_path / "out" / "v.gif", LABEL, options)
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == ["v.gif", "v.mp4"]


@pytest.mark.parametrize("name", ["v.mp4", "v.gif"])
def test_interrupted_render_keeps_the_old_file_and_no_temp(
    tmp_path: Path,
    moving: TrialResult,
    short_params: WorldParams,
    monkeypatch: pytest.MonkeyPatch,
    name: str,
) -> None:
    target = tmp_path / name
    target.write_bytes(b"old video")
    calls = 0
    draw = FrameDrawer.draw

    def failing_draw(self: FrameDrawer, step: int) -> object:
        nonlocal calls
        calls += 1
        if calls > 5:
            raise KeyboardInterrupt
        return draw(self, step)

    monkeypatch.setattr(FrameDrawer, "draw", failing_draw)
    with pytest.raises(KeyboardInterrupt):
        render_trial(trajectory_of(moving), short_params, target, LABEL)
    assert [p.name for p in tmp_path.iterdir()] == [name]
    assert target.read_bytes() == b"old video"


def test_headless_without_sdl_videodriver_and_the_environment_untouched(tmp_path: Path) -> None:
    """Frames need no video driver: none is set, no display opened, no greeting printed, and
    the process environment is what it was (a window elsewhere in the process keeps its
    driver)."""
    script = f"""
import os, random, sys
before = dict(os.environ)
import renderers
assert "pygame" not in sys.modules, "import renderers must not import pygame"
from sim import WorldParams, make_escape_strategy, run_trial
class Stay:
    def select(self, inputs): return 0
    def reward(self, events): pass
params = WorldParams(e_ca0=40.0)
result = run_trial(params, Stay(), make_escape_strategy("static", params), random.Random(0),
                   record=True)
renderers.render_trial(result.trajectory, params, {str(tmp_path / "h.mp4")!r})
import pygame
print(dict(os.environ) == before, "pygame" in sys.modules, pygame.display.get_init())
"""
    env = {k: v for k, v in os.environ.items()
           if k not in ("SDL_VIDEODRIVER", "DISPLAY", "PYGAME_HIDE_SUPPORT_PROMPT")}
    done = subprocess.run(
        [sys.executable, "-c", script],
        cwd=ROOT,
        env=env,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.split() == ["True", "True", "False"]  # no display was opened
    assert len(read_frames(tmp_path / "h.mp4")) == 41


# -- options and errors -------------------------------------------------------------------


@pytest.mark.parametrize(
    ("field", "value", "message"),
    [
        ("fps", 0, "video.fps = 0: must be > 0 and <= 240"),
        ("fps", -5.0, "video.fps = -5: must be > 0 and <= 240"),
        ("fps", float("nan"), "video.fps = nan: must be a finite number (> 0 and <= 240)"),
        ("fps", "30", "video.fps = '30': must be a number (> 0 and <= 240)"),
        ("frame_skip", 0, "video.frame_skip = 0: must be an integer >= 1 and <= 10000"),
        ("frame_skip", 1.5, "video.frame_skip = 1.5: must be an integer (>= 1 and <= 10000)"),
        ("frame_skip", True, "video.frame_skip = True: must be an integer (>= 1 and <= 10000)"),
        ("scale", 0.0, "video.scale = 0: must be > 0 and <= 8"),
        ("scale", 100, "video.scale = 100: must be > 0 and <= 8"),
        ("trail", -1, "video.trail = -1: must be an integer >= 0"),
        ("overlay", 1, "video.overlay = 1: must be true or false"),
        ("crf", 52, "video.crf = 52: must be an integer >= 0 and <= 51"),
        ("preset", "warp", "video.preset = 'warp': must be one of ultrafast, superfast, "
         "veryfast, faster, fast, medium, slow, slower, veryslow"),
    ],
)
def test_invalid_options_raise_naming_field_and_value(
    field: str, value: object, message: str
) -> None:
    with pytest.raises(ValueError) as info:
        VideoOptions(**{field: value})  # type: ignore[arg-type]
    assert str(info.value) == message


@pytest.mark.parametrize("kwargs", [{"seed": -1}, {"trial": 1.0}, {"task": 1}, {"method": None}])
def test_invalid_label_raises(kwargs: dict[str, object]) -> None:
    fields: dict[str, object] = {"task": "a", "method": "ps", "seed": 0, "trial": 0} | kwargs
    with pytest.raises(ValueError, match="label"):
        VideoLabel(**fields)  # type: ignore[arg-type]


def test_bad_extension_and_trajectory(
    tmp_path: Path, moving: TrialResult, short_params: WorldParams
) -> None:
    with pytest.raises(ValueError, match=r"\.mp4, \.gif"):
        render_trial(trajectory_of(moving), short_params, tmp_path / "v.avi")
    broken = Trajectory(ca_x=[1.0], ca_y=[1.0], ea_x=[], ea_y=[], energy=[1.0])
    with pytest.raises(ValueError, match="ea_x"):
        render_trial(broken, short_params, tmp_path / "v.mp4")
    drawer = FrameDrawer(trajectory_of(moving), short_params)
    with pytest.raises(ValueError, match="step"):
        drawer.draw(moving.steps + 1)
    assert list(tmp_path.iterdir()) == []


class Rotate:
    """A CA that runs N, E, S, W, N, ..., each for 8 selections: into every wall."""

    def __init__(self) -> None:
        self.turns = itertools.cycle(ACTION_NAMES.index(f"run_{d}") for d in "NESW"
                                     for _ in range(8))

    def select(self, inputs: tuple[int, ...]) -> int:
        return next(self.turns)

    def reward(self, events: tuple[Event, ...]) -> None:
        pass


@pytest.mark.parametrize("which", ["moving", "capture", "walls"])
def test_a_drawer_extended_step_by_step_draws_the_whole_trajectorys_frames(
    which: str, moving: TrialResult, short_params: WorldParams,
    capture: tuple[WorldParams, TrialResult],
) -> None:
    """What an environment does (append a step, extend, draw) gives the frame of a drawer
    built on the trajectory up to that step (trails, markers, capture ring, overlay text,
    which says "step t/t"), and the arena of the whole trajectory's frame."""
    if which == "moving":
        params, result = short_params, moving
    elif which == "capture":
        params, result = capture
    else:
        params = WorldParams(arena_size=100.0, ca_start=(30.0, 50.0), ea_start=(75.0, 25.0),
                             vr=40.0, e_ca0=1000.0, hold_limit=5, sensor_layout="split")
        result = run_trial(params, Rotate(), make_escape_strategy("random", params),
                           random.Random(2), record=True)
        assert sum(trajectory_of(result).wall_touches) > 3
    traj = trajectory_of(result)
    options = VideoOptions(trail=40)
    whole = FrameDrawer(traj, params, None, options)
    live = traj.head(0)
    drawer = FrameDrawer(live, params, None, options)
    width = drawer.size[0]
    per_state = ("ca_x", "ca_y", "ea_x", "ea_y", "energy")
    per_step = ("ca_action", "ea_action", "ca_inputs", "events", "wall_touches")
    for t in range(traj.steps + 1):
        if t:
            for name in per_state:
                getattr(live, name).append(getattr(traj, name)[t])
            for name in per_step:
                getattr(live, name).append(getattr(traj, name)[t - 1])
            live.captured = traj.captured and t == traj.steps
        assert drawer.extend() == t
        if t % 7 == 0 or t == traj.steps:
            frame = pixels(drawer, t)
            head = FrameDrawer(traj.head(t), params, None, options)
            assert frame.tobytes() == pixels(head, t).tobytes(), t
            assert frame[:width].tobytes() == pixels(whole, t)[:width].tobytes(), t
            rgb = drawer.rgb_array()
            assert rgb.dtype == np.uint8 and rgb.flags.writeable
            assert np.array_equal(rgb, frame), t


def test_obstacles_are_drawn_in_the_walls_colour() -> None:
    from renderers.frame import FrameDrawer
    from renderers.options import WALL_COLOR

    block = [{"kind": "polygon", "points": [[300, 300], [360, 300], [360, 340], [300, 340]]}]
    for obstacles, expected in (([], False), (block, True)):
        params = WorldParams(e_ca0=5.0, obstacles=obstacles)
        drawer = FrameDrawer(trajectory_of(random_trial(params)), params)
        frame = drawer.draw(0)
        # The block's centre (330, 320), on screen y flipped.
        assert (tuple(frame.get_at((330, 500 - 320)))[:3] == WALL_COLOR) is expected
