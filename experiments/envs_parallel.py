"""``experiments.envs_parallel``, the path docs/env.md shows, kept as an alias of
``experiments.envs.parallel``, where the PettingZoo environment lives."""

from experiments.envs.parallel import EA_CHOICES, PursuitParallelEnv, env, parallel_env

__all__ = ["EA_CHOICES", "PursuitParallelEnv", "env", "parallel_env"]
