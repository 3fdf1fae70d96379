"""A lean install (issue 14): the runtime depends on numpy alone, everything else is an extra, and every
installed package lives inside the `argus_kernel` namespace (the repository keeps its proofs/,
properties/ and benchmarks/ folders; they install as argus_kernel.proofs, .properties, .benchmarks)."""

from __future__ import annotations

import tomllib
from importlib import metadata
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_every_installed_package_is_inside_the_argus_kernel_namespace() -> None:
    cfg = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))["tool"]["setuptools"]
    assert all(p == "argus_kernel" or p.startswith("argus_kernel.") for p in cfg["packages"])
    for name, folder in cfg["package-dir"].items():
        assert name.startswith("argus_kernel.") and (ROOT / folder / "__init__.py").is_file()
    import argus_kernel.benchmarks.kernel
    import argus_kernel.proofs.registry
    import argus_kernel.properties.strategies

    for mod, folder in ((argus_kernel.proofs.registry, "proofs"), (argus_kernel.properties.strategies, "properties"),
                        (argus_kernel.benchmarks.kernel, "benchmarks")):
        assert Path(str(mod.__file__)).resolve().parent == (ROOT / folder).resolve()


def test_the_runtime_requires_numpy_alone() -> None:
    required = [r for r in metadata.requires("argus-kernel") or [] if "extra ==" not in r]
    assert [r.split(">")[0].split("=")[0].strip() for r in required] == ["numpy"], required
    extras = set(metadata.metadata("argus-kernel").get_all("Provides-Extra") or [])
    assert {"verify", "sim", "evidence", "test", "all"} <= extras


def test_the_version_is_written_once_per_file_and_agrees() -> None:
    """`argus_kernel.version` (read by the package root, the CLI and the audit log's header) and
    pyproject.toml carry the same version."""
    from argus_kernel import __version__
    from argus_kernel.version import __version__ as version

    project = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))["project"]
    assert __version__ == version == project["version"]
