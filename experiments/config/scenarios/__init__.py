"""The scenario library (issue 27; docs/worlds.md): named worlds shipped as config files, one
``<name>.toml`` beside this module, each a plain config file (``--config`` takes it as it is)
whose leading comment block is its description.

A scenario holds world keys only (``[sim]``: arena, obstacles, starts, Vr, energy, the EA's
speed). A config file has no per-task tables, so neither has a scenario: every key applies in
every task, and a key that only one task uses (``sim.flee_speed``: task b, and task c with
``sim.random_speed = "flee"``) is inert in the others; the description says where.

This package imports nothing of the project's, so it can move as one folder.
"""

from __future__ import annotations

import tomllib
from importlib import resources
from pathlib import Path
from typing import Any

__all__ = ["describe_scenario", "load_scenario", "scenario_file", "scenario_names",
           "scenario_text"]

_SUFFIX = ".toml"


def scenario_names() -> list[str]:
    """The shipped scenarios' names, sorted.

    >>> "paper" in scenario_names() and "rooms" in scenario_names()
    True
    """
    return sorted(entry.name.removesuffix(_SUFFIX)
                  for entry in resources.files(__name__).iterdir()
                  if entry.name.endswith(_SUFFIX))


def scenario_file(name: str) -> Path:
    """The scenario's TOML file (a config file: ``--scenario NAME`` puts it before the
    ``--config`` files); ValueError naming the known scenarios when there is none of that name.

    >>> scenario_file("rooms").name
    'rooms.toml'
    """
    known = scenario_names()
    if not isinstance(name, str) or name not in known:
        raise ValueError(f"unknown scenario {name!r}; the scenarios are {', '.join(known)} "
                         "(docs/worlds.md)")
    # The package is installed as plain files (setuptools, no zip), so this is a real path.
    return Path(str(resources.files(__name__) / f"{name}{_SUFFIX}"))


def scenario_text(name: str) -> str:
    """The scenario's TOML file as text; ValueError naming the known scenarios when there
    is none of that name.

    >>> scenario_text("low-energy").splitlines()[-1]
    'e_ca0 = 1000.0'
    """
    return scenario_file(name).read_text(encoding="utf-8")


def load_scenario(name: str) -> dict[str, Any]:
    """The scenario's config tables, exactly as a config file gives them (``{"sim": {...}}``;
    ``{}`` for ``paper``): merge them where a config file would go (``load_config``'s
    ``base``, below the ``--config`` files) or pass them to an environment as its config.

    >>> load_scenario("short-sight")
    {'sim': {'vr': 70.0}}
    >>> load_scenario("paper")
    {}
    """
    return tomllib.loads(scenario_text(name))


def describe_scenario(name: str) -> str:
    """The scenario's description: its file's leading comment block, as one paragraph.

    >>> describe_scenario("short-sight").split(":")[0]
    "The paper's world seen through half the sensor range"
    """
    lines = []
    for line in scenario_text(name).splitlines():
        if not line.startswith("#"):
            break
        lines.append(line.removeprefix("#").strip())
    return " ".join(lines)
