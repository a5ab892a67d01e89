"""The rates ``dy/dtau`` of the equations of motion at recorded states, inlined into each
gear model's cached ``rates_at_samples`` driver.

Sample ``i`` of a record is the state at step ``j0 + i stride``; its rate is the model's
right-hand side at that state with the coefficient-table row of that step at its start
(stage 0), the same values the RK4 step evaluates first.  Accelerations of a record come from
these rates (``cfdyn.quantities``), never from differencing the samples.
"""

from __future__ import annotations

from numba import njit


@njit(inline="always")
def rates_run(rhs, states, tab, j0, stride, prm, out):
    """``out[i] = rhs(states[i])`` at table row ``(j0 + i stride) mod rows``."""
    rows = tab.shape[0]
    for i in range(states.shape[0]):
        rhs(states[i], tab, (j0 + i * stride) % rows, 0, prm, out[i])
