"""Every third-party module the packages import is a declared dependency: the modules
imported at import time are core dependencies, those imported inside a function may come
from an extra (``cluster``, ``bn``); the environment modules (``experiments/envs*.py``) are
the ``gym`` extra's and import it at import time, and nothing else imports them or it."""

from __future__ import annotations

import ast
import re
import sys
import tomllib
from importlib import metadata
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("sim", "learning", "bayes", "renderers", "experiments")
#: Modules that are an extra's feature: they may import that extra at import time.
EXTRA_MODULES = {f"experiments/{name}.py": "gym" for name in
                 ("envs/__init__", "envs/gym_env", "envs/parallel", "envs_parallel")}
GYM_MODULES = {"gymnasium", "pettingzoo"}
LOCK = "requirements-lock.txt"
#: How the lock is made (its header says so too): pip's resolver, every extra but
#: ``UNLOCKED_EXTRAS``, hashes.
LOCK_COMMAND = ("pip-compile --extra=bench --extra=bn --extra=cluster --extra=gym --extra=test "
                "--generate-hashes")
#: Extras the lock leaves out: ``sb3`` needs torch, whose default PyPI build is CUDA's (GB);
#: its versions are not behind the published numbers (pyproject.toml says how to install it).
UNLOCKED_EXTRAS = {"sb3"}


def _name(requirement: str) -> str:
    return re.split(r"[<>=!~;\[ ]", requirement, maxsplit=1)[0].lower().replace("_", "-")


def _declared() -> tuple[set[str], set[str]]:
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    extras = {_name(r) for name, reqs in project["optional-dependencies"].items()
              if name != "test" for r in reqs}
    return {_name(r) for r in project["dependencies"]}, extras


def _extra(name: str) -> set[str]:
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    return {_name(r) for r in project["optional-dependencies"][name]}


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
            extra = EXTRA_MODULES.get(path.relative_to(ROOT).as_posix())
            at_import = core | _extra(extra) if extra else core
            for module, allowed in [(m, at_import) for m in eager] + [(m, core | extras)
                                                                       for m in lazy]:
                if module in skip:
                    continue
                dists = {d.lower().replace("_", "-") for d in distributions.get(module, [])}
                if not dists & allowed:
                    problems.append(f"{path.relative_to(ROOT)}: {module} ({dists or '?'})")
    assert problems == []
    assert "pillow" in core  # PIL writes the GIF videos


def test_only_the_environment_modules_import_gymnasium_or_pettingzoo() -> None:
    """The rest of the project works without the ``gym`` extra, which the tests install."""
    gym_only = GYM_MODULES | {"experiments.envs", "experiments.envs.gym_env",
                              "experiments.envs.parallel", "experiments.envs_parallel"}
    found = []
    for package in PACKAGES:
        for path in sorted((ROOT / package).rglob("*.py")):
            name = path.relative_to(ROOT).as_posix()
            for node in ast.walk(ast.parse(path.read_text())):
                modules = ([a.name for a in node.names] if isinstance(node, ast.Import) else
                           [node.module] if isinstance(node, ast.ImportFrom) and node.module
                           else [])
                found += [(name, m) for m in modules if name not in EXTRA_MODULES
                          and (m in gym_only or m.split(".")[0] in GYM_MODULES)]
    assert found == []
    assert {"gymnasium", "pettingzoo", "moviepy"} <= _extra("gym") <= _extra("test")


def test_a_deprecated_api_called_from_the_project_fails_its_test() -> None:
    """pyproject's ``filterwarnings`` makes a deprecation warned at the project's own code
    an error, and leaves one warned at a library's (a dependency's own business) a warning."""
    import warnings

    for category in (DeprecationWarning, PendingDeprecationWarning, FutureWarning):
        with pytest.raises(category):
            warnings.warn_explicit("old API", category, "sim/world.py", 1, module="sim.world")
        with pytest.warns(category):
            warnings.warn_explicit("old API", category, "simplejson/x.py", 1,
                                   module="simplejson.x")


def _locked() -> dict[str, tuple[str, int]]:
    """The lock's pins: name -> (version, number of hashes)."""
    pins: dict[str, tuple[str, int]] = {}
    name = ""
    for line in (ROOT / LOCK).read_text().splitlines():
        if match := re.match(r"^([A-Za-z0-9_.-]+)==(\S+)", line):
            name = _name(match[1])
            pins[name] = (match[2], 0)
        elif "--hash=sha256:" in line:
            pins[name] = (pins[name][0], pins[name][1] + 1)
    return pins


def test_the_lock_pins_every_declared_dependency_within_its_range_with_hashes() -> None:
    """A dependency added to pyproject.toml without regenerating the lock fails here; the
    command that regenerates it is the lock's own header."""
    from packaging.requirements import Requirement

    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    extras = project["optional-dependencies"]
    assert set(extras) >= UNLOCKED_EXTRAS
    wanted = [Requirement(r) for r in project["dependencies"]] + [
        Requirement(r) for name, reqs in extras.items() if name not in UNLOCKED_EXTRAS
        for r in reqs]
    locked_extras = set(re.findall(r"--extra=(\w+)", (ROOT / LOCK).read_text()))
    assert locked_extras == set(extras) - UNLOCKED_EXTRAS, f"regenerate {LOCK}: {LOCK_COMMAND}"
    pins = _locked()
    problems = [f"{r} (locked: {pins.get(_name(r.name), ('none',))[0]})" for r in wanted
                if _name(r.name) not in pins or pins[_name(r.name)][0] not in r.specifier]
    assert problems == [], f"regenerate {LOCK}: {LOCK_COMMAND}"
    assert all(hashes > 0 for _, hashes in pins.values())
    assert LOCK_COMMAND in (ROOT / LOCK).read_text()


def test_pymunk_worlds_are_freed_before_the_interpreter_tears_cffi_down() -> None:
    """cffi 2 prints one 'extern "Python" ... not called' line per shape when pymunk frees a
    world at the interpreter's final teardown; the trial rules' idle worlds are freed at exit
    before it. (This pytest run of one test printed 15 such lines before.)"""
    import subprocess

    test = ("tests/learning/test_learning_td.py::"
            "test_the_cached_weights_are_the_softmax_of_q")
    done = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", test],
                          cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stdout + done.stderr
    assert "extern" not in done.stdout + done.stderr
