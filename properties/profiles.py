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


def scaled_settings(ci_examples: int, thorough_examples: int) -> settings:
    """Settings for a suite that needs more examples than the profile default (e.g. F-b: ≥ 2,000 in CI)."""
    name = os.environ.get(PROFILE_ENV, DEFAULT_PROFILE)
    n = thorough_examples if name == "thorough" else ci_examples
    return settings(settings.get_profile(name), max_examples=n)
