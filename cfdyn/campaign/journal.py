"""The write-ahead journal beside a campaign file: ``FILE.h5.journal``.

Each finished point is appended as one record (magic, length, CRC-32, pickled result) and
fsynced before anything else happens; a torn or corrupt tail (a kill mid-write) is ignored on
reading.  Checkpoints fold the journal's points into the HDF5 file and then empty it.
"""

from __future__ import annotations

import os
import pickle
import struct
import zlib
from pathlib import Path

MAGIC = b"CFDJ"


def journal_path(path: Path) -> Path:
    return path.with_name(path.name + ".journal")


def append_journal(path: Path, result: dict) -> None:
    """Append one point's result and fsync: after this returns, the point is safe."""
    append_journal_batch(path, [result])


def append_journal_batch(path: Path, results: list[dict]) -> None:
    """Append the results of several points (one record each, as ``append_journal``) in one
    write and one fsync: after this returns, every one is safe; a kill during it leaves a
    torn tail that ``read_journal`` ignores, the points before it intact."""
    recs = []
    for result in results:
        payload = pickle.dumps(result, protocol=pickle.HIGHEST_PROTOCOL)
        recs.append(MAGIC + struct.pack("<QI", len(payload), zlib.crc32(payload)) + payload)
    with open(journal_path(path), "ab") as f:
        f.write(b"".join(recs))
        f.flush()
        os.fsync(f.fileno())


def read_journal(path: Path) -> list[dict]:
    """Every complete record of the journal (a torn or corrupt tail is ignored)."""
    jp = journal_path(path)
    if not jp.exists():
        return []
    data = jp.read_bytes()
    out, pos, head = [], 0, len(MAGIC) + 12
    while pos + head <= len(data):
        if data[pos:pos + 4] != MAGIC:
            break
        length, crc = struct.unpack("<QI", data[pos + 4:pos + head])
        payload = data[pos + head:pos + head + length]
        if len(payload) < length or zlib.crc32(payload) != crc:
            break
        out.append(pickle.loads(payload))
        pos += head + length
    return out


def reset_journal(path: Path) -> None:
    """Empty the journal (its points are in the file now) and make that durable."""
    jp = journal_path(path)
    if jp.exists():
        with open(jp, "r+b") as f:
            f.truncate(0)
            f.flush()
            os.fsync(f.fileno())
