"""``experiments.runner``, the path the docs show, kept as an alias of
``experiments.run.runner``, where a run lives."""

from experiments.run.runner import Runner, learn_network, run, seed_streams

__all__ = ["Runner", "learn_network", "run", "seed_streams"]
