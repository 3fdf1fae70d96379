"""Shipped benchmarks (`argus-kernel bench …`, or `python -m argus_kernel.benchmarks.<name>`).

Each module has `run() -> dict` and `report(dict) -> str`; `main` is the shared command-line entry;
`BENCHMARKS` is the registry the command line and the evidence bundle both read (from here, below both).
"""

from __future__ import annotations

import json
import sys
from collections.abc import Callable
from typing import Any

__all__ = ["BENCHMARKS", "main"]

#: The shipped benchmarks (modules of this package), in `bench all` order.
BENCHMARKS: tuple[str, ...] = ("gate", "monitor", "rerouting", "mitigator", "kernel", "switch", "hostile")


def main(run: Callable[[], dict[str, Any]], report: Callable[[dict[str, Any]], str],
         argv: list[str] | None = None) -> int:
    """Run one benchmark and print its report (or the raw result with --json)."""
    args = argv if argv is not None else sys.argv[1:]
    result = run()
    print(json.dumps(result, indent=2) if "--json" in args else report(result))
    return 0
