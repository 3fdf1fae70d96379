"""The layers of docs/architecture.md, enforced for every module of the package (issue 19).

One allow-list: each module belongs to one layer, and a layer imports only the layers listed for it. Every
import counts, at module level or inside a function (a lazy import is still a dependency), except those under
``if TYPE_CHECKING:``. The runtime layer imports only the standard library and numpy, statically (every
``import`` in its source) and dynamically (a fresh interpreter importing every runtime module loads no other
third-party module). And no two modules import each other, directly or through others.
"""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
#: package folder → dotted prefix (the repository folders proofs/, properties/, benchmarks/ install inside
#: the argus_kernel namespace, pyproject.toml [tool.setuptools])
FOLDERS = {"argus_kernel": "argus_kernel", "proofs": "argus_kernel.proofs",
           "properties": "argus_kernel.properties", "benchmarks": "argus_kernel.benchmarks"}

#: layer → the layers it may import (itself included), bottom to top
ALLOWED: dict[str, set[str]] = {
    "runtime": {"runtime"},
    "testing": {"runtime", "testing"},
    "sim": {"runtime", "sim"},
    "benchmarks": {"runtime", "testing", "benchmarks"},
    "proofs": {"runtime", "benchmarks", "proofs"},
    "properties": {"runtime", "testing", "proofs", "properties"},
    "evidence": {"runtime", "sim", "benchmarks", "proofs", "evidence"},
    "cli": {"runtime", "testing", "sim", "benchmarks", "proofs", "properties", "evidence", "cli"},
}
RUNTIME_THIRD_PARTY = {"numpy"}


def layer_of(module: str) -> str:
    """The layer of a dotted module name of the package."""
    parts = module.split(".")
    if parts[0] != "argus_kernel":
        raise ValueError(module)
    sub = parts[1] if len(parts) > 1 else ""
    if sub in ("proofs", "properties", "benchmarks", "sim", "evidence"):
        return sub
    if sub in ("cli", "__main__"):
        return "cli"
    if sub == "testing":
        return "testing"
    return "runtime"


def modules() -> dict[str, Path]:
    """Every module of the package: dotted name → source file."""
    out: dict[str, Path] = {}
    for folder, prefix in FOLDERS.items():
        for path in sorted((ROOT / folder).rglob("*.py")):
            rel = path.relative_to(ROOT / folder).with_suffix("")
            parts = [p for p in rel.parts if p != "__init__"]
            if folder == "argus_kernel" and parts and parts[0] in ("proofs", "properties", "benchmarks"):
                continue  # not in the source tree, but be safe
            out[".".join([prefix, *parts])] = path
    return out


def _type_checking(node: ast.If) -> bool:
    test = node.test
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
        isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING")


def imports(path: Path, module: str, *, top_level_only: bool = False) -> set[str]:
    """The modules ``path`` imports (absolute dotted names; relative imports resolved)."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    package = module if path.name == "__init__.py" else module.rsplit(".", 1)[0]
    out: set[str] = set()

    def visit(node: ast.AST, top: bool) -> None:
        for child in ast.iter_child_nodes(node):
            if isinstance(child, ast.If) and _type_checking(child):
                for sub in child.orelse:
                    visit(sub, top)
                continue
            inner = top and not isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef))
            if isinstance(child, ast.Import) and (top or not top_level_only):
                out.update(alias.name for alias in child.names)
            elif isinstance(child, ast.ImportFrom) and (top or not top_level_only):
                if child.level:
                    base = package.split(".")
                    base = base[: len(base) - (child.level - 1)]
                    name = ".".join([*base, *([child.module] if child.module else [])])
                else:
                    name = child.module or ""
                out.add(name)
                for alias in child.names:  # `from argus_kernel import gate` imports a module
                    out.add(f"{name}.{alias.name}")
            visit(child, inner)

    visit(tree, True)
    return out


def _package_targets(names: set[str], known: dict[str, Path]) -> set[str]:
    """Package modules among ``names`` (a `from package import name` adds ``package.name`` only when it is
    a module)."""
    return {n for n in names if n in known}


MODULES = modules()


def test_every_module_has_a_layer_and_the_layers_are_the_documented_ones() -> None:
    assert len(MODULES) > 50
    assert {layer_of(m) for m in MODULES} == set(ALLOWED)
    doc = (ROOT / "docs" / "architecture.md").read_text(encoding="utf-8")
    for layer in ALLOWED:
        assert f"`{layer}`" in doc, f"docs/architecture.md does not describe the layer {layer}"


@pytest.mark.parametrize("module", sorted(MODULES))
def test_a_module_imports_only_the_layers_below_it(module: str) -> None:
    layer = layer_of(module)
    wrong = sorted(f"{target} ({layer_of(target)})"
                   for target in _package_targets(imports(MODULES[module], module), MODULES)
                   if layer_of(target) not in ALLOWED[layer])
    assert not wrong, f"{module} ({layer}) imports {wrong}"


def test_the_runtime_source_imports_only_the_standard_library_and_numpy() -> None:
    stdlib = set(sys.stdlib_module_names) | {"__future__"}
    bad: dict[str, list[str]] = {}
    for module, path in MODULES.items():
        if layer_of(module) != "runtime":
            continue
        for name in imports(path, module):
            top = name.split(".")[0]
            if top not in stdlib and top not in RUNTIME_THIRD_PARTY and top != "argus_kernel":
                bad.setdefault(module, []).append(name)
    assert not bad, bad


def test_importing_the_runtime_loads_no_other_third_party_module() -> None:
    runtime = sorted(m for m in MODULES if layer_of(m) == "runtime")
    code = ("import sys\n"
            f"for m in {runtime!r}:\n"
            "    __import__(m)\n"
            "std = set(sys.stdlib_module_names) | {'__future__', '__main__', '_distutils_hack'}\n"
            "top = {name.split('.')[0] for name in sys.modules}\n"
            "print(sorted(t for t in top if t not in std and not t.startswith('_') and t not in "
            "('argus_kernel', 'numpy')))\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]", out.stdout


def find_cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """Every cycle a depth-first search meets in ``graph`` (module → the modules it imports)."""
    state: dict[str, int] = {}
    stack: list[str] = []
    cycles: list[list[str]] = []

    def dfs(node: str) -> None:
        state[node] = 1
        stack.append(node)
        for nxt in sorted(graph.get(node, ())):
            if state.get(nxt) == 1:
                cycles.append([*stack[stack.index(nxt):], nxt])
            elif nxt not in state:
                dfs(nxt)
        stack.pop()
        state[node] = 2

    for node in sorted(graph):
        if node not in state:
            dfs(node)
    return cycles


def test_no_import_cycles() -> None:
    """No cycle, counting lazy imports inside functions too (a replay that imports the kernel inside a
    function still ties the audit module to the kernel that imports it)."""
    graph = {m: _package_targets(imports(p, m), MODULES) - {m} for m, p in MODULES.items()}
    assert not find_cycles(graph)
    assert find_cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == [["a", "b", "c", "a"]]


def test_the_allow_list_catches_a_wrong_import(tmp_path: Path) -> None:
    """The checks can fail: a runtime module that imports the CLI, and one that imports z3 lazily."""
    bad = tmp_path / "gate.py"
    bad.write_text("def f():\n    import z3\n    from argus_kernel.cli import main\n    return z3, main\n",
                   encoding="utf-8")
    found = imports(bad, "argus_kernel.gate")
    assert "z3" in found and "argus_kernel.cli" in found
    assert layer_of("argus_kernel.cli") not in ALLOWED["runtime"]
    guarded = tmp_path / "g.py"
    guarded.write_text("from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    import z3\n", encoding="utf-8")
    assert "z3" not in imports(guarded, "argus_kernel.g")
