"""A run folder's proof of completeness: ``manifest.json``, written last, holds the size and
sha256 of every file but ``timing.json``. A folder whose manifest is missing, unreadable, or
disagrees with a file it lists (missing, truncated, altered) is not complete; the problem is
said in words, naming the file."""

from __future__ import annotations

import hashlib
import json
from collections.abc import Collection
from pathlib import Path
from typing import Any

__all__ = ["MANIFEST_FILE", "UNLISTED", "manifest_problem", "write_manifest"]

MANIFEST_FILE = "manifest.json"
#: Files a manifest never lists: timings differ from run to run.
UNLISTED = frozenset({"timing.json"})


def _digest(path: Path) -> tuple[int, str]:
    sha = hashlib.sha256()
    size = 0
    with open(path, "rb") as handle:
        while chunk := handle.read(1 << 20):
            sha.update(chunk)
            size += len(chunk)
    return size, sha.hexdigest()


def write_manifest(folder: Path, unlisted: Collection[str] = UNLISTED) -> Path:
    """Write ``folder/manifest.json`` listing every other file of ``folder`` (sorted by name)
    but ``unlisted``; call it after the last file is written.

    >>> import tempfile, pathlib
    >>> folder = pathlib.Path(tempfile.mkdtemp())
    >>> _ = (folder / "a.csv").write_text("x\\n1\\n")
    >>> _ = write_manifest(folder)
    >>> manifest_problem(folder) is None
    True
    >>> _ = (folder / "a.csv").write_text("x\\n")
    >>> manifest_problem(folder)
    'a.csv has 2 bytes, the manifest says 4'
    """
    files: dict[str, Any] = {}
    for path in sorted(folder.iterdir()):
        if path.is_file() and path.name not in unlisted and path.name != MANIFEST_FILE:
            size, sha = _digest(path)
            files[path.name] = {"size": size, "sha256": sha}
    target = folder / MANIFEST_FILE
    target.write_text(json.dumps({"files": files}, indent=2) + "\n")
    return target


def _listed(folder: Path) -> dict[str, Any] | str:
    """The manifest's files, or what is wrong with the manifest."""
    path = folder / MANIFEST_FILE
    if not path.is_file():
        return (f"it has no {MANIFEST_FILE}, written last: never finished, or written by an "
                "older pursuit-bn")
    try:
        files = json.loads(path.read_text())["files"]
        if not isinstance(files, dict) or not all(
                isinstance(v, dict) and isinstance(v.get("size"), int)
                and isinstance(v.get("sha256"), str) for v in files.values()):
            raise ValueError("no size and sha256 per file")
        if any(Path(name).name != name or name.startswith(".") for name in files):
            raise ValueError("it names a file outside the folder")
    except (OSError, UnicodeDecodeError, ValueError, KeyError, TypeError) as exc:
        return f"its {MANIFEST_FILE} cannot be read ({exc})"
    return files


def manifest_problem(folder: Path) -> str | None:
    """What makes ``folder`` incomplete or altered, in words; None when every file its
    manifest lists is there with the listed size and sha256."""
    files = _listed(folder)
    if isinstance(files, str):
        return files
    for name, expected in files.items():
        path = folder / name
        if not path.is_file():
            return f"{name} is missing"
        size = path.stat().st_size
        if size != expected["size"]:
            return f"{name} has {size} bytes, the manifest says {expected['size']}"
        if _digest(path)[1] != expected["sha256"]:
            return f"{name} differs from the manifest's sha256 (altered)"
    return None
