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
            "import argus_kernel.properties.gate_machine, argus_kernel.properties.config_props, "
            "argus_kernel.properties.monitor_props, "
            "argus_kernel.properties.rerouting_props, argus_kernel.properties.strategies, argus_kernel.testing\n"
            "print(before, settings.get_current_profile_name())\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    before, after = out.stdout.split()
    assert before == after  # "default", or hypothesis's own "ci" when the CI variable is set


def test_there_is_one_flag_streams() -> None:
    import argus_kernel.properties.strategies

    import argus_kernel.testing

    assert argus_kernel.properties.strategies.flag_streams is argus_kernel.testing.flag_streams


@pytest.mark.parametrize("argv", [
    ["replay", "/nonexistent/drive.jsonl"],
    ["simulate", "--ads", "nobody", "--quiet"],
    ["simulate", "--ads", "staller+fast", "--quiet"],
    ["simulate", "--scenarios", "no_such_scenario", "--quiet"],
    ["verify", "--claim", "G42", "--quiet"],
    ["verify", "--claim", "F-c.bogus", "--quiet"],
])
def test_documented_mistakes_end_in_one_line_and_exit_2(argv: list[str], capsys: pytest.CaptureFixture[str],
                                                         monkeypatch: pytest.MonkeyPatch) -> None:
    if argv[0] == "verify" and argv[2] == "F-c.bogus":  # the selector is valid, the claim id is not
        import argus_kernel.proofs.registry

        monkeypatch.setattr(argus_kernel.proofs.registry, "run_all", lambda **_: [])
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(f"argus-kernel {argv[0]}: error: ")


def test_an_empty_scenario_folder_and_bad_numbers_are_refused(tmp_path: object, capsys: pytest.CaptureFixture[str]
                                                              ) -> None:
    assert main(["simulate", "--scenarios", str(tmp_path), "--quiet"]) == 2
    assert "no scenario found" in capsys.readouterr().err
    for bad in ("-3", "0", "two"):
        with pytest.raises(SystemExit) as done:
            main(["simulate", "--jobs", bad])
        assert done.value.code == 2
        assert "--jobs" in capsys.readouterr().err


def test_verify_runs_one_claim() -> None:
    from argus_kernel.proofs.registry import claim_selects, providers_for

    assert providers_for(["F-c.envelope"]) == ["mitigator F-c"]
    assert providers_for(["F-d"]) == ["takeover gate G1–G9", "gate latency F-d"]
    assert claim_selects("F-c", "F-c.envelope") and not claim_selects("F-c.env", "F-c.envelope")
    with pytest.raises(ValueError):
        providers_for(["H1"])
    assert providers_for(["G0"]) == ["composed safety G0"]


def test_G0_verify_prints_the_claim_with_its_assumptions(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["verify", "--claim", "G0", "--assumptions", "--quiet"]) == 0
    out = capsys.readouterr().out
    assert "G0       PROVED" in out and "assumes: Not covered: lateral" in out and "G0.state-only" in out


def test_the_runtime_installs_numpy_only_and_the_tools_are_extras() -> None:
    import tomllib
    from pathlib import Path

    project = tomllib.loads((Path(__file__).parents[1] / "pyproject.toml").read_text(encoding="utf-8"))["project"]
    assert [d.split(">")[0].split("=")[0].strip() for d in project["dependencies"]] == ["numpy"]
    extras = project["optional-dependencies"]
    assert {"verify", "sim", "evidence", "test", "all"} <= set(extras)
    assert any(d.startswith("z3-solver") for d in extras["verify"])


def test_the_runtime_and_the_cli_work_without_the_extras() -> None:
    """With every optional package made unimportable, the kernel steps a frame, `--help` works, and
    `verify` says which extra to install (one line, exit 2)."""
    import subprocess
    import sys

    code = (
        "import sys, importlib.abc\n"
        "class Block(importlib.abc.MetaPathFinder):\n"
        "    def find_spec(self, name, path=None, target=None):\n"
        "        if name.split('.')[0] in ('z3', 'casadi', 'hypothesis', 'matplotlib', 'tqdm', 'markdown',\n"
        "                                  'jsonschema', 'pytest', 'shapely'):\n"
        "            raise ImportError(f'blocked {name}', name=name)\n"
        "sys.meta_path.insert(0, Block())\n"
        "from argus_kernel import ArgusKernel, Frame, EgoState, Trajectory, Scene, NavPoint\n"
        "d = ArgusKernel().step(Frame(0, EgoState(0, 0, 0, 5), Trajectory([(2, 0), (4, 0)], 5), Scene(),\n"
        "                             NavPoint(30, 0, 0)))\n"
        "print(d.controller.name)\n"
        "from argus_kernel.cli import main\n"
        "print('verify', main(['verify', '--quiet']))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["ADS", "verify", "2"]
    assert "pip install 'argus-kernel[verify]'" in out.stderr and len(out.stderr.strip().splitlines()) == 1


def test_every_argument_has_help_text() -> None:
    """Issue 14: help text for every argument of every subcommand."""
    import argparse

    from argus_kernel.cli import build_parser

    missing: list[str] = []

    def walk(parser: argparse.ArgumentParser, path: str) -> None:
        for action in parser._actions:
            if isinstance(action, argparse._SubParsersAction):
                for name, sub in action.choices.items():
                    walk(sub, f"{path} {name}")
            elif not action.help and not isinstance(action, argparse._HelpAction):
                missing.append(f"{path}: {action.option_strings or action.dest}")

    walk(build_parser(), "argus-kernel")
    assert not missing, missing
