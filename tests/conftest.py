"""Requirement ids as JUnit properties (issue 7): every test whose name names a requirement (``test_G1_…``,
``test_Fc_…``) or that carries ``@pytest.mark.requirement("F-d")`` gets a ``requirement`` property per id,
which ``pytest --junitxml`` writes into the report the evidence bundle traces.

The project's own suite opts into its hypothesis profile here (``$ARGUS_HYPOTHESIS_PROFILE``, default "ci");
importing ``properties`` never changes the active profile of a user's suite."""

from __future__ import annotations

import pytest
from argus_kernel.properties.profiles import load_profile

from argus_kernel.evidence.requirements import ids_in_name

load_profile()


def pytest_configure(config: pytest.Config) -> None:
    config.addinivalue_line("markers", "requirement(id, ...): the SPEC requirement ids this test checks")


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    for item in items:
        ids = ids_in_name(item.name)
        for mark in item.iter_markers("requirement"):
            ids += [str(a) for a in mark.args if str(a) not in ids]
        for rid in ids:
            item.user_properties.append(("requirement", rid))
