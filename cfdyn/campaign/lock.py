"""The single writer's lock: an OS file lock on ``FILE.h5.lock``, released when the process
dies (even by SIGKILL), so a second writer is refused in one line and a crash leaves no stale
lock behind."""

from __future__ import annotations

import fcntl
import os
from pathlib import Path

from ..errors import CfdynError


class CampaignLocked(CfdynError):
    """Another process is writing this campaign."""


def journal_path(path: Path) -> Path:
    return path.with_name(path.name + ".journal")


def lock_path(path: Path) -> Path:
    return path.with_name(path.name + ".lock")


class WriterLock:
    """Exclusive, non-blocking OS lock on ``FILE.h5.lock`` for the lifetime of a run."""

    def __init__(self, path: Path):
        self.path = lock_path(Path(path))
        self.fd = None

    def __enter__(self):
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o644)
        try:
            fcntl.flock(self.fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            os.close(self.fd)
            self.fd = None
            raise CampaignLocked(
                f"campaign file '{self.path.with_suffix('')}' is being written by another run "
                "(its lock is held); wait for it to finish or stop it first"
            ) from None
        return self

    def __exit__(self, *exc):
        if self.fd is not None:
            fcntl.flock(self.fd, fcntl.LOCK_UN)
            os.close(self.fd)
            self.fd = None
