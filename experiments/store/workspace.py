"""An output folder shared by a command's runs and reports: checked before anything is
computed, held by one command at a time (an exclusive lock for the command's life), and rid
of the temporaries an interrupted command of this program left (temporaries are never
trusted: a file or run folder exists only after its rename)."""

from __future__ import annotations

import os
import re
import shlex
import shutil
import sys
import tempfile
import time
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path

from experiments.util.atomic import is_temporary, temp_name
from experiments.util.errors import ArgumentError
from experiments.util.folder_lock import FolderLock

__all__ = ["FolderInUse", "check_writable", "clean_stray_temp",
           "command_line", "output_folder"]



class FolderInUse(ArgumentError):
    """Another command holds the output folder."""


#: A video the renderer was writing (``renderers.video``: ``.<name>.<random>.part``), named
#: as this program names videos (``<run folder>-t<trial>.mp4``, and evaluate's
#: ``<run folder>-<policy>-e<seed>-n<episodes>-ep<episode>.mp4``).
_PARTIAL_VIDEO = re.compile(
    r"^\.[abc]-\S+-s\d+-[0-9a-f]{10}-(t\d{4}|(greedy|roulette)-e\d+-n\d+-ep\d{4})"
    r"\.(mp4|gif)\.[a-z0-9_]{8}\.part$")


def clean_stray_temp(folder: Path) -> list[Path]:
    """Remove the temporaries (``.pursuit-bn-*.tmp``, and partial videos of our runs) an
    interrupted command of this program left in ``folder``, and nothing else. Call it only
    while holding the folder's lock."""
    removed = []
    if folder.is_dir():
        for path in sorted(p for p in folder.iterdir()
                           if is_temporary(p) or _PARTIAL_VIDEO.match(p.name)):
            if path.is_dir() and not path.is_symlink():
                shutil.rmtree(path, ignore_errors=True)
            else:
                path.unlink(missing_ok=True)
            removed.append(path)
    return removed


def check_writable(folder: Path, name: str = "out", subfolders: Sequence[str] = (),
                   *, create: bool = True) -> None:
    """Make ``folder`` (and its parents) and check that a file can be written there and that
    none of ``subfolders`` is a file; ``ArgumentError`` (a ValueError) in one line naming the
    argument ``name`` and the place otherwise. Without ``create`` nothing is made: only no
    file may stand where a folder goes."""
    def bad(problem: str) -> ArgumentError:  # "out FOLDER is ...", "--out FOLDER is ..."
        return ArgumentError(name, folder, f"{folder}{problem}", show_value=False)

    for parent in (folder, *folder.parents):
        if parent.is_symlink() and not parent.exists():
            what = "is" if parent == folder else f"is under {parent}, which is"
            raise bad(f" {what} a symbolic link to {os.readlink(parent)}, which does not "
                      "exist: create that folder, or give another folder")
        if parent.exists() and not parent.is_dir():
            what = "is" if parent == folder else f"is under {parent}, which is"
            raise bad(f" {what} a file, not a folder")
    if not create:
        return
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise bad(f": cannot create it ({exc.strerror})") from None
    try:
        prefix, suffix = temp_name("write-check")
        fd, temp = tempfile.mkstemp(dir=folder, prefix=prefix, suffix=suffix)
        os.close(fd)
        os.unlink(temp)
    except OSError as exc:
        raise bad(f": cannot write there ({exc.strerror})") from None
    for sub in subfolders:
        if (folder / sub).exists() and not (folder / sub).is_dir():
            raise bad(f": {folder / sub} is a file, not a folder")


def command_line() -> str:
    """This process's command as a user would type it."""
    argv = list(sys.argv)
    if argv and Path(argv[0]).name in ("cli.py", "pursuit-bn", "__main__.py"):
        argv[0] = "pursuit-bn"
    return shlex.join(argv)


@contextmanager
def output_folder(folder: Path, name: str = "out",
                  subfolders: Sequence[str] = ()) -> Iterator[Path]:
    """Hold ``folder`` for the block: checked writable (and its ``subfolders`` folders, when
    there), locked against every other command of this program (``FolderInUse``, saying in
    one line who holds it), and cleaned of this program's stray temporaries (in it and in
    its ``subfolders``)."""
    check_writable(folder, name, subfolders)
    lock = FolderLock(folder)
    since = time.strftime("%Y-%m-%d %H:%M:%S", time.localtime())
    if not lock.acquire(f"pid {os.getpid()} ({command_line()}), since {since}"):
        raise FolderInUse(name, folder, f"{folder} is in use by {lock.holder()}; wait for it "
                          "to end or give another folder", show_value=False)
    try:
        for place in (folder, *(folder / sub for sub in subfolders)):
            clean_stray_temp(place)
        yield folder
    finally:
        lock.release()
