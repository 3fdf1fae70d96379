"""Runs the KernelConfig property suite of ``properties/config_props.py`` under pytest.

The profile (``ARGUS_HYPOTHESIS_PROFILE``: "ci" by default, or "thorough") comes from
``properties/profiles.py``.
"""

from argus_kernel.properties.config_props import (
    test_config_digest_identifies_config,
    test_config_every_invalid_config_raises_ConfigError_naming_field,
    test_config_every_valid_config_constructs,
    test_config_field_ranges_agree_with_validation,
    test_config_json_round_trip_is_exact,
    test_config_replace_revalidates,
)

__all__ = [
    "test_config_digest_identifies_config",
    "test_config_every_invalid_config_raises_ConfigError_naming_field",
    "test_config_every_valid_config_constructs",
    "test_config_field_ranges_agree_with_validation",
    "test_config_json_round_trip_is_exact",
    "test_config_replace_revalidates",
]
