"""Building a validated ``Config``: from the packages' defaults, a command's defaults, a base
config, TOML files, ``--set KEY=VALUE`` overrides and a command's explicit options, later
sources winning (docs/design.md §5b); a misspelt key is refused with the closest known one."""

from __future__ import annotations

import difflib
import tomllib
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from experiments.config.settings import SECTIONS, Config, known_keys, plain, toml_value
from experiments.util.errors import ArgumentError

__all__ = ["ConfigPaths", "build_config", "config_paths", "load_config", "parse_assignment",
           "read_toml"]


def _unknown_key(key: str, source: str = "") -> ValueError:
    close = difflib.get_close_matches(key, known_keys(), n=1, cutoff=0.6)
    if not close:  # "vr" -> "sim.vr": match on the part after the section too
        short = {k.partition(".")[2]: k for k in known_keys()}
        close = [short[m] for m in difflib.get_close_matches(key.rpartition(".")[2], short,
                                                            n=1, cutoff=0.8)]
    hint = f"did you mean {close[0]}?" if close else "`pursuit-bn config` lists every key"
    return ValueError(f"{source}unknown key {key!r}; {hint}")


def parse_assignment(text: str) -> tuple[str, Any]:
    """Split ``section.key=TOML_VALUE`` into (key, value); exactly one TOML value. A
    ValueError says what is wrong.

    >>> parse_assignment('sim.vr=100'), parse_assignment('experiment.task="b"')
    (('sim.vr', 100), ('experiment.task', 'b'))
    """
    key, sep, raw = text.partition("=")
    key = key.strip()
    if not sep:
        raise ValueError(f"{text!r}: expected KEY=VALUE, e.g. sim.vr=100")
    if key not in known_keys():
        raise _unknown_key(key)
    try:
        document = tomllib.loads(f"v = {raw.strip()}")
    except tomllib.TOMLDecodeError:
        raise ValueError(
            f"{key} = {raw.strip()!r} is not a TOML value (numbers as 100, booleans as "
            'true, strings in quotes as "b", lists as [150, 250])'
        ) from None
    if list(document) != ["v"]:  # e.g. "100\n[sim]\nradius = 1": never drop the rest
        raise ValueError(f"{key} = {raw.strip()!r} holds more than one TOML value; give "
                         "exactly one")
    return key, document["v"]


def _merge(raw: dict[str, dict[str, Any]], data: Mapping[str, Any], source: str) -> None:
    for section, table in data.items():
        if not isinstance(table, Mapping) and section not in SECTIONS:
            raise _unknown_key(section, f"{source}: {section} = {table!r} is a key outside any "
                                        "table [section]: ")
        if section not in SECTIONS:
            raise ValueError(f"{source}: unknown section [{section}]; sections are "
                             f"{', '.join(SECTIONS)}")
        if not isinstance(table, Mapping):
            raise ValueError(f"{source}: {section} must be a table [{section}]")
        for key, value in table.items():
            if f"{section}.{key}" not in known_keys():
                raise _unknown_key(f"{section}.{key}", f"{source}: ")
            if value is not None:  # None = unset: the key keeps its default
                raw[section][key] = value


def _nest(values: Mapping[str, Any]) -> dict[str, dict[str, Any]]:
    nested: dict[str, dict[str, Any]] = {}
    for key, value in values.items():
        if key not in known_keys():
            raise _unknown_key(key)
        section, _, name = key.partition(".")
        nested.setdefault(section, {})[name] = plain(value)
    return nested


def read_toml(path: Path) -> dict[str, Any]:
    """A TOML file's tables; ValueError naming the file when it cannot be read or parsed."""
    try:
        # utf-8-sig: a byte-order mark, which some editors write, is no TOML statement.
        return tomllib.loads(Path(path).read_bytes().decode("utf-8-sig"))
    except OSError as exc:
        raise ValueError(f"cannot read config file {path}: {exc.strerror}") from None
    except UnicodeDecodeError as exc:
        raise ValueError(f"config file {path} is not UTF-8 text ({exc.reason} at byte "
                         f"{exc.start})") from None
    except tomllib.TOMLDecodeError as exc:
        raise ValueError(f"config file {path} is not valid TOML: {exc}") from None


#: One config file, several (merged in order, later ones winning), or none.
ConfigPaths = Path | Sequence[Path] | None


def config_paths(path: ConfigPaths) -> list[Path]:
    """``load_config``'s ``path`` as a list of files, in order."""
    if path is None:
        return []
    if isinstance(path, str | Path):
        return [Path(path)]
    return [Path(p) for p in path]


def load_config(
    path: ConfigPaths = None,
    overrides: Sequence[str] = (),
    *,
    base: Mapping[str, Mapping[str, Any]] | None = None,
    defaults: Mapping[str, Any] | None = None,
    options: Mapping[str, tuple[str, Any]] | None = None,
) -> Config:
    """Build a validated Config. Later sources win: the packages' defaults, a command's
    ``defaults`` (dotted key -> value), ``base`` (e.g. a run.json's config), the TOML file at
    ``path`` (or each of several, in order), then each ``KEY=VALUE`` override, then the
    command's explicit ``options`` (dotted key -> (option text, value), e.g.
    ``{"experiment.trials": ("--trials 100", 100)}``). Two overrides, or an option and an
    override, that set one key to different values are refused: neither silently loses."""
    raw: dict[str, dict[str, Any]] = {name: {} for name in SECTIONS}
    _merge(raw, _nest(defaults or {}), "defaults")
    if base is not None:
        _merge(raw, base, "base config")
    for file in config_paths(path):
        _merge(raw, read_toml(file), str(file))
    assigned: dict[str, Any] = {}
    for text in overrides:
        key, value = parse_assignment(text)
        if key in assigned and plain(assigned[key]) != plain(value):
            raise ArgumentError("overrides", value, f"{key}={toml_value(assigned[key])} and "
                                f"{key}={toml_value(value)} disagree; give one of them",
                                show_value=False)
        assigned[key] = value
        _merge(raw, _nest({key: value}), "override")
    for key, (option, value) in (options or {}).items():
        if key in assigned and assigned[key] != plain(value):
            raise ArgumentError("overrides", value, f"{key}={toml_value(assigned[key])} and "
                                f"{option} disagree; give one of them", show_value=False)
        _merge(raw, _nest({key: value}), option)
    return build_config(raw)


def build_config(raw: Mapping[str, Mapping[str, Any]]) -> Config:
    """Construct the dataclasses from plain sections (every value is validated there; a
    numpy number or array is taken as the Python number or list it holds)."""
    return Config(**{name: SECTIONS[name](**{k: _python(v) for k, v in raw.get(name, {}).items()})
                     for name in SECTIONS})


def _python(value: Any) -> Any:
    """``value`` with numpy scalars and arrays as Python numbers and lists (np.float32(0.5)
    is 0.5), so that run.json and the config hash see plain values."""
    if isinstance(value, np.generic | np.ndarray):
        return value.tolist()
    if isinstance(value, list | tuple):
        return type(value)(_python(v) for v in value)
    return value
