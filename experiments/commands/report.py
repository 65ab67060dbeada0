"""``pursuit-bn report DIR``: the report of every run folder in DIR rebuilt
(``experiments.report.build``), holding DIR while it writes."""

from __future__ import annotations

from pathlib import Path

from experiments.commands.study import TIMING_FILE as STUDY_TIMING_FILE
from experiments.report.build import build_report
from experiments.report.figures import FIGURES
from experiments.store.workspace import output_folder
from experiments.util.errors import ArgumentError

__all__ = ["report_command"]


def report_command(folder: Path, *, figures: bool = True) -> list[Path]:
    """``build_report`` of every run folder in ``folder``, holding it while it writes."""
    if not folder.exists():
        raise ValueError(f"no complete run folders in {folder} (it does not exist)")
    if not folder.is_dir():
        raise ArgumentError("folder", folder, f"{folder} is a file, not a folder of run "
                            "folders", show_value=False)
    if (folder / STUDY_TIMING_FILE).exists():  # its runs have many configs: a study's report
        raise ValueError(f"{folder} is a study's folder (it holds {STUDY_TIMING_FILE}): "
                         f"`pursuit-bn study STUDY.toml --out {folder}` writes its report "
                         "again (a rerun of a complete study runs nothing)")
    with output_folder(folder, "folder", subfolders=[FIGURES]):
        return build_report(folder, figures=figures)
