"""The pursuit world as environments for other RL code (docs/env.md; needs the ``gym``
extra): ``PursuitEnv``, the Gymnasium environment for the CA (``gym_env``), and
``PursuitParallelEnv``, the PettingZoo one with the EA as a second agent (``parallel``), both
over what ``common`` holds. Importing this package registers ``pursuit-bn/Pursuit-v0``, so
``gymnasium.make("experiments.envs:pursuit-bn/Pursuit-v0")`` works."""

from experiments.envs.gym_env import ENV_ID, PursuitEnv

__all__ = ["ENV_ID", "PursuitEnv"]
