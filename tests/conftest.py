"""Shared fixtures. NUMBA_CACHE_DIR is honoured as set by .ci/run (a fresh cache in CI)."""

import pytest

from cfdyn.params import make_params


@pytest.fixture
def gear():
    """The default gear (Table 1 + MODEL.md section 6 assumptions)."""
    return make_params("bending-torsion")
