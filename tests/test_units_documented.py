"""Every public name says its units (docs/model.md section 5): each function of
``cfdyn.__all__`` (and each method of ``ModelInstance``) documents every parameter in its
docstring's ``Args:`` section, and a parameter that carries a quantity says the unit of it
(omega_h dimensionless, counts of forcing or mesh periods, states dimensionless, delta over b,
rpm in rev/min, tolerances relative to what); each result object (``Record``, ``System``,
``Orbit``, ``Branch``, ``SpecialPoint``, ``Campaign``) documents every field and public property
in its ``Attributes:`` section, with the unit where it carries a quantity.  The sections are read
with griffe's Google-style parser, the one that renders the API reference (mkdocs.yml)."""

import dataclasses
import inspect
import re

import griffe
import pytest

import cfdyn
from cfdyn.campaign import Campaign
from cfdyn.orbits.branch import Branch, SpecialPoint
from cfdyn.orbits.shooting import Orbit

# name of a parameter or attribute -> what its description must say (a regex)
UNITS = {
    "omega_h": r"dimensionless|omega_n",
    "omega_range": r"omega_h",
    "tau": r"dimensionless|omega_n t",
    "dt": r"\btau\b",
    "forcing_period": r"\btau\b",
    "transient": r"forcing periods?",
    "periods": r"forcing periods?",
    "record": r"forcing periods?",
    "settle": r"forcing periods?",
    "period": r"forcing periods?",
    "max_period": r"forcing periods?",
    "forcing_periods": r"forcing periods?",
    "mesh_per_period": r"mesh periods?",
    "steps_per_mesh": r"mesh period",
    "samples_per_mesh": r"mesh period",
    "samples_per_period": r"forcing period",
    "steps_per_period": r"forcing period",
    "y0": r"dimensionless",
    "state": r"dimensionless",
    "states": r"dimensionless",
    "final_state": r"dimensionless",
    "static_state": r"dimensionless",
    "delta": r"delta/b",
    "ddelta": r"delta/b\)?/dtau",
    "min_delta": r"delta/b",
    "max_delta": r"delta/b",
    "force": r"k_mm b",
    "rpm": r"rev/min",
    "tol": r"relative|in omega_h|in units of",
    "residual": r"units of b",
    "history": r"units of b",
    "bound": r"units of b",
    "scale": r"units of b",
    "multipliers": r"dimensionless",
    "monodromy": r"dimensionless",
    "spectral_radius": r"dimensionless",
    "slope": r"delta/b",
    "parameter": r"unit",
    "param": r"unit",
    "values": r"unit",
    "start": r"unit",
    "stop": r"unit",
    "by": r"unit",
    "x": r"unit|dimensionless",
    "y": r"unit",
    "axis": r"unit",
    "axis2": r"unit",
    "rejoined_at": r"unit",
    "params": r"SI|dimensionless",
    "options": r"forcing periods|mesh period|unit",
}
# what a function's Returns section must say of the result it returns
RETURNS = {
    "simulate": [r"delta/b", r"k_mm b", r"dimensionless time"],
    "classify": [r"forcing period", r"rev/min", r"delta/b"],
    "poincare": [r"dimensionless time", r"delta/b"],
    "spectrum": [r"mesh orders", r"Hz"],
    "lyapunov": [r"per unit tau", r"per forcing period"],
    "limit": [r"omega_h", r"rev/min"],
    "periodic_orbit": [r"dimensionless", r"delta/b"],
    "continuation": [r"dimensionless", r"delta/b"],
    "limit_curves": [r"omega_h", r"rev/min"],
    "fold_curves": [r"omega_h", r"dimensionless"],
    "open_campaign": [r"forcing periods", r"delta/b", r"rev/min"],
    "regime_map": [r"delta/b", r"rev/min"],
}
RESULTS = {"Record": cfdyn.Record, "System": cfdyn.System, "Orbit": Orbit, "Branch": Branch,
           "SpecialPoint": SpecialPoint, "Campaign": Campaign,
           "ModelInstance": cfdyn.ModelInstance}


def _sections(obj) -> dict:
    doc = inspect.getdoc(obj)
    assert doc, f"{obj.__qualname__} has no docstring"
    parsed = griffe.Docstring(doc).parse("google", warn_missing_types=False,
                                         returns_named_value=False)
    out = {}
    for s in parsed:
        if s.kind.value in ("parameters", "attributes"):
            out[s.kind.value] = {p.name.lstrip("*"): p.description for p in s.value}
        elif s.kind.value == "returns":
            out["returns"] = " ".join(f"{p.annotation or ''} {p.description}" for p in s.value)
    return out


def _flat(text: str) -> str:
    return re.sub(r"\s+", " ", text)


def _functions():
    for name in cfdyn.__all__:
        obj = getattr(cfdyn, name)
        if inspect.isfunction(obj):
            yield name, obj
    for meth in ("at", "with_values"):
        yield f"ModelInstance.{meth}", getattr(cfdyn.ModelInstance, meth)


@pytest.mark.parametrize("name, func", list(_functions()), ids=lambda v: v if isinstance(v, str)
                         else "")
def test_each_public_function_documents_every_parameter_with_its_unit(name, func):
    params = [p.name for p in inspect.signature(func).parameters.values() if p.name != "self"]
    documented = _sections(func).get("parameters", {})
    missing = [p for p in params if p not in documented]
    assert not missing, f"{name}: parameters without a line in Args: {missing}"
    wrong = [f"{p}: {documented[p]!r} does not say /{UNITS[p]}/" for p in params
             if p in UNITS and not re.search(UNITS[p], _flat(documented[p]))]
    assert not wrong, f"{name}: " + "; ".join(wrong)


@pytest.mark.parametrize("name", sorted(RETURNS))
def test_each_public_function_says_the_units_of_what_it_returns(name):
    returns = _flat(_sections(getattr(cfdyn, name)).get("returns", ""))
    assert returns, f"{name}: no Returns section"
    missing = [u for u in RETURNS[name] if not re.search(u, returns)]
    assert not missing, f"{name}: Returns does not say {missing}: {returns!r}"


def test_every_public_function_with_a_result_has_a_returns_section():
    without = [n for n, f in _functions() if n not in ("ModelInstance.with_values",)
               and not _sections(f).get("returns")]
    assert not without, f"no Returns section: {without}"


@pytest.mark.parametrize("name", sorted(RESULTS))
def test_each_result_object_documents_every_field_with_its_unit(name):
    cls = RESULTS[name]
    fields = [f.name for f in dataclasses.fields(cls)]
    props = [n for n, v in vars(cls).items() if isinstance(v, property) and not n.startswith("_")]
    documented = _sections(cls).get("attributes", {})
    missing = [n for n in fields + props if n not in documented]
    assert not missing, f"{name}: fields or properties without a line in Attributes: {missing}"
    wrong = [f"{n}: {documented[n]!r} does not say /{UNITS[n]}/" for n in fields + props
             if n in UNITS and not re.search(UNITS[n], _flat(documented[n]))]
    assert not wrong, f"{name}: " + "; ".join(wrong)


def test_the_public_classes_and_errors_have_docstrings():
    for name in cfdyn.__all__:
        obj = getattr(cfdyn, name)
        if inspect.isclass(obj):
            assert (inspect.getdoc(obj) or "").strip(), f"cfdyn.{name} has no docstring"
    documented = _sections(cfdyn.IntegrationError).get("attributes", {})
    assert {"status", "step", "partial"} <= set(documented), documented
    assert re.search(r"tau", _flat(documented["step"])), documented["step"]


def test_the_unit_check_fails_for_a_docstring_without_units():
    """The check above is not vacuous: a parameter documented without its unit is caught."""

    def f(omega_h, transient=1):
        """X.

        Args:
            omega_h: the frequency.
            transient: how long.
        """

    documented = _sections(f)["parameters"]
    assert not re.search(UNITS["omega_h"], documented["omega_h"])
    assert not re.search(UNITS["transient"], documented["transient"])
