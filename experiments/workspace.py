"""An output folder shared by a command's runs and reports: removing what an interrupted
command left behind (temporaries are never trusted: a file or run folder exists only after
its rename)."""

from __future__ import annotations

import shutil
from pathlib import Path

from experiments.atomic import TEMP_SUFFIX

__all__ = ["clean_stray_temp"]


def clean_stray_temp(out: Path) -> list[Path]:
    """Remove the ``.*.tmp`` folders/files an interrupted command left in ``out``. Call it
    only when no other command writes into ``out``."""
    removed = []
    if out.is_dir():
        for path in sorted(out.glob(f".*{TEMP_SUFFIX}")):
            if path.is_dir():
                shutil.rmtree(path, ignore_errors=True)
            else:
                path.unlink(missing_ok=True)
            removed.append(path)
    return removed
