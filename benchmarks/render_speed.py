"""Frames per second of rendering a recorded trial end to end (draw + encode + write the
file), and of drawing alone, for a random CA against the random EA, cut to exactly N steps.

    python benchmarks/render_speed.py [--steps 1000] [--scale 1] [--preset veryfast]
                                      [--format mp4] [--repeats 3] [--no-overlay]
"""

from __future__ import annotations

import argparse
import random
import statistics
import sys
import tempfile
import time
from pathlib import Path

# Measure the checkout this file is in, not whichever one is installed (editable installs
# of another worktree would otherwise win).
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from renderers import FrameDrawer, VideoLabel, VideoOptions, frame_count, render_trial
from sim import RandomPolicy, WorldParams, make_escape_strategy, run_trial
from sim.trial import Trajectory


def recorded_trial(params: WorldParams, steps: int) -> Trajectory:
    """The first seeded random trial with at least ``steps`` steps, cut to ``steps``."""
    for seed in range(10_000):
        result = run_trial(
            params,
            RandomPolicy(random.Random(seed)),
            make_escape_strategy("random", params),
            random.Random(seed + 1),
            record=True,
        )
        traj = result.trajectory
        if traj is not None and result.steps >= steps:
            return traj.head(steps)
    raise RuntimeError(f"no random trial of {steps} steps found")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=1000, help="steps of the trial")
    parser.add_argument("--scale", type=float, default=1.0, help="pixels per world unit")
    parser.add_argument("--preset", default="veryfast", help="libx264 preset")
    parser.add_argument("--format", choices=("mp4", "gif"), default="mp4")
    parser.add_argument("--repeats", type=int, default=3, help="repeats; the median is shown")
    parser.add_argument("--no-overlay", action="store_true", help="leave out the text strip")
    args = parser.parse_args()

    # Energy to spare, so a random CA's trial lasts the requested steps.
    params = WorldParams(e_ca0=max(2000.0, 4.0 * args.steps))
    traj = recorded_trial(params, args.steps)
    options = VideoOptions(scale=args.scale, preset=args.preset, overlay=not args.no_overlay)
    label = VideoLabel("c", "ps", 0, 1)
    frames = frame_count(traj.steps)

    draw_times = []
    for _ in range(args.repeats):
        drawer = FrameDrawer(traj, params, label, options)
        start = time.perf_counter()
        for step in range(traj.steps + 1):
            drawer.draw(step)
            drawer.frame_bytes()
        draw_times.append(time.perf_counter() - start)

    total_times = []
    size = 0
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / f"bench.{args.format}"
        for _ in range(args.repeats):
            start = time.perf_counter()
            render_trial(traj, params, path, label, options)
            total_times.append(time.perf_counter() - start)
            size = path.stat().st_size

    width, height = drawer.size
    print(
        f"{frames} frames of {width}x{height} ({args.format}, preset {args.preset}, "
        f"{size / 1e3:.0f} kB), median of {args.repeats}:"
    )
    draw = statistics.median(draw_times)
    total = statistics.median(total_times)
    print(f"  draw only (+ frame bytes): {frames / draw:7.0f} fps  ({draw / frames * 1e3:.2f} ms)")
    print(f"  end to end (draw + encode): {frames / total:6.0f} fps  ({total:.2f} s)")


if __name__ == "__main__":
    main()
