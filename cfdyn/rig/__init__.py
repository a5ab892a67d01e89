"""Measured signals from a test rig: readers, order tracking and averaging, and the comparison
with the model (issue 26; docs/validation.md)."""
