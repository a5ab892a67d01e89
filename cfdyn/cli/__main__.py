"""``python -m cfdyn.cli``."""

from . import main

main()
