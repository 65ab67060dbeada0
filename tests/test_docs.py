"""The docs agree with the tree: every ``docs/design.md §n`` the code or the docs cite is a
section of docs/design.md, and the README's layout table lists exactly the modules of
``experiments/``, each in its own subpackage."""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
CITATION = re.compile(r"docs/design\.md\s*§\s*([0-9]+[a-z]?)")
SOURCES = ("sim", "learning", "bayes", "renderers", "experiments", "tests", "benchmarks", "docs")


def _sections() -> set[str]:
    text = (ROOT / "docs" / "design.md").read_text()
    return set(re.findall(r"^## ([0-9]+[a-z]?)\. ", text, flags=re.MULTILINE))


def _files() -> list[Path]:
    found = [ROOT / "README.md"]
    for folder in SOURCES:
        found += sorted(p for p in (ROOT / folder).rglob("*") if p.suffix in (".py", ".md"))
    return found


def test_every_cited_section_of_the_design_exists() -> None:
    sections = _sections()
    assert {"1", "2", "5b"} <= sections
    cited = {(p.relative_to(ROOT).as_posix(), n) for p in _files()
             for n in CITATION.findall(p.read_text())}
    assert len(cited) > 30  # the code does cite it
    assert sorted(c for c in cited if c[1] not in sections) == []


def _layout_table() -> dict[str, set[str]]:
    """The README's experiments/ table: package folder -> the modules its row names."""
    text = (ROOT / "README.md").read_text()
    layout = text[text.index("## Layout"):]
    table: dict[str, set[str]] = {}
    for row in re.findall(r"^\| (.+?) \| (.+) \|$", layout, flags=re.MULTILINE):
        package = "" if row[0] == "(top level)" else row[0].strip("`").rstrip("/")
        if package in ("package", "---"):
            continue
        table[package] = set(re.findall(r"`([A-Za-z_]+\.py)`", row[1]))
    return table


def test_the_readme_layout_lists_every_module_of_experiments_in_its_package() -> None:
    tree: dict[str, set[str]] = {}
    for path in (ROOT / "experiments").rglob("*.py"):
        if path.name != "__init__.py":
            package = path.parent.relative_to(ROOT / "experiments").as_posix()
            tree.setdefault("" if package == "." else package, set()).add(path.name)
    assert _layout_table() == tree


def test_the_import_paths_the_docs_show_keep_working() -> None:
    """README and docs/ show these paths; the layers moved the modules, the paths stay."""
    import gymnasium

    from experiments.envs import PursuitEnv
    from experiments.envs_parallel import PursuitParallelEnv
    from experiments.power import seeds_needed
    from experiments.run.runner import Runner as Moved
    from experiments.runner import Runner

    assert Runner is Moved and callable(seeds_needed) and PursuitParallelEnv.metadata
    env = gymnasium.make("experiments.envs:pursuit-bn/Pursuit-v0", task="b")
    assert isinstance(env.unwrapped, PursuitEnv)
    env.close()
