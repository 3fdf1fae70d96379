"""Hypothesis settings profiles shared by the property suites in ``properties/``.

Profiles: "ci" (200 examples, no deadline, derandomized: reproducible in CI) and "thorough" (5000 examples,
no deadline). ``load_profile()`` activates the one named by the environment variable
``ARGUS_HYPOTHESIS_PROFILE`` (default "ci").
"""

from __future__ import annotations

import os

from hypothesis import settings

__all__ = ["DEFAULT_PROFILE", "PROFILE_ENV", "load_profile"]

PROFILE_ENV = "ARGUS_HYPOTHESIS_PROFILE"
DEFAULT_PROFILE = "ci"

settings.register_profile("ci", max_examples=200, deadline=None, derandomize=True)
settings.register_profile("thorough", max_examples=5000, deadline=None)


def load_profile() -> str:
    """Load the profile named by ``$ARGUS_HYPOTHESIS_PROFILE`` (default "ci") and return its name."""
    name = os.environ.get(PROFILE_ENV, DEFAULT_PROFILE)
    settings.load_profile(name)
    return name
