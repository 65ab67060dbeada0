"""One command per output folder: an exclusive, non-blocking lock on ``.pursuit-bn.lock`` in
the folder (``flock``; the kernel drops it when the holder dies, even by SIGKILL). The lock
file holds one line naming its holder (pid, command, since when), for the refusal to show,
and is removed when the lock is released; one a killed holder left is simply taken over."""

from __future__ import annotations

import os
import stat
import sys
from contextlib import suppress
from pathlib import Path

__all__ = ["LOCK_FILE", "FolderLock"]

LOCK_FILE = ".pursuit-bn.lock"
#: Never follow a link at the lock's path, never block on a FIFO there (0 where unknown).
_NOFOLLOW = getattr(os, "O_NOFOLLOW", 0)
_NONBLOCK = getattr(os, "O_NONBLOCK", 0)

if sys.platform == "win32":  # pragma: no cover - not tested here
    import msvcrt

    def _try_lock(fd: int) -> bool:
        try:
            msvcrt.locking(fd, msvcrt.LK_NBLCK, 1)
        except OSError:
            return False
        return True
else:
    import fcntl

    def _try_lock(fd: int) -> bool:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            return False
        return True


class FolderLock:
    """The lock of one folder: ``acquire(holder)`` (False when another process holds it),
    ``holder()`` (the holder's line), ``release()``."""

    def __init__(self, folder: Path) -> None:
        self.path = folder / LOCK_FILE
        self._fd: int | None = None

    def _open(self) -> int:
        """The lock file, opened without following a link; ValueError in one line when the
        path is a link, a folder or anything but a file of its own (never written through)."""
        try:
            fd = os.open(self.path, os.O_RDWR | os.O_CREAT | _NOFOLLOW | _NONBLOCK, 0o644)
        except OSError as exc:
            if os.path.islink(self.path):
                what = "a symbolic link"
            elif os.path.isdir(self.path):
                what = "a folder"
            else:
                raise
            raise ValueError(f"{self.path} is {what}, not this program's lock file: remove "
                             "it (nothing was written through it)") from exc
        info = os.fstat(fd)
        if not stat.S_ISREG(info.st_mode) or info.st_nlink > 1:
            os.close(fd)
            what = "a second name of another file" if stat.S_ISREG(info.st_mode) else \
                "not a regular file"
            raise ValueError(f"{self.path} is {what}, not this program's lock file: remove "
                             "it (nothing was written to it)")
        return fd

    def acquire(self, holder: str) -> bool:
        """Take the lock and write ``holder`` into the lock file; False when it is held."""
        while True:
            fd = self._open()
            if not _try_lock(fd):
                os.close(fd)
                return False
            try:
                mine = os.stat(self.path, follow_symlinks=False)
                locked = os.fstat(fd)
                current = (mine.st_dev, mine.st_ino) == (locked.st_dev, locked.st_ino)
            except FileNotFoundError:
                current = False
            if current:
                break
            os.close(fd)  # the file its holder just removed: lock the one at the path now
        os.ftruncate(fd, 0)
        os.write(fd, holder.encode("utf-8", "replace") + b"\n")
        self._fd = fd
        return True

    def holder(self) -> str:
        """The line the holder wrote ("another command" when it cannot be read yet)."""
        try:
            if self.path.is_symlink():
                return "another command"
            return self.path.read_text(encoding="utf-8", errors="replace").strip() \
                or "another command"
        except OSError:
            return "another command"

    def release(self) -> None:
        """Remove the lock file, then drop the lock (a waiting command then makes a new
        file)."""
        if self._fd is None:
            return
        with suppress(OSError):
            self.path.unlink()
        os.close(self._fd)
        self._fd = None
