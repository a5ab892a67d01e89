"""Exceptions that the CLI turns into one clear line and exit status 2."""


class CfdynError(Exception):
    """Base of the errors that cfdyn reports to users without a traceback."""


class ParameterError(CfdynError, ValueError):
    """A parameter has a wrong name, type or value; the message names it and what is allowed."""


class GeometryError(ParameterError):
    """The gear geometry cannot mesh (non-convex pitch curve, pressure angle out of range)."""


class IntegrationError(CfdynError, RuntimeError):
    """The integration diverged; carries the status, the step and what was computed before."""

    def __init__(self, message: str, status: int = 0, step: int = -1, partial=None):
        super().__init__(message)
        self.status = status
        self.step = step
        self.partial = partial


class RunFailed(CfdynError, RuntimeError):
    """A run that could not give its result (diverged, Newton failed, interrupted): exit 1."""


class Interrupted(CfdynError):
    """Ctrl-C or SIGTERM: what was computed is saved; the message says how to go on (exit 130)."""
