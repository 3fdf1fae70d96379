"""Shipped benchmarks (`argus-kernel bench …`, or `python -m benchmarks.<name>`)."""
