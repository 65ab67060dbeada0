"""Two independent tabular Q-learners, the CA chasing and the EA escaping, through the
PettingZoo environment, and the CA's capture rate per block of episodes as a PNG.

    pip install -e '.[gym]'
    python docs/examples/two_agents.py --episodes 300 --out two_agents.png

``PursuitParallelEnv(ea="agent")``: both agents act at every step, each on its own 25 inputs.
The CA is rewarded for detect and capture and punished for wall touches and losing sight;
the EA gets the negation of the CA's capture, detect and lose-sight rewards. Each agent
chooses only when the paper's rule asks (``infos[agent]["<agent>_must_select"]``) and holds
its action in between; its Q update at the next choice uses the rewards collected meanwhile.
Neither knows the other learns (independent learners).
"""

from __future__ import annotations

import argparse
from collections import defaultdict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from experiments.envs.parallel import PursuitParallelEnv


class Learner:
    """Epsilon-greedy Q-learning over decisions (the steps where the agent chooses)."""

    def __init__(self, n: int, rng: np.random.Generator, alpha: float = 0.2,
                 gamma: float = 0.95, epsilon: float = 0.1) -> None:
        self.q: defaultdict[bytes, np.ndarray] = defaultdict(lambda: np.zeros(n))
        self.n, self.rng = n, rng
        self.alpha, self.gamma, self.epsilon = alpha, gamma, epsilon
        self.state: bytes | None = None
        self.action = 0
        self.collected = 0.0

    def choose(self, obs: np.ndarray) -> int:
        """Update the last decision with what it collected, then pick an action."""
        state = obs.tobytes()
        self._update(self.gamma * self.q[state].max())
        values = self.q[state]
        self.action = (int(self.rng.integers(self.n)) if self.rng.random() < self.epsilon
                       else int(self.rng.choice(np.flatnonzero(values == values.max()))))
        self.state = state
        return self.action

    def end(self, obs: np.ndarray, terminated: bool) -> None:
        """The episode ended: a capture is terminal, running out of energy is not."""
        self._update(0.0 if terminated else self.gamma * self.q[obs.tobytes()].max())
        self.state = None

    def _update(self, future: float) -> None:
        if self.state is not None:
            values = self.q[self.state]
            values[self.action] += self.alpha * (self.collected + future - values[self.action])
        self.collected = 0.0


def train(episodes: int, seed: int, task: str) -> tuple[list[bool], list[int]]:
    """Both agents learn for ``episodes`` episodes; per episode: captured?, world steps."""
    env = PursuitParallelEnv(task=task, ea="agent")
    rng = np.random.default_rng(seed)
    learners = {agent: Learner(int(env.action_space(agent).n), rng)
                for agent in env.possible_agents}
    captured, steps = [], []
    for episode in range(episodes):
        observations, infos = env.reset(seed=seed + episode)
        actions = {}
        while env.agents:
            for agent, learner in learners.items():
                if infos[agent][f"{agent}_must_select"]:
                    actions[agent] = learner.choose(observations[agent])
            observations, rewards, terminations, _, infos = env.step(actions)
            for agent, learner in learners.items():
                learner.collected += rewards[agent]
        for agent, learner in learners.items():
            learner.end(observations[agent], terminations[agent])
        captured.append(terminations["ca"])
        steps.append(infos["ca"]["steps"])
    return captured, steps


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=300)
    parser.add_argument("--block", type=int, default=25, help="episodes per point")
    parser.add_argument("--task", default="a", choices=["a", "b", "c"],
                        help="only the world's config matters: the EA is the second learner")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", default="two_agents.png", help="the capture-rate curve (PNG)")
    args = parser.parse_args()
    captured, steps = train(args.episodes, args.seed, args.task)
    block = min(args.block, len(captured))
    starts = range(0, len(captured) - block + 1, block)
    fig, axis = plt.subplots(figsize=(6, 3.5))
    axis.plot([b + block for b in starts], [np.mean(captured[b:b + block]) for b in starts],
              marker="o")
    axis.set_ylim(0, 1)
    axis.set_xlabel(f"episodes (blocks of {block})")
    axis.set_ylabel("CA's capture rate")
    axis.set_title("independent Q-learners: CA chases, EA escapes")
    fig.tight_layout()
    fig.savefig(args.out, dpi=100)
    print(f"capture rate: first {block} episodes {np.mean(captured[:block]):.2f}, last "
          f"{block} {np.mean(captured[-block:]):.2f}; mean steps {np.mean(steps):.0f}; "
          f"curve in {args.out}")


if __name__ == "__main__":
    main()
