"""Atomic file output: every file and run folder is written under a temporary name beside its
place and renamed into place only when complete, so a crash or kill never leaves a file that
a later command would trust. Temporaries are named ``.pursuit-bn-<name>.<random>.tmp``, so
that a cleanup can tell them from anything else in the folder (``is_temporary``) and never
removes a file this program did not make."""

from __future__ import annotations

import errno
import os
import re
import secrets
import shutil
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from experiments.util import interrupts

__all__ = ["TEMP_PREFIX", "TEMP_SUFFIX", "atomic_folder", "atomic_path", "is_temporary",
           "named", "remove_folder", "temp_name", "write_atomic"]

TEMP_PREFIX = ".pursuit-bn-"
TEMP_SUFFIX = ".tmp"
#: errno values of a full disk or quota.
_FULL = {errno.ENOSPC, getattr(errno, "EDQUOT", errno.ENOSPC)}
# tempfile's random part: 8 characters of [a-z0-9_].
_TEMPORARY = re.compile(rf"^{re.escape(TEMP_PREFIX)}.+\.[a-z0-9_]{{8}}{re.escape(TEMP_SUFFIX)}$")


def temp_name(name: str) -> tuple[str, str]:
    """The (prefix, suffix) of a temporary for ``name``, as given to ``tempfile``."""
    return f"{TEMP_PREFIX}{name}.", TEMP_SUFFIX


def is_temporary(path: Path) -> bool:
    """Whether ``path`` is named like a temporary of this program.

    >>> is_temporary(Path(".pursuit-bn-report.md.k3j_9x0a.tmp"))
    True
    >>> is_temporary(Path(".cache.tmp")), is_temporary(Path(".pursuit-bn-x.tmp"))
    (False, False)
    """
    return _TEMPORARY.match(path.name) is not None


@contextmanager
def atomic_path(path: Path) -> Iterator[Path]:
    """A temporary file beside ``path`` to write; renamed onto ``path`` (readable by all, as a
    plain file would be) only when the block ends without an error, removed otherwise.

    >>> import tempfile, pathlib
    >>> folder = pathlib.Path(tempfile.mkdtemp())
    >>> with atomic_path(folder / "a.txt") as tmp:
    ...     _ = tmp.write_text("done")
    >>> sorted(p.name for p in folder.iterdir()), (folder / "a.txt").read_text()
    (['a.txt'], 'done')
    """
    path.parent.mkdir(parents=True, exist_ok=True)
    prefix, suffix = temp_name(path.name)
    fd, name = tempfile.mkstemp(dir=path.parent, prefix=prefix, suffix=suffix)
    os.close(fd)
    tmp = Path(name)
    try:
        yield tmp
        tmp.chmod(0o644)  # mkstemp makes it private to the user
        interrupts.check()  # an interrupt swallowed on the way never lets a file appear
        os.replace(tmp, path)
    except OSError as exc:
        tmp.unlink(missing_ok=True)
        raise named(exc, path) from None
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def named(exc: OSError, path: Path) -> OSError:
    """``exc`` with the file it was about (a full disk fails a write, which names none, or
    the temporary, which the user never sees) and what to do when the disk is full."""
    if exc.filename is not None and not any(is_temporary(Path(part))
                                            for part in Path(exc.filename).parts):
        return exc
    hint = "; free some space, or give another output folder" if exc.errno in _FULL else ""
    return type(exc)(exc.errno, f"{exc.strerror or exc} while writing{hint}", str(path))


def write_atomic(path: Path, text: str) -> None:
    """Write a text file via a temporary file in the same folder and a rename."""
    with atomic_path(path) as tmp:
        tmp.write_text(text)


@contextmanager
def atomic_folder(path: Path) -> Iterator[Path]:
    """A temporary folder beside ``path`` to fill; renamed onto ``path`` when the block ends
    without an error, removed otherwise. When ``path`` already exists (another worker
    finished the same folder first) the new copy is dropped and ``path`` kept."""
    path.parent.mkdir(parents=True, exist_ok=True)
    prefix, suffix = temp_name(path.name)
    tmp = Path(tempfile.mkdtemp(dir=path.parent, prefix=prefix, suffix=suffix))
    try:
        tmp.chmod(0o755)
        yield tmp
        interrupts.check()
        try:
            os.rename(tmp, path)
        except OSError:
            if not path.is_dir() or path.is_symlink():  # never trust a link as our folder
                raise
            shutil.rmtree(tmp)
    except OSError as exc:
        shutil.rmtree(tmp, ignore_errors=True)
        raise named(exc, path) from None
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise


def remove_folder(folder: Path) -> None:
    """Remove a folder of ours: first renamed to a temporary name (so that no command reads
    it again, even if the removal is interrupted: a later cleanup finishes it), then
    deleted."""
    prefix, suffix = temp_name(folder.name)
    doomed = folder.with_name(f"{prefix}{secrets.token_hex(4)}{suffix}")
    os.rename(folder, doomed)
    shutil.rmtree(doomed, ignore_errors=True)
