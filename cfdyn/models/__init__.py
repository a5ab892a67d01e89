"""The models of cfdyn; see ``base.py`` for the contract every model fulfils."""

from __future__ import annotations

from types import ModuleType

from ..params import make_params, unknown_name_error
from . import bending_torsion, sdof, torsional
from .base import System
from .reference_systems import duffing, lorenz, mathieu

MODELS: dict[str, ModuleType] = {
    bending_torsion.NAME: bending_torsion,
    torsional.NAME: torsional,
    sdof.NAME: sdof,
    duffing.NAME: duffing,
    lorenz.NAME: lorenz,
    mathieu.NAME: mathieu,
}
GEAR_MODELS = (bending_torsion.NAME, torsional.NAME)
DEFAULT_MODEL = bending_torsion.NAME
DEFAULT_OMEGA_H = 0.3


def get_model(name: str) -> ModuleType:
    """The model module called ``name`` (ParameterError with a suggestion if unknown)."""
    try:
        return MODELS[name]
    except KeyError:
        raise unknown_name_error(name, MODELS, what="model") from None


def build_system(model: str = DEFAULT_MODEL, omega_h: float | None = 0.3, values=None,
                 steps_per_mesh=None, params=None) -> System:
    """Validate parameters and bind ``model`` at ``omega_h`` (the usual entry point)."""
    mod = get_model(model)
    if omega_h is None and model in (*GEAR_MODELS, sdof.NAME):
        omega_h = DEFAULT_OMEGA_H
    if params is None:
        params = make_params(model, values)
    return mod.build(params, omega_h, steps_per_mesh)


__all__ = ["DEFAULT_MODEL", "GEAR_MODELS", "MODELS", "System", "build_system", "get_model"]
