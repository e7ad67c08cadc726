"""The package's layers, enforced: a sub-package imports only the ones below it, configurations
import no implementation, and a function-local import is only ever one of an optional extra (so
no import cycle hides behind one)."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
AGENTS = ROOT / "agents"
#: bottom to top: each layer may import the ones before it
LAYERS = ("core", "controllers", "ilc", "rl", "analysis", "methods", "bench", "cli")
#: the only modules a function may import locally: optional extras, the modules of the package
#: that need the rl extra to import (agents.rl.sb3, .ppo and .sac: stable-baselines3), and
#: plotting
#: (matplotlib is loaded when a figure is drawn, not when the package is)
LOCAL_OK = ("torch", "stable_baselines3", "ray", "optuna", "tensorboard", "matplotlib", "rl_zoo3")
LOCAL_OK_MODULES = ("agents.rl.ppo", "agents.rl.sac", "agents.rl.sb3", "agents.rl.td3")


def _modules() -> list[Path]:
    return sorted(p for p in AGENTS.rglob("*.py") if "__pycache__" not in p.parts)


def _layer(path: Path) -> str | None:
    rel = path.relative_to(AGENTS).parts
    return rel[0] if len(rel) > 1 else None  # None: agents/__init__.py, the public surface


def _imports(tree: ast.AST) -> list[tuple[str, bool]]:
    """(imported module, inside a function) for every import of ``tree``."""
    out: list[tuple[str, bool]] = []

    def visit(node: ast.AST, local: bool) -> None:
        for child in ast.iter_child_nodes(node):
            inner = local or isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef))
            if isinstance(child, ast.Import):
                out.extend((a.name, local) for a in child.names)
            elif isinstance(child, ast.ImportFrom) and child.module and not child.level:
                mods = [child.module]
                if child.module == "agents":  # from agents import methods
                    mods = [f"agents.{a.name}" for a in child.names]
                out.extend((m, local) for m in mods)
            visit(child, inner)

    visit(tree, False)
    return out


def _is_type_checking(tree: ast.Module) -> set[int]:
    return {
        id(n)
        for n in ast.walk(tree)
        if isinstance(n, ast.If) and getattr(n.test, "id", None) == "TYPE_CHECKING"
    }


def test_every_module_is_in_a_layer() -> None:
    for path in _modules():
        layer = _layer(path)
        assert layer is None or layer in LAYERS, f"{path.relative_to(ROOT)} is in no layer"


@pytest.mark.parametrize("path", _modules(), ids=lambda p: str(p.relative_to(AGENTS)))
def test_a_layer_imports_only_the_layers_below_it(path: Path) -> None:
    layer = _layer(path)
    if layer is None:
        return
    rank = LAYERS.index(layer)
    for mod, _ in _imports(ast.parse(path.read_text())):
        if not mod.startswith("agents"):
            continue
        parts = mod.split(".")
        if len(parts) == 1:
            pytest.fail(f"{path.relative_to(ROOT)} imports the package top ({mod})")
        target = parts[1]
        assert target in LAYERS, f"{path.relative_to(ROOT)} imports {mod}, in no layer"
        assert LAYERS.index(target) <= rank, (
            f"{path.relative_to(ROOT)} ({layer}) imports {mod} ({target}), a layer above it"
        )


def test_function_local_imports_are_optional_extras_only() -> None:
    found = []
    for path in _modules():
        for mod, local in _imports(ast.parse(path.read_text())):
            if local and mod.split(".")[0] not in LOCAL_OK and mod not in LOCAL_OK_MODULES:
                found.append(f"{path.relative_to(ROOT)}: {mod}")
    assert not found, "function-local imports of non-optional modules:\n" + "\n".join(found)


def test_configurations_import_no_implementation() -> None:
    for path in AGENTS.rglob("configs.py"):
        for mod, _ in _imports(ast.parse(path.read_text())):
            if mod.startswith("agents"):
                assert mod.endswith(".configs") or mod == "agents.core.settings", (
                    f"{path.relative_to(ROOT)} imports {mod}"
                )


def test_the_env_package_never_imports_the_agents() -> None:
    for path in (ROOT / "pneumatic_gym").rglob("*.py"):
        for mod, _ in _imports(ast.parse(path.read_text())):
            assert not mod.startswith(("agents", "benchmarks")), f"{path} imports {mod}"


def test_public_names_have_no_leading_underscore_across_modules() -> None:
    """No module imports another module's private name."""
    for path in [*_modules(), *(ROOT / "benchmarks").glob("*.py")]:
        tree = ast.parse(path.read_text())
        for node in ast.walk(tree):
            if isinstance(node, ast.ImportFrom) and (node.module or "").startswith("agents"):
                private = [a.name for a in node.names if a.name.startswith("_")]
                assert not private, f"{path.relative_to(ROOT)} imports {private} of {node.module}"
