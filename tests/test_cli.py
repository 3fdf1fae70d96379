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


def test_importing_the_property_suites_leaves_the_hypothesis_profile_alone() -> None:
    import subprocess
    import sys

    code = ("from hypothesis import settings\n"
            "before = settings.get_current_profile_name()\n"
            "import properties.gate_machine, properties.config_props, properties.monitor_props, "
            "properties.rerouting_props, properties.strategies, argus_kernel.testing\n"
            "print(before, settings.get_current_profile_name())\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    before, after = out.stdout.split()
    assert before == after == "default"


def test_there_is_one_flag_streams() -> None:
    import argus_kernel.testing
    import properties.strategies

    assert properties.strategies.flag_streams is argus_kernel.testing.flag_streams
