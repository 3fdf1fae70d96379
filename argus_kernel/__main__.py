"""`python -m argus_kernel …` runs the `argus-kernel` command line (argus_kernel/cli.py)."""

from argus_kernel.cli import main

raise SystemExit(main())
