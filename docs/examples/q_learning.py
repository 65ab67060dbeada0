"""Train a tabular Q-learner on the CA's side of the pursuit world through the Gymnasium
environment, and plot its learning curve (success rate and steps per block of episodes).

    pip install -e '.[gym]'
    python docs/examples/q_learning.py --task a --episodes 400 --out q_learning.png

One decision per selection of the paper's rule (``hold_actions=True``: an action is held until
the CA's inputs change or the hold limit passes), epsilon-greedy over a Q table keyed by the
observation (which of the 25 inputs are on). A capture is terminal; running out of energy is
a truncation (energy is not observed), so the last update still bootstraps.
"""

from __future__ import annotations

import argparse
from collections import defaultdict

import gymnasium
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import experiments.envs  # noqa: F401  (registers pursuit-bn/Pursuit-v0)


def train(task: str, episodes: int, seed: int, alpha: float = 0.2, gamma: float = 0.95,
          epsilon: float = 0.1) -> tuple[list[bool], list[int]]:
    """Q-learning for ``episodes`` episodes; per episode: captured?, world steps."""
    env = gymnasium.make("pursuit-bn/Pursuit-v0", task=task, hold_actions=True)
    assert isinstance(env.action_space, gymnasium.spaces.Discrete)
    n = int(env.action_space.n)
    q: defaultdict[bytes, np.ndarray] = defaultdict(lambda: np.zeros(n))
    rng = np.random.default_rng(seed)
    captured, steps = [], []
    obs, info = env.reset(seed=seed)
    for _ in range(episodes):
        state = obs.tobytes()
        while True:
            values = q[state]
            action = (int(rng.integers(n)) if rng.random() < epsilon
                      else int(rng.choice(np.flatnonzero(values == values.max()))))
            obs, reward, terminated, truncated, info = env.step(action)
            following = obs.tobytes()
            target = reward if terminated else reward + gamma * q[following].max()
            values[action] += alpha * (target - values[action])
            state = following
            if terminated or truncated:
                break
        captured.append(terminated)
        steps.append(info["steps"])
        obs, info = env.reset()
    env.close()
    return captured, steps


def plot(captured: list[bool], steps: list[int], block: int, path: str, task: str) -> None:
    """Success rate and mean world steps per block of ``block`` episodes."""
    blocks = range(0, len(captured) - block + 1, block)
    x = [b + block for b in blocks]
    rate = [float(np.mean(captured[b:b + block])) for b in blocks]
    mean_steps = [float(np.mean(steps[b:b + block])) for b in blocks]
    fig, (top, bottom) = plt.subplots(2, 1, sharex=True, figsize=(6, 5))
    top.plot(x, rate, marker="o")
    top.set_ylabel("success rate")
    top.set_ylim(0, 1)
    top.set_title(f"tabular Q-learning through PursuitEnv, task {task}")
    bottom.plot(x, mean_steps, marker="o", color="tab:red")
    bottom.set_ylabel("mean world steps")
    bottom.set_xlabel(f"episodes (blocks of {block})")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--task", default="a", choices=["a", "b", "c"])
    parser.add_argument("--episodes", type=int, default=400)
    parser.add_argument("--block", type=int, default=25, help="episodes per point")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", default="q_learning.png", help="the learning curve (PNG)")
    args = parser.parse_args()
    captured, steps = train(args.task, args.episodes, args.seed)
    plot(captured, steps, min(args.block, len(captured)), args.out, args.task)
    first, last = captured[: args.block], captured[-args.block:]
    print(f"success rate: first {len(first)} episodes {np.mean(first):.2f}, "
          f"last {len(last)} {np.mean(last):.2f}; curve in {args.out}")


if __name__ == "__main__":
    main()
