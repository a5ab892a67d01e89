"""cfdyn: nonlinear dynamics of curve-face gear drives (Cai & Lin's model, MODEL.md)."""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("cfdyn")
except PackageNotFoundError:  # running from a source tree without installation
    __version__ = "0.0.0+unknown"


def open_campaign(path):
    """Read a campaign's HDF5 file back (see ``cfdyn.campaign.open_campaign``)."""
    from .campaign import open_campaign as _open

    return _open(path)
