"""Physical observables of a recorded response of a gear model, in the units engineers use
(issue 25, item 2; docs/model.md section 5 for the scales).

From a ``Record`` of the ``torsional`` or ``bending-torsion`` model, without integrating again:

* ``time`` [s]: ``t = tau / omega_n``;
* ``dte`` [um]: the dynamic transmission error ``delta b`` (delta/b includes the static
  deflection and the relative displacement ``p - e``; ``dte_dynamic`` is it less its mean);
* ``mesh_force`` [N]: ``F = (F/(k_mm b)) k_mm b``;

and of the 5-DOF model, for each support direction ``x1, y1, x2, y2`` (pinion tangential and
radial, wheel tangential and axial):

* ``disp_x1`` [um]: the displacement of the centre, ``x1 b``;
* ``vel_x1`` [mm/s]: its velocity, ``(dx1/dtau) b omega_n``;
* ``ax1`` [m/s^2]: its acceleration from the equations of motion at each recorded step (the
  model's right-hand side at the recorded state, coefficient row of that step at its start,
  ``cfdyn.integrate.rates``; never a difference of the record):
  ``a = (d^2 x1 / d tau^2) b omega_n^2``; in g (9.80665 m/s^2) on request;
* ``Fx1`` [N]: the bearing (support) force ``k x b + c v b omega_n`` of the spring and damper
  of the support, the force the housing takes.

Each support's balance is exact in the algebra of the model: ``m1 a_x1 + F_x1 + cos(alpha_n)
F = 0`` (and ``sin`` for y; the wheel with the opposite sign of the mesh term), since
``mu1 = me0 / m1`` and ``k_mm = me0 omega_n^2``; the suite checks it to rounding.  The
dynamic factor is ``K_v = max F / F_s`` with the static mesh force ``F_s = T2 / rb2_0``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numba import njit

from .errors import ParameterError

STANDARD_GRAVITY = 9.80665  # m/s^2 per g
DIRECTIONS = {"x1": "pinion, tangential", "y1": "pinion, radial",
              "x2": "wheel, tangential", "y2": "wheel, axial"}
# direction -> (index of its displacement state, of its velocity, stiffness, damping)
SUPPORTS = {"x1": (0, 5, "k_x1", "c_x1"), "y1": (1, 6, "k_y1", "c_y1"),
            "x2": (2, 7, "k_x2", "c_x2"), "y2": (3, 8, "k_y2", "c_y2")}

MESH_UNITS = {"time": "s", "dte": "um", "dte_dynamic": "um", "mesh_force": "N"}
SUPPORT_UNITS = {**{f"disp_{d}": "um" for d in SUPPORTS},
                 **{f"vel_{d}": "mm s-1" for d in SUPPORTS},
                 **{f"a{d}": "m s-2" for d in SUPPORTS},
                 **{f"F{d}": "N" for d in SUPPORTS}}
UNITS = {**MESH_UNITS, **SUPPORT_UNITS}
LONG_NAMES = {
    "time": "time t = tau / omega_n",
    "dte": "dynamic transmission error delta b (static deflection included)",
    "dte_dynamic": "dynamic transmission error less its mean",
    "mesh_force": "dynamic mesh force",
    **{f"disp_{d}": f"centre displacement ({w}, {d})" for d, w in DIRECTIONS.items()},
    **{f"vel_{d}": f"centre velocity ({w}, {d})" for d, w in DIRECTIONS.items()},
    **{f"a{d}": f"centre acceleration ({w}, {d})" for d, w in DIRECTIONS.items()},
    **{f"F{d}": f"bearing force ({w}, {d})" for d, w in DIRECTIONS.items()},
}
# the dimensionless observables every record has, with their axis names
DIMENSIONLESS = {"delta": "delta/b", "ddelta": "d(delta/b)/dtau", "force": "F/(k_mm b)"}


# the per-record figures of ``Quantities.summary`` (stored per point of a sweep campaign):
# name -> (long_name, units)
SUMMARY_FIELDS = {
    "dynamic_factor": ("dynamic factor K_v: peak dynamic mesh force over the static one "
                       "T2 / rb2_0", "1"),
    "dte_peak_to_peak_um": ("dynamic transmission error, peak to peak", "um"),
    "dte_rms_um": ("dynamic transmission error, rms of its dynamic part", "um"),
    **{f"a{d}_peak_m_s2": (f"centre acceleration ({w}, {d}), peak", "m s-2")
       for d, w in DIRECTIONS.items()},
    **{f"a{d}_rms_m_s2": (f"centre acceleration ({w}, {d}), rms", "m s-2")
       for d, w in DIRECTIONS.items()},
    **{f"F{d}_peak_N": (f"bearing force ({w}, {d}), peak", "N") for d, w in DIRECTIONS.items()},
}


def model_physical_names(model) -> tuple[str, ...]:
    """The physical observables of the records of a ``Model`` (none without gear scales)."""
    if not model.gear_geometry or model.rates_at_samples is None:
        return ()
    names = tuple(MESH_UNITS)
    if all(d in model.state_names for d in SUPPORTS):
        names += tuple(SUPPORT_UNITS)
    return names


def physical_names(system) -> tuple[str, ...]:
    """The physical observables a record of ``system`` has (none without gear scales)."""
    return () if system.scales is None else model_physical_names(system.model)


def default_spectrum_observables(model) -> tuple[str, ...]:
    """What a sweep campaign stores the spectra of by default: the DTE, the mesh force and
    each support's acceleration (none for a model without physical observables)."""
    return tuple(n for n in ("dte", "mesh_force", "ax1", "ay1", "ax2", "ay2")
                 if n in model_physical_names(model))


def observable_names(system) -> tuple[str, ...]:
    """Every observable a record of ``system`` can be asked for: the dimensionless ones, the
    states, then the physical ones."""
    return (*DIMENSIONLESS, *system.state_names, *physical_names(system))


def observable_names_of_model(model) -> tuple[str, ...]:
    """The observables of the records of a ``Model`` whose spectrum can be asked for (all of
    ``observable_names`` but the time)."""
    return tuple(n for n in (*DIMENSIONLESS, *model.state_names, *model_physical_names(model))
                 if n != "time")


def check_observable(system, observable: str, name: str = "--observable") -> str:
    """``observable`` if a record of ``system`` has it (checked before any integration;
    ``name`` the option or argument named in the message)."""
    names = observable_names(system)
    if observable not in names or observable == "time":
        allowed = [n for n in names if n != "time"]
        raise ParameterError(f"option '{name}' = {observable!r} is not allowed for model "
                             f"'{system.name}': allowed are {', '.join(allowed)}")
    return observable


DISPLAY_UNITS = {"um": "µm", "m s-2": "m/s²", "mm s-1": "mm/s", "1": "-"}


def display_unit(unit: str) -> str:
    """A UDUNITS spelling as a figure or a line of text shows it (``m s-2`` -> ``m/s²``)."""
    return DISPLAY_UNITS.get(unit, unit)


def unit_of(observable: str, g: bool = False) -> str:
    """The unit of an observable: UDUNITS spelling, "1" for dimensionless ones."""
    unit = UNITS.get(observable, "1")
    return "g" if g and unit == "m s-2" else unit


@dataclass
class Quantities:
    """The physical observables of one record (module docstring): ``values[name]`` an array
    over the samples in ``UNITS[name]``; ``dynamic_factor`` and ``static_mesh_force`` [N]."""

    values: dict
    dynamic_factor: float
    static_mesh_force: float
    attrs: dict = field(default_factory=dict)

    def __getitem__(self, name: str) -> np.ndarray:
        if name not in self.values:
            raise ParameterError(f"option '--observable' = {name} is not allowed: allowed "
                                 f"are {', '.join(self.values)}")
        return self.values[name]

    def summary(self) -> dict:
        """Per-record figures: the dynamic factor, DTE peak to peak and rms of its dynamic
        part [um], and of the 5-DOF model peak and rms of each acceleration [m/s^2] and the
        peak of each bearing force [N] (a sweep stores the same figures without the series,
        ``record_summary``)."""
        dte = self.values["dte"]
        out = {"dynamic_factor": self.dynamic_factor,
               "static_mesh_force_N": self.static_mesh_force,
               "dte_peak_to_peak_um": float(np.ptp(dte)),
               "dte_rms_um": float(np.sqrt(np.mean(self.values["dte_dynamic"] ** 2)))}
        names = [d for d in SUPPORTS if f"a{d}" in self.values]
        for d in names:
            a = self.values[f"a{d}"]
            out[f"a{d}_peak_m_s2"] = float(np.max(np.abs(a)))
            out[f"a{d}_rms_m_s2"] = float(np.sqrt(np.mean((a - a.mean()) ** 2)))
        for d in names:
            out[f"F{d}_peak_N"] = float(np.max(np.abs(self.values[f"F{d}"])))
        return out

    def to_xarray(self):
        """The observables over ``time`` [s], with CF ``units`` and ``long_name``."""
        import xarray as xr

        t = self.values["time"]
        data = {k: ("time", v, {"units": UNITS[k], "long_name": LONG_NAMES[k]})
                for k, v in self.values.items() if k != "time"}
        return xr.Dataset(data, coords={"time": ("time", t, {"units": "s",
                                                             "long_name": LONG_NAMES["time"]})},
                          attrs={"dynamic_factor": self.dynamic_factor,
                                 "static_mesh_force_N": self.static_mesh_force, **self.attrs})


def quantities(record, rates: np.ndarray | None = None) -> Quantities:
    """The physical observables of ``record`` (a ``Record`` of a gear model); ``rates`` its
    ``rates_at_samples`` if computed."""
    system = record.system
    if not physical_names(system):
        raise ParameterError(f"option 'model' = {system.name} has no physical observables: "
                             "allowed are torsional or bending-torsion")
    p = system.params
    sc = system.scales
    b, wn = p.b, sc.omega_n
    values = {"time": np.asarray(record.tau) / wn,
              "dte": np.asarray(record.delta) * b * 1e6}
    values["dte_dynamic"] = values["dte"] - values["dte"].mean()
    values["mesh_force"] = np.asarray(record.force) * p.k_mm * b
    if "disp_x1" in physical_names(system):
        # the four supports at once, as (samples, 4) blocks: one pass over the record each
        pos, vel, stiff, damp = _support_arrays(system)
        states = np.asarray(record.states, dtype=float)
        x, v = states[:, pos], states[:, vel]
        blocks = {"disp_": x * (b * 1e6), "vel_": v * (b * wn * 1e3),
                  "a": (rates_at_samples(record) if rates is None else rates)[:, vel]
                  * (b * wn * wn),
                  "F": x * stiff + v * damp}
        for j, d in enumerate(SUPPORTS):
            for prefix, block in blocks.items():
                values[f"{prefix}{d}"] = block[:, j]
    Fs = sc.static_force
    return Quantities(values, float(values["mesh_force"].max() / Fs), float(Fs),
                      attrs={"model": system.name, "omega_h": float(system.omega_h),
                             "rpm": float(system.rpm)})


def _support_arrays(system) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Of the supports in ``SUPPORTS`` order: the indices of their displacement and velocity
    states, and their stiffness and damping scaled so that ``stiff x + damp v`` is the bearing
    force in N for dimensionless ``x, v``."""
    p, b, wn = system.params, system.params.b, system.scales.omega_n
    rows = list(SUPPORTS.values())
    return (np.array([r[0] for r in rows]), np.array([r[1] for r in rows]),
            np.array([getattr(p, r[2]) for r in rows]) * b,
            np.array([p.damping(r[3]) for r in rows]) * b * wn)


def record_summary(record, rates: np.ndarray | None = None) -> dict:
    """``quantities(record).summary()`` without the series: the figures a sweep stores at
    every point, the supports' in one pass over the record (``_support_figures``) instead of
    a dozen arrays of the record's length each; ``rates`` the record's
    ``rates_at_samples`` if computed."""
    system = record.system
    if not physical_names(system):
        raise ParameterError(f"option 'model' = {system.name} has no physical observables: "
                             "allowed are torsional or bending-torsion")
    p, sc = system.params, system.scales
    b, wn = p.b, sc.omega_n
    dte = np.asarray(record.delta) * (b * 1e6)
    Fs = sc.static_force
    out = {"dynamic_factor": float(np.max(record.force) * p.k_mm * b / Fs),
           "static_mesh_force_N": float(Fs),
           "dte_peak_to_peak_um": float(np.ptp(dte)),
           "dte_rms_um": float(np.sqrt(np.mean((dte - dte.mean()) ** 2)))}
    if "disp_x1" in physical_names(system):
        fig = np.empty((len(SUPPORTS), 3))
        _support_figures(np.ascontiguousarray(record.states, dtype=float),
                         rates_at_samples(record) if rates is None else rates,
                         *_support_arrays(system), fig)
        for j, d in enumerate(SUPPORTS):
            out[f"a{d}_peak_m_s2"] = float(fig[j, 0] * b * wn * wn)
            out[f"a{d}_rms_m_s2"] = float(fig[j, 1] * b * wn * wn)
        for j, d in enumerate(SUPPORTS):
            out[f"F{d}_peak_N"] = float(fig[j, 2])
    return out


@njit(cache=True, nogil=True)
def _support_figures(states, rates, pos, vel, stiff, damp, out):
    """``out[j] = (max |a|, rms of a about its mean, max |F|)`` of support ``j``: ``a`` the
    rate of its velocity state (``rates[:, vel[j]]``, dimensionless), ``F = stiff x + damp v``
    with ``x, v`` its displacement and velocity states.  One pass over the rows; the spread
    is summed about the first sample (a shift that keeps the sums of squares from cancelling:
    rms^2 = mean((a - a_0)^2) - (mean(a) - a_0)^2)."""
    n = states.shape[0]
    k = pos.size
    shift = np.empty(k)
    total = np.zeros(k)
    squares = np.zeros(k)
    for j in range(k):
        shift[j] = rates[0, vel[j]]
        out[j, 0] = 0.0
        out[j, 2] = 0.0
    for i in range(n):
        for j in range(k):
            a = rates[i, vel[j]]
            out[j, 0] = max(out[j, 0], abs(a))
            d = a - shift[j]
            total[j] += d
            squares[j] += d * d
            out[j, 2] = max(out[j, 2], abs(stiff[j] * states[i, pos[j]]
                                           + damp[j] * states[i, vel[j]]))
    for j in range(k):
        mean = total[j] / n
        out[j, 1] = np.sqrt(max(squares[j] / n - mean * mean, 0.0))


def record_tail(record, samples: int):
    """The last ``samples`` samples of ``record`` as a record of their own (its ``j0`` moved
    on, so the coefficient rows of ``rates_at_samples`` stay those of each sample)."""
    import dataclasses

    n = record.tau.size
    k = max(0, n - int(samples))
    return dataclasses.replace(record, tau=record.tau[k:], states=record.states[k:],
                               delta=record.delta[k:], ddelta=record.ddelta[k:],
                               force=record.force[k:], j0=record.j0 + k * record.stride)


def series(record, observable: str, g: bool = False,
           known: Quantities | None = None) -> tuple[np.ndarray, str]:
    """(values, unit) of one observable of ``record`` over its samples: a dimensionless one
    (``delta``, ``ddelta``, ``force``, a state) or a physical one (module docstring;
    accelerations in g when ``g``); ``known`` the record's ``quantities`` if computed."""
    system = record.system
    check_observable(system, observable)
    if observable in DIMENSIONLESS:
        return np.asarray(getattr(record, observable), dtype=float), "1"
    if observable in system.state_names:
        return np.asarray(record.states[:, system.state_names.index(observable)]), "1"
    x = (known or quantities(record))[observable]
    unit = unit_of(observable, g)
    return (x / STANDARD_GRAVITY if unit == "g" else x), unit


def rates_at_samples(record) -> np.ndarray:
    """``dy/dtau`` at every recorded state (the model's right-hand side with the coefficients
    of the sample's step at its start; ``cfdyn.integrate.rates``)."""
    system = record.system
    states = np.ascontiguousarray(record.states, dtype=float)
    out = np.empty_like(states)
    system.model.rates_at_samples(states, system.table, int(record.j0), int(record.stride),
                                  system.prm, out)
    return out


__all__ = ["LONG_NAMES", "STANDARD_GRAVITY", "SUMMARY_FIELDS", "UNITS", "Quantities",
           "check_observable", "default_spectrum_observables", "display_unit",
           "model_physical_names", "observable_names", "observable_names_of_model",
           "physical_names", "quantities", "record_summary", "record_tail", "series",
           "unit_of"]
