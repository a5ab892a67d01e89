"""cfdyn: nonlinear dynamics of curve-face gear drives (Cai & Lin's model, docs/model.md).

The public surface (docs/api.md), with the same names as the command line::

    model, simulate, classify, poincare, spectrum, lyapunov, sweep, regime_map, limit,
    open_campaign, resume

plus the types they take and return (``ModelInstance``, ``System``, ``Record``, the registry
``REGISTRY``) and the errors (``CfdynError``, ``ParameterError``, ``IntegrationError``).
Figures are in ``cfdyn.plotting``.  The names load on first use, so that ``import cfdyn`` and
``cfdyn --help`` do not pay for numba.
"""

import sys as _sys

if _sys.argv and _sys.argv[0].rsplit("/", 1)[-1] == "cfdyn":
    # the console script is starting: an interrupt before the command line has its own
    # handlers (cfdyn.interrupts) ends here, in one line, with nothing done
    import os as _os
    import signal as _signal

    def _stop_while_starting(signum, frame):
        _os.write(2, b"Error: interrupted while starting: nothing was done\n")
        _os._exit(130)

    for _s in (_signal.SIGINT, _signal.SIGTERM):
        _signal.signal(_s, _stop_while_starting)

from importlib import import_module
from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("cfdyn")
except PackageNotFoundError:  # running from a source tree without installation
    __version__ = "0.0.0+unknown"

_PUBLIC = {
    "model": "api", "ModelInstance": "api", "simulate": "api", "classify": "api",
    "poincare": "api", "spectrum": "api", "lyapunov": "api", "sweep": "api",
    "regime_map": "api", "limit": "api", "open_campaign": "api", "resume": "api",
    "periodic_orbit": "api", "continuation": "api", "limit_curves": "api",
    "fold_curves": "api", "attractors": "api", "resume_attractors": "api",
    "physical_quantities": "api", "compare": "api", "fit": "api", "read_signal": "rig.signals",
    "tolerance_study": "api",
    "REGISTRY": "models", "System": "models", "Record": "response",
    "CfdynError": "errors", "ParameterError": "errors", "IntegrationError": "errors",
}
__all__ = ["__version__", *_PUBLIC]


def __getattr__(name):
    if name in _PUBLIC:
        value = getattr(import_module(f".{_PUBLIC[name]}", __name__), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'cfdyn' has no attribute {name!r}")


def __dir__():
    return sorted(__all__)
