"""Runs, sweeps, reports and the ``pursuit-bn`` command: composes sim, learning, bayes and
renderers (docs/design.md §5)."""
