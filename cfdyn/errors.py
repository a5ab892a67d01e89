"""Exceptions that the CLI turns into one clear line: exit status 2 for bad input, 1 for a run
that failed, 130 for an interrupt."""


class CfdynError(Exception):
    """Base of the errors that cfdyn reports to users without a traceback."""


class ParameterError(CfdynError, ValueError):
    """A parameter has a wrong name, type or value; the message names it and what is allowed."""


class GeometryError(ParameterError):
    """The gear geometry cannot mesh (non-convex pitch curve, pressure angle out of range)."""


class IntegrationError(CfdynError, RuntimeError):
    """The integration diverged; carries the status, the step and what was computed before.

    Attributes:
        status: the integrator's status code (``cfdyn.integrate.rk4.STATUS_TEXT``: a
            non-finite state, or ``|delta/b|`` beyond the bound).
        step: the RK4 step counter where it diverged (times ``System.dt``: tau,
            dimensionless); -1 when unknown.
        partial: the ``Record`` up to there (dimensionless, as every record), or None.
    """

    def __init__(self, message: str, status: int = 0, step: int = -1, partial=None):
        super().__init__(message)
        self.status = status
        self.step = step
        self.partial = partial


class RunFailed(CfdynError, RuntimeError):
    """A run that could not give its result (diverged, Newton failed, interrupted): exit 1."""


class ExecutorLost(RunFailed):
    """The executor itself failed (a lost Dask scheduler, a cluster without workers, a broken
    process pool), not a point: the runner saves what is done and names how to resume (exit
    1)."""


class Interrupted(KeyboardInterrupt):
    """Ctrl-C or SIGTERM stopped a computation (``cfdyn.interrupts``): the message says where
    and how to go on, ``partial`` holds what was computed before (never a result).  A
    ``KeyboardInterrupt``, so that no ``except Exception`` turns it into an answer; the CLI
    exits with status 130."""

    def __init__(self, message: str, partial=None, kept: bool = False):
        super().__init__(message)
        self.partial = partial
        self.kept = kept  # the message says where what was computed is kept
