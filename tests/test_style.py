"""Style gates of the project: ruff-clean tree, mypy --strict on the runtime package, a docstring on every public
definition of the shipped code."""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_ruff_clean() -> None:
    out = subprocess.run([sys.executable, "-m", "ruff", "check", "."], cwd=ROOT, capture_output=True, text=True)
    assert out.returncode == 0, out.stdout + out.stderr


def test_mypy_strict_runtime_package() -> None:
    out = subprocess.run([sys.executable, "-m", "mypy", "--strict", "argus_kernel"], cwd=ROOT,
                         capture_output=True, text=True)
    assert out.returncode == 0, out.stdout + out.stderr


SHIPPED = ("argus_kernel", "proofs", "properties", "benchmarks")  # the package's folders (tests/ is not shipped)


def undocumented(path: Path, root: Path = ROOT) -> list[str]:
    """The public module-level functions and classes of ``path``, and the public methods of its public classes,
    that have no docstring."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    out = []
    for node in tree.body:
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)) and not node.name.startswith("_"):
            if ast.get_docstring(node) is None:
                out.append(f"{path.relative_to(root)}:{node.lineno} {node.name}")
            if isinstance(node, ast.ClassDef):
                out += [f"{path.relative_to(root)}:{m.lineno} {node.name}.{m.name}" for m in node.body
                        if isinstance(m, (ast.FunctionDef, ast.AsyncFunctionDef)) and not m.name.startswith("_")
                        and ast.get_docstring(m) is None]
    return out


def test_every_public_definition_of_the_shipped_code_has_a_docstring() -> None:
    """Issue 19 (5): the runtime, the simulator, the proofs, the property suites and the benchmarks document
    every public function, class and method."""
    files = sorted(p for folder in SHIPPED for p in (ROOT / folder).rglob("*.py"))
    assert len(files) > 60
    missing = [entry for f in files for entry in undocumented(f)]
    assert not missing, f"{len(missing)} public definitions without a docstring: {missing[:20]}"


def test_the_docstring_gate_sees_a_missing_docstring(tmp_path: Path) -> None:
    """The gate above must be able to fail: a module with an undocumented public function and method."""
    probe = tmp_path / "probe.py"
    probe.write_text("def f():\n    return 1\n\n\nclass C:\n    \"\"\"Doc.\"\"\"\n\n    def m(self):\n"
                     "        return 2\n\n    def _private(self):\n        return 3\n", encoding="utf-8")
    assert undocumented(probe, tmp_path) == ["probe.py:1 f", "probe.py:8 C.m"]
