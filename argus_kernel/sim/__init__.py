"""Closed-loop evaluation (issue 6): a small deterministic simulator, the scenario library, flawed ADS
stand-ins, perception models and the paper's metrics. Not on the kernel's runtime path: the kernel imports
nothing from here; this package may use more than numpy (matplotlib for plots, tqdm for progress)."""
