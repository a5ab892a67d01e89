"""The engineer's units at the tool's face: pinion speed in rpm and the pinion's torque T1,
converted to the dimensionless speed omega_h and the wheel's torque T2 the model is written in
(docs/model.md section 5).

* speed: ``omega_h = n_rpm / rpm_per_omega_h`` with ``rpm_per_omega_h = 60 omega_n /
  (2 pi z1)`` (``cfdyn.derived.GearScales``; ``Omega_h = z1 omega_1``): one division, so a
  run at ``--rpm R`` is bit for bit the run at ``--omega-h R / rpm_per_omega_h`` with the
  factor that ``cfdyn info`` prints;
* torque: ``T2 = T1 z2 / z1``, the mean speed ratio over a pinion turn (the wheel turns
  z1/z2 of a revolution per pinion turn whatever the pitch curve's lobes do within it; the
  torques balance the mean power without losses).  The ratio varies within a turn on a
  curve-face gear, so T1 is the pinion torque averaged over a turn.
"""

from __future__ import annotations

from .params import wheel_torque


def omega_h_at_rpm(params, rpm) -> float:
    """The dimensionless mesh frequency at pinion speed ``rpm`` [rev/min] for the gear
    parameters ``params`` (a ``GearParams``)."""
    from . import validate
    from .derived import GearScales

    rpm = validate.number("--rpm", rpm, lo=0.0, lo_open=True)
    return rpm / GearScales(params).rpm_per_omega_h


def rpm_axis(instance, start, stop, omega_h=None) -> tuple[float, float, float]:
    """``(rpm_per_omega_h, start, stop)``: a range of pinion speeds of a gear model (the
    caller has checked it is one) as the omega_h range it is (a continuation in rpm is the
    one in omega_h, its values rescaled)."""
    from . import validate
    from .derived import GearScales
    from .errors import ParameterError

    if omega_h is not None:
        raise ParameterError(f"option '--omega-h' = {validate.shown(omega_h)} conflicts with "
                             "--param rpm: the speed is the continued parameter; leave "
                             "--omega-h out")
    per = GearScales(instance.params).rpm_per_omega_h
    lo, hi = validate.OMEGA_H_MIN * per, validate.OMEGA_H_MAX * per
    for name, value in (("--start", start), ("--stop", stop)):
        try:
            validate.number(name, value, lo, hi)
        except ParameterError as exc:
            raise ParameterError(f"{exc} rpm (omega_h {validate.OMEGA_H_MIN:g} to "
                                 f"{validate.OMEGA_H_MAX:g} for this gear: "
                                 f"{validate.OMEGA_H_WHY})") from None
    return per, float(start) / per, float(stop) / per


def branch_in_rpm(branch, rpm_per_omega_h: float):
    """A ``Branch`` continued in omega_h with its parameter in pinion rpm: every point's
    value, each special point's location, grid error and uncertainty, the switched branches
    and where one rejoined, times ``rpm_per_omega_h``."""
    import dataclasses

    k = float(rpm_per_omega_h)

    def scaled(x):
        return None if x is None else float(x) * k

    def point(sp):
        return dataclasses.replace(sp, parameter=sp.parameter * k,
                                   grid_error=scaled(sp.grid_error),
                                   uncertainty=scaled(sp.uncertainty))

    return dataclasses.replace(
        branch, parameter_name="rpm", parameter=[p * k for p in branch.parameter],
        special=[point(sp) for sp in branch.special],
        origin=None if branch.origin is None else point(branch.origin),
        switched=[branch_in_rpm(b, k) for b in branch.switched],
        rejoined_at=scaled(branch.rejoined_at))


__all__ = ["branch_in_rpm", "omega_h_at_rpm", "rpm_axis", "wheel_torque"]
