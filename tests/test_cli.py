"""The command line's own entry points: `--version` and `python -m argus_kernel`."""

from __future__ import annotations

import pytest

from argus_kernel.cli import main


def test_version_and_python_dash_m(capsys: pytest.CaptureFixture[str]) -> None:
    import subprocess
    import sys

    import argus_kernel

    with pytest.raises(SystemExit) as done:
        main(["--version"])
    assert done.value.code == 0 and capsys.readouterr().out.strip() == f"argus-kernel {argus_kernel.__version__}"
    out = subprocess.run([sys.executable, "-m", "argus_kernel", "--version"], capture_output=True, text=True)
    assert out.returncode == 0 and out.stdout.strip() == f"argus-kernel {argus_kernel.__version__}"
