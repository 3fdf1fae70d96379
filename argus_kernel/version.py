"""The package version, in a module of its own so that any module can read it without importing the package
root (which imports the kernel). pyproject.toml carries the same string (tests/test_packaging.py)."""

from __future__ import annotations

__all__ = ["__version__"]

__version__ = "0.1.0"
