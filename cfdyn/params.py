"""Typed, validated parameter sets of the three models.

Defaults are the paper's Table 1 plus the assumptions of docs/model.md section 6 (marked
``assumption=True``: every display of parameters labels them).  Values are SI, except
``alpha_u`` in degrees; for ``sdof`` every quantity is dimensionless (length unit: the half
backlash b, time unit: 1/omega_n).

A parameter set is built from defaults, then a TOML file (``--config``), then ``name=value``
overrides (``--set``), and is validated once, here, at the boundary: kernels assume clean input.
"""

from __future__ import annotations

import dataclasses
import difflib
import functools
import math
import tomllib
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from .errors import ParameterError
from .validate import shown

MAX_MAGNITUDE = 1e15  # |value| of any numeric parameter: beyond it derived quantities overflow


@dataclass(frozen=True)
class Spec:
    """What a parameter is: type, unit, admissible range and whether the value is assumed."""

    kind: type  # float, int, str, bool or tuple (a tuple of floats)
    unit: str
    doc: str
    lo: float | None = None
    hi: float | None = None
    lo_open: bool = False
    hi_open: bool = False
    choices: tuple[str, ...] | None = None
    assumption: bool = False

    def allowed(self) -> str:
        if self.choices:
            return "one of " + ", ".join(self.choices)
        if self.kind is bool:
            return "true or false"
        if self.lo is None and self.hi is None:
            return "any finite number" if self.kind is not tuple else "a list of finite numbers"
        lo = "" if self.lo is None else f"{self.lo:g} {'<' if self.lo_open else '<='} "
        hi = "" if self.hi is None else f" {'<' if self.hi_open else '<='} {self.hi:g}"
        what = "an integer" if self.kind is int else "a number"
        return f"{what} with {lo}x{hi}" if (lo or hi) else what


def _p(default, kind, unit, doc, **kw):
    return field(default=default, metadata={"spec": Spec(kind, unit, doc, **kw)})


def _positive(default, unit, doc, **kw):
    return _p(default, float, unit, doc, lo=0.0, lo_open=True, **kw)


def _nonneg(default, unit, doc, **kw):
    return _p(default, float, unit, doc, lo=0.0, **kw)


@functools.lru_cache(maxsize=512)
def _geometry_problems(module, z1, z2, n1, k, alpha_u) -> tuple[str, ...]:
    """Convexity and pressure-angle problems of a pitch curve (cached: every build of a system
    checks its parameters again, and a sweep builds many)."""
    from .geometry import PitchGeometry  # local: geometry imports nothing from here

    return tuple(PitchGeometry(module, z1, z2, n1, k, math.radians(alpha_u)).problems())


@dataclass(frozen=True)
class GearParams:
    """Parameters of the gear models ``bending-torsion`` and ``torsional`` (SI units)."""

    module: float = _positive(4e-3, "m", "module m (Table 1)")
    z1: int = _p(18, int, "1", "pinion teeth (Table 1)", lo=1)
    z2: int = _p(36, int, "1", "wheel teeth (Table 1)", lo=1)
    n1: int = _p(1, int, "1", "order of the non-cylindrical pinion", lo=1, assumption=True)
    k: float = _p(0.1, float, "1", "eccentricity of the pitch curve", lo=0.0, hi=1.0,
                  hi_open=True, assumption=True)
    alpha_u: float = _p(20.0, float, "deg", "pressure angle of the gear shaper", lo=0.0,
                        hi=90.0, lo_open=True, hi_open=True, assumption=True)
    b: float = _positive(5e-5, "m", "half backlash (length unit of the model)", assumption=True)
    e0: float = _p(0.0, float, "m", "mean static transmission error", assumption=True)
    e_r: float = _nonneg(5e-6, "m", "amplitude of the static transmission error",
                         assumption=True)
    phi_e: float = _p(0.0, float, "rad", "phase of the static transmission error",
                      assumption=True)
    eps_mm: float = _p(1.6, float, "1", "mean contact ratio", lo=1.0, assumption=True)
    eps_amp: tuple = _p((), tuple, "1", "contact-ratio harmonics eps_i (Eq. 28), comma list",
                        assumption=True)
    eps_phase: tuple = _p((), tuple, "rad", "phases sigma_i of the contact-ratio harmonics",
                          assumption=True)
    n_harmonics: int = _p(5, int, "1", "terms N of the mesh-stiffness series (Eq. 26)", lo=0,
                          hi=50, assumption=True)
    stiffness_wave: str = _p("series", str, "-", "mesh stiffness: N-term series or the exact "
                             "rectangular wave", choices=("series", "rectangular"))
    mesh_phase: str = _p("uniform", str, "-", "mesh phase Omega_h t (uniform) or teeth evenly "
                         "spaced along the pitch curve (arc-length)",
                         choices=("uniform", "arc-length"))
    T2: float = _p(700.0, float, "N m", "load torque on the wheel (Table 1)")
    m1: float = _positive(0.515, "kg", "pinion mass (Table 1)")
    m2: float = _positive(1.673, "kg", "wheel mass (Table 1)")
    I1: float = _positive(3.5e-4, "kg m^2", "pinion moment of inertia (Table 1)")
    I2: float = _positive(8.1e-3, "kg m^2", "wheel moment of inertia (Table 1)")
    k_mm: float = _positive(8.1e8, "N/m", "mean mesh stiffness (Table 1)")
    c_m: float = _nonneg(2.5e3, "N s/m", "mesh damping (Table 1)")
    k_x1: float = _positive(7.41e8, "N/m", "pinion support stiffness, tangential (Table 1)")
    k_y1: float = _positive(6.48e8, "N/m", "pinion support stiffness, radial (Table 1)")
    k_x2: float = _positive(1.2e9, "N/m", "wheel support stiffness, tangential (Table 1)")
    k_y2: float = _positive(1.13e9, "N/m", "wheel support stiffness, axial (Table 1)")
    c_x1: float = _nonneg(2.26e3, "N s/m", "pinion support damping, tangential (Table 1)")
    c_y1: float = _nonneg(2.11e3, "N s/m", "pinion support damping, radial (Table 1)")
    c_x2: float = _nonneg(1.6e4, "N s/m", "wheel support damping, tangential (Table 1)")
    c_y2: float = _nonneg(1.55e4, "N s/m", "wheel support damping, axial (Table 1)")
    c_scale: float = _nonneg(1.0, "1", "damping scale factor: multiplies c_m and the support "
                             "dampings c_x1 c_y1 c_x2 c_y2 together (damping known only to a "
                             "factor)", hi=1e3)
    allow_invalid_geometry: bool = _p(False, bool, "-", "run a non-convex pitch curve or a "
                                      "pressure angle outside (0, 90) deg anyway (warned)")

    def damping(self, name: str) -> float:
        """The damping coefficient ``name`` (c_m, c_x1, c_y1, c_x2 or c_y2) [N s/m] as the
        model uses it: the stated value times ``c_scale``."""
        return getattr(self, name) * self.c_scale

    def check(self) -> list[str]:
        """Cross-parameter checks; raises ParameterError, returns the warnings that remain."""
        if (self.n1 * self.z2) % self.z1 != 0:
            raise ParameterError(
                f"parameter 'z2' = {self.z2} is inconsistent with z1 = {self.z1} and "
                f"n1 = {self.n1}: n2 = n1*z2/z1 = {self.n1 * self.z2 / self.z1:g} must be a "
                "whole number"
            )
        if len(self.eps_amp) != len(self.eps_phase):
            raise ParameterError(
                f"parameter 'eps_phase' has {len(self.eps_phase)} values but eps_amp has "
                f"{len(self.eps_amp)}: give one phase per contact-ratio harmonic"
            )
        if self.eps_mm - sum(abs(x) for x in self.eps_amp) < 1.0:
            raise ParameterError(
                f"parameter 'eps_amp' = {','.join(f'{x:g}' for x in self.eps_amp)} lets the "
                f"contact ratio drop below 1 (eps_mm = {self.eps_mm:g}): allowed is "
                "eps_mm - sum|eps_i| >= 1"
            )
        problems = _geometry_problems(self.module, self.z1, self.z2, self.n1, self.k,
                                      self.alpha_u)
        if problems and not self.allow_invalid_geometry:
            from .errors import GeometryError

            raise GeometryError(
                "invalid geometry: " + "; ".join(problems)
                + " (set allow_invalid_geometry=true to run it anyway)"
            )
        return [f"WARNING (allow_invalid_geometry): {p}" for p in problems]


@dataclass(frozen=True)
class SdofParams:
    """The classic dimensionless single-DOF gear pair with backlash (unit half gap).

    ``delta'' + 2 zeta delta' + kbar(tau) f(delta) = F_m + F_a cos(omega_h tau) - e''(tau)``,
    ``e = e_r cos(omega_h tau + phi_e)``, ``kbar = 1 + sum_i kappa_i cos(i omega_h tau - psi_i)``.
    """

    zeta: float = _nonneg(0.05, "1", "damping ratio", assumption=True)
    F_m: float = _p(0.1, float, "1", "mean force (in k_mm b)", assumption=True)
    F_a: float = _p(0.0, float, "1", "external harmonic force amplitude", assumption=True)
    e_r: float = _nonneg(0.1, "1", "transmission-error amplitude (in b)", assumption=True)
    phi_e: float = _p(0.0, float, "rad", "transmission-error phase", assumption=True)
    kappa: tuple = _p((0.2,), tuple, "1", "stiffness harmonic amplitudes kappa_i, comma list",
                      assumption=True)
    psi: tuple = _p((0.0,), tuple, "rad", "stiffness harmonic phases psi_i, comma list",
                    assumption=True)

    def check(self) -> list[str]:
        if sum(abs(x) for x in self.kappa) >= 1.0:
            raise ParameterError(
                f"parameter 'kappa' = {','.join(f'{x:g}' for x in self.kappa)} makes the "
                "stiffness negative: allowed is sum|kappa_i| < 1"
            )
        if len(self.kappa) != len(self.psi):
            raise ParameterError(
                f"parameter 'psi' has {len(self.psi)} values but kappa has {len(self.kappa)}: "
                "give one phase per stiffness harmonic"
            )
        return []


@dataclass(frozen=True)
class DuffingParams:
    """Forced Duffing oscillator ``x'' + delta x' + alpha x + beta x^3 = gamma cos(omega t)``.

    Defaults: the double-well chaotic case delta = 0.3, alpha = -1, beta = 1, gamma = 0.5,
    omega = 1.2 (Guckenheimer & Holmes, section 2.2).
    """

    delta: float = _nonneg(0.3, "1", "damping")
    alpha: float = _p(-1.0, float, "1", "linear stiffness")
    beta: float = _p(1.0, float, "1", "cubic stiffness")
    gamma: float = _p(0.5, float, "1", "forcing amplitude")
    omega: float = _positive(1.2, "1", "forcing frequency")

    def check(self) -> list[str]:
        return []


@dataclass(frozen=True)
class LorenzParams:
    """Lorenz system ``x' = sigma (y - x)``, ``y' = x (rho - z) - y``, ``z' = x y - beta z``."""

    sigma: float = _p(10.0, float, "1", "Prandtl number")
    rho: float = _p(28.0, float, "1", "Rayleigh number")
    beta: float = _p(8.0 / 3.0, float, "1", "geometric factor")

    def check(self) -> list[str]:
        return []


@dataclass(frozen=True)
class MathieuParams:
    """Damped Mathieu equation ``x'' + 2 zeta x' + (1 + eps cos(omega t)) x = 0``."""

    zeta: float = _nonneg(0.05, "1", "damping ratio")
    eps: float = _p(0.1, float, "1", "parametric modulation depth")
    omega: float = _positive(2.0, "1", "modulation frequency")

    def check(self) -> list[str]:
        return []


PARAM_CLASSES: dict[str, type] = {
    "bending-torsion": GearParams,
    "torsional": GearParams,
    "sdof": SdofParams,
    "duffing": DuffingParams,
    "lorenz": LorenzParams,
    "mathieu": MathieuParams,
}


def specs(cls: type) -> dict[str, Spec]:
    """Name -> Spec of a parameter class."""
    return {f.name: f.metadata["spec"] for f in dataclasses.fields(cls)}


def _coerce(name: str, spec: Spec, value: Any):
    """Convert a TOML or command-line value to the parameter's type, or raise ParameterError."""
    text = value if isinstance(value, str) else None

    def bad(what: str):
        return ParameterError(
            f"parameter '{name}' = {value if isinstance(value, str) else shown(value)} is {what}: "
            f"allowed is {spec.allowed()}"
        )

    if spec.kind is bool:
        if isinstance(value, bool):
            return value
        if text is not None and text.strip().lower() in ("true", "1", "yes", "on"):
            return True
        if text is not None and text.strip().lower() in ("false", "0", "no", "off"):
            return False
        raise bad("not a boolean")
    if spec.kind is str:
        if not isinstance(value, str) or (spec.choices and value not in spec.choices):
            raise bad("not allowed")
        return value
    if spec.kind is tuple:
        if text is not None:
            items = [s for s in text.replace(" ", "").split(",") if s]
        elif isinstance(value, (list, tuple)):
            items = list(value)
        elif isinstance(value, (int, float)) and not isinstance(value, bool):
            items = [value]
        else:
            raise bad("not a list of numbers")
        try:
            out = tuple(float(x) for x in items)
        except (TypeError, ValueError, OverflowError):
            raise bad("not a list of numbers") from None
        if not all(math.isfinite(x) for x in out):
            raise bad("not finite")
        if any(abs(x) > MAX_MAGNITUDE for x in out) or len(out) > 50:
            raise ParameterError(f"parameter '{name}' = {value} is out of range: allowed are at "
                                 f"most 50 numbers with |x| <= {MAX_MAGNITUDE:g}")
        return out
    if spec.kind is int:
        if isinstance(value, bool):
            raise bad("not an integer")
        if isinstance(value, int):
            out = value
        else:
            try:
                f = float(value)
            except (TypeError, ValueError, OverflowError):
                raise bad("not an integer") from None
            if not math.isfinite(f) or f != int(f):
                raise bad("not an integer")
            out = int(f)
    else:
        if isinstance(value, bool):
            raise bad("not a number")
        try:
            out = float(value)
        except OverflowError:
            raise bad("out of range") from None
        except (TypeError, ValueError):
            raise bad("not a number") from None
        if not math.isfinite(out):
            raise bad("not finite")
    if abs(out) > MAX_MAGNITUDE:
        text = value if isinstance(value, str) else shown(value)
        raise ParameterError(f"parameter '{name}' = {text} is out of range: allowed is "
                             f"{spec.allowed()} with |x| <= {MAX_MAGNITUDE:g} (larger values "
                             "overflow the derived quantities)")
    if spec.lo is not None and (out < spec.lo or (spec.lo_open and out == spec.lo)):
        raise bad("out of range")
    if spec.hi is not None and (out > spec.hi or (spec.hi_open and out == spec.hi)):
        raise bad("out of range")
    return out


def numeric_parameter(params_class: type, name: str, also: tuple[str, ...] = ()) -> str:
    """``name`` if it is a real-valued parameter of ``params_class`` (one that continuation can
    follow) or one of ``also``; otherwise the unknown-name error listing those that are."""
    sp = specs(params_class)
    if name in also or (name in sp and sp[name].kind is float):
        return name
    numeric = [k for k, v in sp.items() if v.kind is float]
    raise unknown_name_error(name, [*also, *numeric], what="parameter")


def unknown_name_error(name: str, valid: Iterable[str], what: str = "parameter") -> ParameterError:
    """A ParameterError for an unknown name that suggests the closest valid one."""
    valid = sorted(valid)
    close = difflib.get_close_matches(name, valid, n=1, cutoff=0.5)
    hint = f"; did you mean '{close[0]}'?" if close else ""
    return ParameterError(
        f"unknown {what} '{name}'{hint} (valid: {', '.join(valid)})"
    )


def wheel_torque(T1: float, z1: int, z2: int) -> float:
    """``T2 = T1 z2 / z1`` [N m]: the wheel torque that balances a mean pinion torque T1 (the
    mean speed ratio over a pinion turn, docs/model.md section 5)."""
    return T1 * z2 / z1


def _torque_on_the_wheel(sp, values: dict, base: dict) -> dict:
    """``T1`` (the pinion's mean torque, N m) given instead of ``T2``: ``T2 = T1 z2 / z1``
    (``wheel_torque``, the mean ratio over a pinion turn), z1 and z2 as given or as in
    ``base`` (the defaults, or the parameter set changed)."""
    if "T1" not in values or "T2" not in sp:
        return values
    T1 = values.pop("T1")
    if "T2" in values:
        raise ParameterError(f"parameter 'T1' = {T1} conflicts with T2 = {values['T2']}: give "
                             "the load once (T2 = T1 z2 / z1)")
    T1 = _coerce("T1", sp["T2"], T1)  # the checks of a torque
    z1, z2 = (_coerce(z, sp[z], values.get(z, base[z])) for z in ("z1", "z2"))
    return {**values, "T2": wheel_torque(T1, z1, z2)}


def make_params(model: str, values: Mapping[str, Any] | None = None):
    """Build and validate the parameter set of ``model`` from defaults plus ``values``."""
    if model not in PARAM_CLASSES:
        raise unknown_name_error(model, PARAM_CLASSES, what="model")
    cls = PARAM_CLASSES[model]
    sp = specs(cls)
    clean = {}
    values = _torque_on_the_wheel(sp, dict(values or {}),
                                  {f.name: f.default for f in dataclasses.fields(cls)})
    for name, value in values.items():
        if name not in sp:
            raise unknown_name_error(name, sp)
        clean[name] = _coerce(name, sp[name], value)
    params = cls(**clean)
    params.check()
    return params


def parameter_label(model: str, name: str) -> tuple[str, str]:
    """(CF ``long_name``, UDUNITS ``units``) of a sweep or continuation parameter of
    ``model``: omega_h (dimensionless), or a parameter with its description and unit from
    the table above."""
    from .io.netcdf import cf_units

    if name == "omega_h":
        return ("dimensionless mesh frequency omega_h = omega_m / omega_n", "1")
    if name == "rpm":
        return ("pinion speed", "rpm")
    if name == "sample":
        return ("number of the tolerance sample (cfdyn.sampling)", "1")
    spec = specs(PARAM_CLASSES[model]).get(name) if model in PARAM_CLASSES else None
    if spec is None:
        return (name, "1")
    return (f"{name}: {spec.doc}", cf_units(spec.unit))


def changed_values(model: str, values) -> str:
    """The parameter values of ``model`` that differ from its defaults, as
    ``"name=value, ..."`` (``"defaults"`` where none does), for the short reprs of results:
    ``values`` a parameter set or a dict of names to values."""
    defaults = as_dict(PARAM_CLASSES[model]())
    given = as_dict(values) if dataclasses.is_dataclass(values) else dict(values)
    out = [f"{k}={v:g}" if isinstance(v, float) else f"{k}={v}"
           for k, v in given.items() if k in defaults and defaults[k] != v]
    return ", ".join(out) if out else "defaults"


def replace(params, **changes):
    """A validated copy of ``params`` with some values changed (used by sweeps)."""
    sp = specs(type(params))
    changes = _torque_on_the_wheel(sp, changes, dataclasses.asdict(params))
    for name, value in changes.items():
        if name not in sp:
            raise unknown_name_error(name, sp)
        changes[name] = _coerce(name, sp[name], value)
    new = dataclasses.replace(params, **changes)
    new.check()
    return new


def parse_assignments(items: Iterable[str]) -> dict[str, str]:
    """Parse ``name=value`` strings (the CLI's repeatable ``--set``)."""
    out = {}
    for item in items:
        if "=" not in item:
            raise ParameterError(
                f"option '--set' = {item!r} is not of the form name=value"
            )
        name, value = (t.strip() for t in item.split("=", 1))
        if not name:
            raise ParameterError(f"option '--set' = {item!r} has no parameter name before '='")
        if name in out:
            raise ParameterError(f"option '--set' gives '{name}' twice ({out[name]} and "
                                 f"{value}): give each parameter once")
        out[name] = value
    return out


def load_toml(path: str | Path) -> dict[str, Any]:
    """Read parameter values from a TOML file: top-level keys or a ``[params]`` table."""
    p = Path(path)
    try:
        data = tomllib.loads(p.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise ParameterError(f"option '--config' = '{p}': no such file") from None
    except (IsADirectoryError, UnicodeDecodeError):
        raise ParameterError(f"option '--config' = '{p}' is not a TOML text file") from None
    except OSError as exc:
        raise ParameterError(f"option '--config' = '{p}' cannot be read: {exc.strerror}") \
            from None
    except tomllib.TOMLDecodeError as exc:
        raise ParameterError(f"option '--config' = '{p}' is not valid TOML: "
                             f"{' '.join(str(exc).split())}") from None
    if "params" in data and isinstance(data["params"], dict):
        data = data["params"]
    return dict(data)


def as_dict(params) -> dict[str, Any]:
    """Parameter values as a plain dict (tuples as lists), for JSON and HDF5 attributes."""
    out = {}
    for f in dataclasses.fields(params):
        v = getattr(params, f.name)
        out[f.name] = list(v) if isinstance(v, tuple) else v
    return out


def assumed_names(params) -> list[str]:
    """Names of the parameters whose values are assumptions (not from the paper)."""
    return [n for n, s in specs(type(params)).items() if s.assumption]
