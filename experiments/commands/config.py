"""``pursuit-bn config``: every key with its default, allowed range and meaning, or the
defaults written as a TOML file to start from; with ``--config``/``--set``, the config they
resolve to, as TOML."""

from __future__ import annotations

import sys
from pathlib import Path

from experiments.config import Config
from experiments.config.toml_text import describe_keys, to_toml
from experiments.store.workspace import check_writable
from experiments.util.atomic import write_atomic
from experiments.util.errors import ArgumentError

__all__ = ["config_command"]


def config_command(toml: Path | None, resolved: Config | None = None) -> None:
    """List the keys, or write the defaults as TOML to ``toml`` (``-`` = stdout); with
    ``resolved`` (from ``--config``/``--set``), print it, or write it to ``toml``."""
    if resolved is not None and toml is None:
        sys.stdout.write(to_toml(resolved))
        return
    if toml is not None:
        text = to_toml(resolved)
        if str(toml) == "-":
            sys.stdout.write(text)
        else:
            if toml.is_dir():
                raise ArgumentError("toml", str(toml), "is a folder; give a file name")
            try:
                check_writable(toml.parent, "toml")
            except ArgumentError as exc:  # the problem is the file's folder's
                raise ArgumentError("toml", str(toml), f"folder {exc.problem}") from None
            write_atomic(toml, text)
            print(f"wrote {toml}")
        return
    rows = describe_keys()
    width = max(len(r[0]) for r in rows)
    for key, default, allowed, meaning in rows:
        print(f"{key:<{width}}  = {default:<22} [{allowed}]\n{'':<{width}}    {meaning}")
