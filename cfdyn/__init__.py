"""cfdyn: nonlinear dynamics of curve-face gear drives (Cai & Lin's model, MODEL.md)."""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("cfdyn")
except PackageNotFoundError:  # running from a source tree without installation
    __version__ = "0.0.0+unknown"
