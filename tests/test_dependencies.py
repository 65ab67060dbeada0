"""Every third-party module the packages import is a declared dependency: the modules
imported at import time are core dependencies, those imported inside a function may come
from an extra (``cluster``, ``bn``)."""

from __future__ import annotations

import ast
import re
import sys
import tomllib
from importlib import metadata
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("sim", "learning", "bayes", "renderers", "experiments")


def _name(requirement: str) -> str:
    return re.split(r"[<>=!~;\[ ]", requirement, maxsplit=1)[0].lower().replace("_", "-")


def _declared() -> tuple[set[str], set[str]]:
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    extras = {_name(r) for name, reqs in project["optional-dependencies"].items()
              if name != "test" for r in reqs}
    return {_name(r) for r in project["dependencies"]}, extras


def _imports(tree: ast.Module) -> tuple[set[str], set[str]]:
    """Top-level module names imported at import time, and inside functions."""
    eager: set[str] = set()
    lazy: set[str] = set()

    def visit(node: ast.AST, inside: bool) -> None:
        for child in ast.iter_child_nodes(node):
            if isinstance(child, ast.If) and "TYPE_CHECKING" in ast.unparse(child.test):
                continue  # only for the type checker
            names = []
            if isinstance(child, ast.Import):
                names = [a.name for a in child.names]
            elif isinstance(child, ast.ImportFrom) and child.level == 0 and child.module:
                names = [child.module]
            (lazy if inside else eager).update(n.split(".")[0] for n in names)
            visit(child, inside or isinstance(child, ast.FunctionDef | ast.AsyncFunctionDef))

    visit(tree, False)
    return eager, lazy


def test_every_imported_distribution_is_declared() -> None:
    core, extras = _declared()
    distributions = metadata.packages_distributions()
    skip = set(sys.stdlib_module_names) | set(PACKAGES)
    problems = []
    for package in PACKAGES:
        for path in sorted((ROOT / package).rglob("*.py")):
            eager, lazy = _imports(ast.parse(path.read_text()))
            for module, allowed in [(m, core) for m in eager] + [(m, core | extras)
                                                                  for m in lazy]:
                if module in skip:
                    continue
                dists = {d.lower().replace("_", "-") for d in distributions.get(module, [])}
                if not dists & allowed:
                    problems.append(f"{path.relative_to(ROOT)}: {module} ({dists or '?'})")
    assert problems == []
    assert "pillow" in core  # PIL writes the GIF videos
