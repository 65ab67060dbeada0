"""``experiments.power``, the path docs/preregistration.md shows, kept as an alias of
``experiments.stats.power``."""

from experiments.stats.power import power_helps, power_no_effect, seeds_needed

__all__ = ["power_helps", "power_no_effect", "seeds_needed"]
