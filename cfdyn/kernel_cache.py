"""numba's on-disk cache of cfdyn's compiled kernels: where it is, and clearing it.

numba keeps a ``cache=True`` function's compiled code in ``__pycache__`` beside its source, or,
when ``NUMBA_CACHE_DIR`` is set, in ``NUMBA_CACHE_DIR/<folder>_<sha1 of the folder's path>``
(``numba.core.caching._UserProvidedCacheLocator``).  It invalidates an entry only when the
source file of that function changes: a driver that inlines an edited kernel from another file
keeps its stale code.  Clearing removes cfdyn's entries only, never another package's.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path


def cache_folders() -> list[Path]:
    """Every folder where numba may keep cfdyn's compiled kernels."""
    package = Path(__file__).resolve().parent
    sources = sorted({p.parent for p in package.rglob("*.py")})
    out = [d / "__pycache__" for d in sources]
    env = os.environ.get("NUMBA_CACHE_DIR")
    if env:
        out += [Path(env) / f"{d.name}_{hashlib.sha1(str(d).encode()).hexdigest()}"
                for d in sources]
    return out


def clear() -> int:
    """Delete cfdyn's compiled kernels (``*.nbi`` index and ``*.nbc`` code files); returns
    how many files were removed."""
    removed = 0
    for folder in cache_folders():
        if not folder.is_dir():
            continue
        for f in [*folder.glob("*.nbi"), *folder.glob("*.nbc")]:
            f.unlink()
            removed += 1
    return removed
