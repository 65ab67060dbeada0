"""One command per output folder: an exclusive, non-blocking lock on ``.pursuit-bn.lock`` in
the folder (``flock``; the kernel drops it when the holder dies, even by SIGKILL). The lock
file holds one line naming its holder (pid, command, since when), for the refusal to show,
and is removed when the lock is released; one a killed holder left is simply taken over."""

from __future__ import annotations

import os
import sys
from contextlib import suppress
from pathlib import Path

__all__ = ["LOCK_FILE", "FolderLock"]

LOCK_FILE = ".pursuit-bn.lock"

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

    def acquire(self, holder: str) -> bool:
        """Take the lock and write ``holder`` into the lock file; False when it is held."""
        while True:
            fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o644)
            if not _try_lock(fd):
                os.close(fd)
                return False
            try:
                mine = os.stat(self.path)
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
