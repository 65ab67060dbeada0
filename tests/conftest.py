"""What every test shares: Hypothesis' profiles, chosen by the environment. ``dev`` (the
default) keeps the suite within its time budget; ``thorough`` (``CI=true``, which .ci/run
sets, or ``HYPOTHESIS_PROFILE=thorough``) runs the property tests that take their count from
the profile with many more examples, so CI runs the README's command and still searches
harder. A test that sets its own ``max_examples`` keeps it under both."""

from __future__ import annotations

import os

from hypothesis import HealthCheck, settings

settings.register_profile("dev", max_examples=80, deadline=None,
                          suppress_health_check=[HealthCheck.too_slow])
settings.register_profile("thorough", parent=settings.get_profile("dev"), max_examples=500)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE")
                      or ("thorough" if os.environ.get("CI") == "true" else "dev"))
