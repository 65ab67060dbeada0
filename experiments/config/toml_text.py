"""A config written for people: as a TOML file with every key's meaning and allowed range
(``pursuit-bn config --toml``, best.toml), and as the list ``pursuit-bn config`` prints."""

from __future__ import annotations

import dataclasses

from experiments.config.settings import SECTIONS, Config, to_dict, toml_value

__all__ = ["describe_keys", "to_toml"]


def to_toml(config: Config | None = None, *, comments: bool = True) -> str:
    """The config as a TOML document (defaults when ``config`` is None), one key per line,
    each with its meaning and allowed range as a comment. An unset key (None; TOML has no
    null) and ``improve_at`` at its derived trials // 2 are written as comments."""
    values = to_dict(config or Config())
    lines = ["# pursuit-bn configuration; `pursuit-bn config` explains every key."]
    for name, cls in SECTIONS.items():
        lines.append(f"\n[{name}]")
        for f in dataclasses.fields(cls):
            if comments:
                lines.append(f"# {f.metadata['doc']} (allowed: {f.metadata['allowed']})")
            value = values[name][f.name]
            if value is None:
                lines.append(f"# {f.name} =  (unset)")
            elif ((name, f.name) == ("experiment", "improve_at")
                  and value == values["experiment"]["trials"] // 2):
                # Derived, never a setting: a later --trials moves it along.
                lines.append(f"# {f.name} = {toml_value(value)}  (unset: trials // 2)")
            else:
                lines.append(f"{f.name} = {toml_value(value)}")
    return "\n".join(lines) + "\n"


def describe_keys() -> list[tuple[str, str, str, str]]:
    """(key, default, allowed, meaning) of every config key, for ``pursuit-bn config``."""
    defaults = to_dict(Config())
    rows = []
    for name, cls in SECTIONS.items():
        for f in dataclasses.fields(cls):
            value = defaults[name][f.name]
            if (name, f.name) == ("experiment", "improve_at"):
                shown = "trials // 2"
            else:
                shown = "unset" if value is None else toml_value(value)
            rows.append((f"{name}.{f.name}", shown, f.metadata["allowed"], f.metadata["doc"]))
    return rows
