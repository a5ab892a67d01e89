"""Excitations (docs/model.md section 4): stiffness series against the rectangular wave."""

import numpy as np
import pytest

from cfdyn.excitation import (
    forcing_period_in_mesh_periods,
    stiffness_harmonics,
    stiffness_rectangular,
    stiffness_series,
)
from cfdyn.models import build_system
from cfdyn.models.gear_coefficients import C_KBAR


def test_harmonics_published_in_model_md():
    """eps = 1.6: k_1/k_mm = 0.37841, k_2/k_mm = 0.11694 (docs/model.md section 4)."""
    amp, _ = stiffness_harmonics(1.6, 5)
    assert amp[0] == pytest.approx(0.37841, abs=5e-6)
    assert amp[1] == pytest.approx(0.11694, abs=5e-6)


def test_rectangular_wave_levels():
    """The wave swings between m k_p = 0.625 k_mm and (m+1) k_p = 1.25 k_mm at eps = 1.6."""
    frac = np.linspace(0, 1, 1001, endpoint=False)
    w = stiffness_rectangular(frac, 1.6)
    assert set(np.round(np.unique(w), 12)) == {0.625, 1.25}
    assert np.mean(w) == pytest.approx(1.0, abs=2e-3)  # mean k_mm
    assert np.mean(w == 1.25) == pytest.approx(0.6, abs=2e-3)  # high for (eps - m)


def test_series_coefficients_are_the_fourier_coefficients_of_the_wave():
    """An FFT of the exact wave gives the amplitudes and phases of Eq. 26 (independent check)."""
    n = 2**16
    frac = (np.arange(n) + 0.5) / n
    w = stiffness_rectangular(frac, 1.6)
    c = np.fft.rfft(w) / n
    # sample offset of half a point: shift the phase back
    shift = np.exp(-1j * 2 * np.pi * np.arange(c.size) * 0.5 / n)
    c = c / shift
    amp, phase = stiffness_harmonics(1.6, 4)
    np.testing.assert_allclose(2 * np.abs(c[1:5]), amp, atol=2e-4)
    # a cos(i theta - phi) = Re(a e^{-i phi} e^{i i theta}) -> arg(c_i) = -phi_i
    for i in range(4):
        if amp[i] > 1e-3:
            assert np.angle(c[i + 1] * np.exp(1j * phase[i])) == pytest.approx(0, abs=2e-3)


def test_series_converges_to_the_wave_in_L2():
    """The L2 error of the N-term series falls like N^(-1/2) (a jump discontinuity)."""
    frac = (np.arange(20000) + 0.5) / 20000
    w = stiffness_rectangular(frac, 1.6)
    errs = []
    ns = [5, 20, 80, 320]
    for n in ns:
        errs.append(np.sqrt(np.mean((stiffness_series(frac, 1.6, n) - w) ** 2)))
    slope = np.polyfit(np.log(ns), np.log(errs), 1)[0]
    assert -0.6 < slope < -0.4
    assert errs[-1] < 0.02


@pytest.mark.parametrize("wave", ["series", "rectangular"])
def test_kernel_table_uses_the_same_stiffness(wave):
    """The numba-filled coefficient table equals the numpy formulas of excitation.py."""
    s = build_system("bending-torsion", 0.3, {"stiffness_wave": wave}, steps_per_mesh=80)
    frac = (np.arange(s.steps_per_period) % 80) / 80
    expect = (stiffness_series(frac, 1.6, 5) if wave == "series"
              else stiffness_rectangular(frac, 1.6, side="right"))
    np.testing.assert_allclose(s.table[:, 0, C_KBAR], expect, rtol=0, atol=1e-13)
    end = (np.arange(1, s.steps_per_period + 1) % 80) / 80
    expect_end = (stiffness_series(end, 1.6, 5) if wave == "series"
                  else stiffness_rectangular(end, 1.6, side="left"))
    np.testing.assert_allclose(s.table[:, 2, C_KBAR], expect_end, rtol=0, atol=1e-12)


def test_forcing_period():
    """18 mesh periods for z1 = 18, n1 = 1; 9 for n1 = 2; 1 for a face gear (docs/model.md 7)."""
    assert forcing_period_in_mesh_periods(18, 1, 0.1) == 18
    assert forcing_period_in_mesh_periods(18, 2, 0.1) == 9
    assert forcing_period_in_mesh_periods(18, 3, 0.1) == 6
    assert forcing_period_in_mesh_periods(18, 1, 0.0) == 1
    assert forcing_period_in_mesh_periods(18, 2, 0.0, eps_amp=(0.05,)) == 18
