"""Periodic orbits: shooting on the stroboscopic map with the monodromy matrix, and their
Floquet multipliers (``shooting``)."""
