"""What a result was made by: the package version, a fingerprint of the code that produces
a run's numbers, and the versions of the libraries it depends on (stored in run.json; run
folders are keyed by the version and the fingerprint, so results of older code are never
reused)."""

from __future__ import annotations

import hashlib
import platform
from functools import cache
from importlib import metadata
from pathlib import Path

__all__ = ["RESULT_CODE", "RESULT_LIBRARIES", "code_fingerprint", "package_version",
           "result_version", "versions"]

#: The code a run's numbers depend on (the rest only formats, stores or reports them).
RESULT_CODE = ("sim", "learning", "bayes", "experiments/run/runner.py",
               "experiments/run/records.py", "experiments/config")


@cache
def package_version() -> str:
    """The installed pursuit-bn version ("0+unknown" when run from a bare checkout)."""
    try:
        return metadata.version("pursuit-bn")
    except metadata.PackageNotFoundError:
        return "0+unknown"


@cache
def code_fingerprint() -> str:
    """A short hash of the source that produces a run's numbers, so a rerun after a change
    of that code never reuses the older results (the version number alone would)."""
    root = Path(__file__).resolve().parents[2]
    digest = hashlib.sha256()
    for entry in RESULT_CODE:
        path = root / entry
        files = sorted(path.rglob("*.py")) if path.is_dir() else [path]
        for file in files:
            digest.update(file.relative_to(root).as_posix().encode())
            digest.update(file.read_bytes())
    return digest.hexdigest()[:12]


# Fixed when this module is imported: a process keys all its runs by the code it loaded,
# even if the files change while it runs.
code_fingerprint()


@cache
def result_version() -> str:
    """The package version and the code fingerprint: what run folders are keyed by."""
    return f"{package_version()}+{code_fingerprint()}"


#: The libraries that compute a number in a run or a report: the world and the learners
#: (pymunk, numpy), the network (networkx), the statistics (scipy), tune (optuna) and the
#: tables bayes reads (pandas, an extra).
RESULT_LIBRARIES = ("pymunk", "numpy", "networkx", "scipy", "optuna", "pandas")


@cache
def versions() -> dict[str, str]:
    """Versions of what a result depends on (stored in run.json); a library that is not
    installed is "not installed"."""
    found = {"pursuit-bn": package_version(), "code": code_fingerprint(),
             "python": platform.python_version()}
    for name in RESULT_LIBRARIES:
        try:
            found[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            found[name] = "not installed"
    return found
