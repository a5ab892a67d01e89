"""Shared fixtures. NUMBA_CACHE_DIR is honoured as set by .ci/run (a fresh cache in CI)."""

import pytest

from cfdyn.params import make_params


@pytest.fixture
def gear():
    """The default gear (Table 1 + MODEL.md section 6 assumptions)."""
    return make_params("bending-torsion")


@pytest.fixture
def assert_png():
    """Check that a figure file is a real image: PNG magic bytes, more than ``min_bytes`` (an
    empty 640x480 canvas is about 5 kB) and at least 300 x 200 pixels."""

    def check(path, min_bytes=10_000):
        from pathlib import Path

        import matplotlib.image

        path = Path(path)
        assert path.exists(), f"{path} was not written"
        assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", f"{path} is not a PNG"
        assert path.stat().st_size > min_bytes, f"{path}: {path.stat().st_size} bytes"
        h, w = matplotlib.image.imread(path).shape[:2]
        assert w >= 300 and h >= 200, f"{path}: {w} x {h} pixels"

    return check
