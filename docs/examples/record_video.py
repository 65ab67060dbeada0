"""Record episodes of the pursuit world as MP4 with Gymnasium's RecordVideo wrapper.

    pip install -e '.[gym]'
    python docs/examples/record_video.py --task b --episodes 3 --record 2 --out videos/

The CA here is a hand-written chaser, not a learner: it runs towards the EA whenever it sees
it (inputs 0-15: the EA near or far, by sector) and otherwise walks in a random direction.
It chooses only when the paper's rule asks (``info["ca_must_select"]``: its inputs changed or
its hold limit passed) and repeats its action in between: one world step and one frame per
``step`` (``hold_actions=True`` would hold for it, with one frame per choice). Frames are
drawn by the project's renderer (``render_mode="rgb_array"``: arena, sensor circle, trails,
markers, and a text strip with the step, energy, action and last reward); moviepy encodes
them. RecordVideo keeps an episode's frames in memory until it ends (840 kB a frame at
500 x 560): for long episodes pass ``render_options=renderers.VideoOptions(scale=0.5)``.
"""

from __future__ import annotations

import argparse
import random
from pathlib import Path

import gymnasium
import numpy as np

import experiments.envs  # noqa: F401  (registers pursuit-bn/Pursuit-v0)

RUN = 9  # actions 9..16: run N, NE, E, ... NW; sector k of the inputs is direction k
WALK = 1  # actions 1..8: walk N, NE, ...


def chase(obs: np.ndarray, rng: random.Random) -> int:
    """Run towards the EA's sector when it is seen, else walk somewhere at random."""
    seen = np.flatnonzero(obs[:16])
    if seen.size:
        return RUN + int(seen[0]) % 8
    return WALK + rng.randrange(8)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--task", default="b", choices=["a", "b", "c"])
    parser.add_argument("--episodes", type=int, default=3)
    parser.add_argument("--record", type=int, default=2, help="record the first N episodes")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", default="videos", help="folder for the MP4 files")
    parser.add_argument("--max-steps", type=int, default=None,
                        help="truncate each episode after this many steps (shorter videos)")
    args = parser.parse_args()
    env = gymnasium.make("pursuit-bn/Pursuit-v0", task=args.task, render_mode="rgb_array",
                         max_steps=args.max_steps)
    env = gymnasium.wrappers.RecordVideo(
        env, args.out, name_prefix=f"pursuit-{args.task}", disable_logger=True,
        episode_trigger=lambda episode: episode < args.record)
    rng = random.Random(args.seed)
    obs, info = env.reset(seed=args.seed)
    for episode in range(args.episodes):
        action = 0
        while True:
            if info["ca_must_select"]:
                action = chase(obs, rng)
            obs, _, terminated, truncated, info = env.step(action)
            if terminated or truncated:
                break
        outcome = "captured" if terminated else "truncated"
        print(f"episode {episode}: {outcome} after {info['steps']} steps")
        obs, info = env.reset()
    env.close()  # writes the last video
    for video in sorted(Path(args.out).glob(f"pursuit-{args.task}-*.mp4")):
        print(video)


if __name__ == "__main__":
    main()
