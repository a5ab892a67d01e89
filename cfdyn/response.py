"""Time integration of a bound ``System``: transient, then a decimated record of whole periods."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from . import validate
from .errors import IntegrationError, ParameterError
from .integrate.rk4 import STATUS_OK, STATUS_TEXT
from .models.base import System

DEFAULT_TRANSIENT_PERIODS = 30
DEFAULT_RECORD_PERIODS = 2


@dataclass
class Record:
    """A recorded response.  ``tau`` and states are dimensionless (docs/model.md section 5).

    ``delta`` is delta/b, ``ddelta`` is d(delta/b)/dtau, ``force`` the mesh force over k_mm b.
    ``j0`` is the step counter of the first sample; sample ``i`` is at step ``j0 + i*stride``.
    (For the textbook models, tau is their own dimensionless time and ``delta`` their first
    state.)

    Attributes:
        system: the bound ``System`` it was integrated on (model, parameters, omega_h, step).
        tau: ``(n,)`` sample times, dimensionless (tau = omega_n t): ``(j0 + i*stride) dt``.
        states: ``(n, n_states)`` the dimensionless states at the samples, in the order of
            ``system.state_names`` (lengths over the half backlash b, velocities d/dtau).
        delta: ``(n,)`` the dynamic transmission error over the half backlash, delta/b
            (dimensionless).
        ddelta: ``(n,)`` its rate d(delta/b)/dtau (dimensionless).
        force: ``(n,)`` the mesh force over k_mm b (dimensionless; times k_mm b it is in N).
        stride: RK4 steps between samples.
        j0: the step counter of the first sample.
        status: the integrator's status: 0 ok, else how it diverged
            (``cfdyn.integrate.rk4.STATUS_TEXT``).
        final_state: ``(n_states,)`` the dimensionless state after the last step.
        final_step: the step counter after the last step.
        transient: how the transient ended (``Transient``: its forcing periods, settled or
            not; ``simulate(settle=...)``).
        ok: True when the run did not diverge.
        samples_per_period: samples per forcing period.
        samples_per_mesh: samples per mesh period.
    """

    system: System
    tau: np.ndarray
    states: np.ndarray
    delta: np.ndarray
    ddelta: np.ndarray
    force: np.ndarray
    stride: int
    j0: int
    status: int
    final_state: np.ndarray
    final_step: int
    transient: Transient | None = None

    @property
    def ok(self) -> bool:
        return self.status == STATUS_OK

    @property
    def samples_per_period(self) -> int:
        return self.system.steps_per_period // self.stride

    @property
    def samples_per_mesh(self) -> int:
        return self.system.steps_per_mesh // self.stride

    def to_xarray(self):
        """The record as an ``xarray.Dataset`` over ``tau`` (dimensionless time) and
        ``state_variable``: ``delta_over_b``, ``ddelta_over_b``, ``mesh_force`` (over k_mm b)
        and ``states``, dimensionless, with CF ``long_name`` and ``units``; the system's
        model, omega_h, rpm and step as attributes (the layout of ``simulate --out``)."""
        import xarray as xr

        from .io.netcdf import CONVENTIONS, RECORD_LABELS, STATE_VARIABLE, cf_attrs
        from .params import as_dict

        s = self.system

        def a(name):
            return cf_attrs(RECORD_LABELS[name], "1")

        data = {"delta_over_b": ("tau", self.delta, a("delta_over_b")),
                "ddelta_over_b": ("tau", self.ddelta, a("ddelta_over_b")),
                "mesh_force": ("tau", self.force, a("mesh_force")),
                "states": (("tau", "state_variable"), self.states, a("states"))}
        coords = {"tau": ("tau", self.tau, a("tau")),
                  "state_variable": ("state_variable", list(s.state_names),
                                     cf_attrs(STATE_VARIABLE))}
        attrs = {"Conventions": CONVENTIONS, "model": s.name, "omega_h": s.omega_h,
                 "steps_per_mesh": s.steps_per_mesh, "stride": self.stride,
                 "status": self.status, "params": str(as_dict(s.params))}
        if s.rpm is not None:
            attrs["rpm"] = s.rpm
        return xr.Dataset(data, coords=coords, attrs=attrs)

    def __repr__(self) -> str:
        n = self.tau.size
        span = f", tau {self.tau[0]:.6g} to {self.tau[-1]:.6g}" if n else ""
        periods = n / self.samples_per_period if self.samples_per_period else 0
        return (f"<Record {self.system.describe()}: {n} samples ({periods:g} forcing "
                f"periods{span}), {'ok' if self.ok else 'diverged'}>")


def _as_state(system: System, y0) -> np.ndarray:
    if y0 is None:
        return system.static_state.copy()
    y = np.ascontiguousarray(np.asarray(y0, dtype=np.float64)).copy()
    if y.shape != (system.n_states,):
        raise ParameterError(
            f"option 'init' has {y.size} values: allowed is {system.n_states} values "
            f"({', '.join(system.state_names)})"
        )
    if not np.all(np.isfinite(y)):
        raise ParameterError("option 'init' has non-finite values: allowed are finite numbers")
    return y


def stride_for(system: System, samples_per_mesh: int | None) -> int:
    """Steps between samples: a divisor of steps_per_mesh giving about ``samples_per_mesh``
    (every step when None)."""
    n = system.steps_per_mesh
    if samples_per_mesh is None:
        return 1
    want = validate.integer("samples_per_mesh", samples_per_mesh, 1, n, "at most one a step")
    target = max(1, n // want)
    for s in range(target, 0, -1):
        if n % s == 0:
            return s
    return 1


class Segment(NamedTuple):
    """What one call of a model's driver produced."""

    status: int
    steps: int  # steps done
    states: np.ndarray  # (n_rec, n_states) samples before steps j0 + i*stride
    obs: np.ndarray  # (n_rec, 3): delta/b, d(delta/b)/dtau, force/(k_mm b)
    sections: np.ndarray  # (n_sec, 1 + n_states): fractional step, state at the crossing
    delta_range: tuple[float, float]  # min and max of delta/b at every step


SECTION_OBSERVABLES = {"delta": 0, "ddelta": 1, "force": 2}
BLOCK_STEPS = 8192  # RK4 steps of a settling block without a prediction (a few ms; a check
# of the section costs ~30 us)


def advance(system: System, y: np.ndarray, j0: int, n_steps: int, stride: int = 1,
            record: bool = True, section: tuple[str, float, int] | None = None,
            max_sections: int = 0) -> Segment:
    """Run the model's cached driver: ``n_steps`` from step ``j0``, state ``y`` updated in place.

    ``section = (observable, level, direction)`` with observable one of ``delta``, ``ddelta``,
    ``force``, direction +1 (upward), -1 (downward) or 0 (both) collects up to
    ``max_sections`` hyperplane crossings, each located inside its step as accurately as the
    integrator (``cfdyn.integrate.rk4.refine_section``).
    """
    n_rec = -(-n_steps // stride) if record else 0
    out_y = np.empty((n_rec, system.n_states))
    out_obs = np.empty((n_rec, 3))
    if section is None:
        sec_index, sec_level, sec_dir, max_sections = 0, 0.0, 0, 0
    else:
        name, sec_level, sec_dir = section
        if name not in SECTION_OBSERVABLES:
            raise ParameterError(
                f"option 'section' observable = {name!r} is not allowed: allowed is one of "
                + ", ".join(SECTION_OBSERVABLES)
            )
        sec_index = SECTION_OBSERVABLES[name]
    out_sec = np.empty((int(max_sections), 1 + system.n_states))
    out_range = np.full(2, np.nan)
    status, done, n_sec = system.model.integrate(
        y, system.table, np.int64(j0), np.int64(n_steps), np.int64(stride), system.prm,
        float(system.dt), float(system.bound), out_y, out_obs, np.int64(sec_index),
        float(sec_level), np.int64(sec_dir), out_sec, out_range,
    )
    if record and status != STATUS_OK:
        n_ok = -(-int(done) // stride)
        out_y, out_obs = out_y[:n_ok], out_obs[:n_ok]
    return Segment(int(status), int(done), out_y, out_obs, out_sec[: int(n_sec)],
                   (float(out_range[0]), float(out_range[1])))


@dataclass(frozen=True)
class Transient:
    """How a transient ended.

    Attributes:
        periods: forcing periods run.
        settled: True when the section passed the test (at rest or onto a periodic orbit),
            at ``periods`` (the maximum or fewer).
        period: n of the orbit it settled on (None: at rest, or not settled).
        contraction: q, the largest n-period contraction ratio seen (NaN when not settled).
        distance: the bound D_0 / (1 - q) of the distance left to the orbit, relative to its
            extent (NaN when not settled; 0 at rest or at a repeat to rounding).
        status: the integrator's status (0 ok, else how it diverged).
        steps: RK4 steps done.
    """

    periods: int
    settled: bool
    period: int | None
    contraction: float
    distance: float
    status: int
    steps: int



def run_transient(system, y: np.ndarray, j0: int, max_periods: int,
                  rule=None) -> Transient:
    """Run at most ``max_periods`` forcing periods from step ``j0``, ``y`` updated in place.

    With a ``rule`` (``cfdyn.analysis.settling.SettleRule``: ``rest``, ``checks``,
    ``max_period`` and ``check(points, extent)``), in blocks that end when the stroboscopic
    section has settled, the rule's test asked after each block on the section points so
    far and each state's range over the block; without, in one driver call (the fixed
    transient).  Either way the blocks continue one step counter, so a transient that never
    settles is, bit for bit, the fixed one; one that settles onto a period-n orbit runs on to
    a length that leaves the same remainder modulo n as ``max_periods`` (the record then
    starts at the orbit's phase the fixed transient ends in)."""
    n_per = system.steps_per_period
    if isinstance(rule, bool):
        raise ParameterError(f"option 'settle' = {rule!r} is not allowed here: allowed is a "
                             "settling rule (cfdyn.analysis.settling.SettleRule) or None; "
                             "cfdyn.simulate(..., settle=True) makes one")
    if rule is None or max_periods == 0:
        seg = advance(system, y, j0, max_periods * n_per, record=False)
        return Transient(max_periods, False, None, math.nan, math.nan, seg.status, seg.steps)
    stride = math.gcd(stride_for(system, 4), n_per)
    per_period = n_per // stride
    default_block = max(1, -(-BLOCK_STEPS // n_per))
    keep = (rule.checks + 2) * rule.max_period + 1
    points = np.empty((0, system.n_states))
    done = steps = 0
    # the first test needs (checks + 2) section points: checks + 1 periods, whatever a
    # period costs (a continued point has often settled by then)
    block = min(max_periods, rule.checks + 1)
    while True:
        seg = advance(system, y, j0 + steps, block * n_per, stride)
        steps += seg.steps
        if seg.status != STATUS_OK:
            return Transient(done + -(-seg.steps // n_per), False, None, math.nan, math.nan,
                             seg.status, steps)
        done += block
        points = np.concatenate([points, seg.states[::per_period], y[None, :]])[-keep:]
        extent = np.ptp(seg.states, axis=0)
        if np.max(extent) <= rule.rest * system.scale:
            return Transient(done, True, None, 0.0, 0.0, STATUS_OK, steps)
        chk = rule.check(points, extent)
        if chk.settled:
            # on to the phase of the orbit the full transient would end in, so that the
            # record's sections come in the same order as after it
            extra = (max_periods - done) % chk.period
            seg = advance(system, y, j0 + steps, extra * n_per, record=False)
            return Transient(done + -(-seg.steps // n_per), True, chk.period, chk.contraction,
                             chk.distance, seg.status, steps + seg.steps)
        if done >= max_periods:
            return Transient(done, False, None, math.nan, math.nan, STATUS_OK, steps)
        # the last point was appended after the block's samples: drop it before the next
        # block, whose first sample is that same state
        points = points[:-1]
        want = chk.periods_needed or default_block
        block = int(min(max_periods - done, max(1, min(want, 4 * default_block))))


def simulate(system: System, transient: int = DEFAULT_TRANSIENT_PERIODS,
             periods: int = DEFAULT_RECORD_PERIODS, samples_per_mesh: int | None = None,
             y0=None, raise_on_divergence: bool = True, stride: int | None = None,
             settle=None) -> Record:
    """Integrate from ``y0`` (default: rest at the static deflection), drop ``transient``
    forcing periods, and record ``periods`` forcing periods.

    ``settle``: a rule (``cfdyn.analysis.settling.SettleRule``) that ends the transient when
    the response has settled, ``transient`` its maximum (``run_transient``); the record's
    ``transient`` says how it ended.

    ``stride`` (steps between samples) overrides ``samples_per_mesh``; ``stride =
    steps_per_period`` gives the stroboscopic Poincare section at the forcing period.

    Raises ``IntegrationError`` (with the partial ``Record`` as ``.partial``) if the response
    diverges, unless ``raise_on_divergence`` is False.
    """
    transient, periods = validate.forcing_run(transient, periods, system.steps_per_period,
                                              "the run")
    y = _as_state(system, y0)
    if stride is None:
        stride = stride_for(system, samples_per_mesh)
    stride = validate.integer("stride", stride, 1, system.steps_per_period * periods)
    validate.record_bytes(8 * (system.n_states + 3) * (periods * system.steps_per_period
                                                       // stride), "the record")
    n_per = system.steps_per_period
    j = 0
    ended = run_transient(system, y, 0, int(transient), settle)
    status, done = ended.status, ended.steps
    j += done
    states = np.empty((0, system.n_states))
    obs = np.empty((0, 3))
    if status == STATUS_OK:
        status, done, states, obs, *_ = advance(system, y, j, int(periods) * n_per, stride)
        j_rec = j
        j += done
    else:
        j_rec = j
    idx = j_rec + stride * np.arange(states.shape[0], dtype=np.int64)
    rec = Record(
        system=system,
        tau=idx * system.dt,
        states=states,
        delta=obs[:, 0].copy(),
        ddelta=obs[:, 1].copy(),
        force=obs[:, 2].copy(),
        stride=stride,
        j0=j_rec,
        status=status,
        final_state=y,
        final_step=j,
        transient=ended,
    )
    if status != STATUS_OK and raise_on_divergence:
        where = "during the transient" if states.shape[0] == 0 else "while recording"
        rpm = f" ({system.rpm:.0f} rpm)" if system.rpm is not None else ""
        raise IntegrationError(
            f"the response {STATUS_TEXT[status]} at omega_h = {system.omega_h:g}{rpm}, "
            f"step {j} (tau = {j * system.dt:.6g}) {where}",
            status=status, step=j, partial=rec,
        )
    return rec
