"""Shared fixtures. NUMBA_CACHE_DIR is honoured as set by .ci/run (a fresh cache in CI)."""

import pytest

from cfdyn.params import make_params


@pytest.fixture
def gear():
    """The default gear (Table 1 + docs/model.md section 6 assumptions)."""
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


# provenance that says when a file was made (docs/campaigns.md, "Resumed files")
WHEN_MADE = ("created_utc", "checkpoint_utc")


def assert_same_h5(a, b, ignore=WHEN_MADE):
    """Two HDF5 files equal in every group, dataset (values, NaN where NaN) and attribute but
    the attributes ``ignore``."""
    import h5py
    import numpy as np

    def items(f):
        found = {}
        f.visititems(lambda name, obj: found.setdefault(name, obj))
        return found

    def same_attrs(where, x, y):
        keys = (set(x.attrs) | set(y.attrs)) - set(ignore)
        for k in sorted(keys):
            assert k in x.attrs and k in y.attrs, f"{where}: attribute {k} in one file only"
            u, v = x.attrs[k], y.attrs[k]
            assert np.array_equal(np.asarray(u), np.asarray(v)) or str(u) == str(v), \
                f"{where}: attribute {k} differs: {u!r} against {v!r}"

    with h5py.File(a, "r") as fa, h5py.File(b, "r") as fb:
        same_attrs("/", fa, fb)
        ia, ib = items(fa), items(fb)
        assert set(ia) == set(ib), f"groups/datasets in one file only: {set(ia) ^ set(ib)}"
        for name, x in ia.items():
            y = ib[name]
            same_attrs(name, x, y)
            if isinstance(x, h5py.Dataset):
                u, v = x[()], y[()]
                nan = getattr(np.asarray(u).dtype, "kind", "") in "fc"
                assert np.array_equal(u, v, equal_nan=nan), f"dataset {name} differs"
