"""What every command shares: the command group, the option types, the error contract, the
checks of output paths and worker counts, parameter gathering, JSON and the progress bar.

Errors in the input (a CfdynError) print one line naming the parameter, the value and what is
allowed, and exit with status 2; a diverged integration exits with status 1 after saving what was
computed.  Heavy modules (numba, matplotlib, h5py) are imported inside the commands so that
``cfdyn --help`` and ``cfdyn info`` start quickly.
"""

from __future__ import annotations

import functools
import json
import sys
from pathlib import Path
from typing import Annotated

import typer
from typer.core import TyperGroup

from .. import interrupts
from ..errors import CfdynError, IntegrationError
from ..interrupts import terminate_as_interrupt

try:  # typer >= 0.25 carries its own copy of click
    from typer._click import exceptions as _click_exc
except ImportError:  # pragma: no cover - older typer on click
    from click import exceptions as _click_exc

INTERRUPTED = 130


class OneLineGroup(TyperGroup):
    """The command group: usage errors (a wrong type, an unknown option) as one line and exit
    status 2, like every other input error, instead of click's boxed usage message."""

    def main(self, args=None, prog_name=None, complete_var=None, standalone_mode=True,
             **extra):
        import os
        import signal
        import threading

        os.environ.setdefault("MPLBACKEND", "Agg")  # the CLI writes files, it never shows
        previous = None
        if threading.current_thread() is threading.main_thread():
            previous = signal.signal(signal.SIGTERM, terminate_as_interrupt)
        _REPORTED["line"] = False
        interrupts.reset()
        try:
            rv = super().main(args=args, prog_name=prog_name, complete_var=complete_var,
                              standalone_mode=False, **extra)
        except _click_exc.NoArgsIsHelpError as exc:
            typer.echo(exc.ctx.get_help())
            rv = 0
        except _click_exc.UsageError as exc:
            msg = " ".join(exc.format_message().split())
            where = f" (cfdyn {exc.ctx.info_name})" if exc.ctx is not None and \
                exc.ctx.parent is not None else ""
            typer.echo(f"Error: {msg}{where}", err=True)
            rv = 2
        except (typer.Abort, KeyboardInterrupt):
            rv = INTERRUPTED
        finally:
            # a process that ends here keeps the handler: a SIGTERM while it exits is no
            # silent kill (rc -15) in the middle of writing a figure or closing a cluster
            if previous is not None and not standalone_mode:
                signal.signal(signal.SIGTERM, previous)
            interrupts.reset()  # an in-process caller (a test) goes on afresh
        if rv == INTERRUPTED and not _REPORTED["line"]:  # stopped while typer parsed the
            # arguments (it turns the interrupt into exit 130 without a word)
            typer.echo("Error: interrupted before the command started: nothing was done",
                       err=True)
        if not standalone_mode:
            return rv
        sys.exit(rv if isinstance(rv, int) else 0)


app = typer.Typer(
    cls=OneLineGroup,
    add_completion=False,
    no_args_is_help=True,
    help="cfdyn: nonlinear dynamics of curve-face gear drives (Cai & Lin's model).",
    pretty_exceptions_enable=False,
    rich_markup_mode=None,  # help shown as written: rich would turn 'a:b:n' into an emoji
)

ModelOpt = Annotated[
    str, typer.Option("--model", "-m", help="bending-torsion (5 DOF, the default), torsional "
                      "or sdof (gear pairs); duffing, lorenz or mathieu (textbook systems).")
]
SetOpt = Annotated[
    list[str] | None,
    typer.Option("--set", "-s", help="Parameter override name=value (repeatable).",
                 metavar="NAME=VALUE"),
]
ConfigOpt = Annotated[
    Path | None, typer.Option("--config", help="TOML file of parameter values.")
]
JsonOpt = Annotated[bool, typer.Option("--json", help="Print one JSON object (SI values).")]
RpmOpt = Annotated[
    float | None,
    typer.Option("--rpm", help="Pinion speed in rpm (rev/min) instead of --omega-h (the gear "
                 "models: omega_h = rpm / rpm_per_omega_h, which cfdyn info prints)."),
]
OmegaOpt = Annotated[
    float | None,
    typer.Option("--omega-h", "-w", help="Dimensionless mesh frequency omega_h (default 0.3; "
                 "the forcing frequency omega for duffing and mathieu)."),
]
TransientOpt = Annotated[int, typer.Option(help="Forcing periods dropped as transient (with "
                                                "--settle: the most).")]
TransientMaxOpt = Annotated[int | None, typer.Option(
    "--transient", show_default=False,
    help="Most forcing periods of transient per point: each ends when settled [default: 400]; "
         "with --fixed-transient all of them run [default: 40] (docs/campaigns.md, \"The "
         "default maximum\").")]
SettleFlagOpt = Annotated[bool, typer.Option(
    "--settle", help="End the transient when the response has settled onto a periodic orbit "
                     "(--transient is then the most; docs/campaigns.md, \"Settled "
                     "transients\").")]
SettleOpt = Annotated[bool, typer.Option(
    "--settle/--fixed-transient",
    help="End each point's transient when its response has settled onto a periodic orbit "
         "(--transient is then the most; stored per point as transient_periods), or always "
         "run it whole.")]
PeriodsOpt = Annotated[int, typer.Option(help="Forcing periods recorded.")]
StepsOpt = Annotated[int | None, typer.Option(
    help="RK4 steps per mesh period (default: max(64, 2 pi/(0.06 omega_h)), see "
         "docs/accuracy.md).")]
PlotOpt = Annotated[Path | None, typer.Option(help="Save the figure (PNG or PDF).")]


_REPORTED = {"line": False}  # whether this command printed its error line


def fail(message: str, code: int) -> None:
    typer.echo(f"Error: {message}", err=True)
    _REPORTED["line"] = True
    raise typer.Exit(code)


def command_name(func) -> str:
    """The command as typed (``continue``, ``map``, ``campaign resume``), for messages."""
    import click

    ctx = click.get_current_context(silent=True)
    if ctx is not None and ctx.command_path:  # "cfdyn campaign resume" -> "campaign resume"
        return ctx.command_path.partition(" ")[2] or ctx.command_path
    return func.__name__.replace("_", " ")


def interrupted_line(name: str, exc) -> str:
    """The line of an interrupt (``cfdyn.errors.Interrupted``): where it stopped, and where
    what was computed is kept or that nothing is (never a result)."""
    text = str(exc) or "interrupted"
    if not text.startswith(name + ":") and "cfdyn campaign resume" not in text:
        text = f"{name}: {text}"
    if not getattr(exc, "kept", False):
        text += "; no result is given and nothing was written (run it again)"
    return text


def reports_errors(func):
    """Every way a command can end, as one line: CfdynError (bad input) exit 2, a failed run
    (IntegrationError, RunFailed) exit 1, an interrupt 130 with how to resume, and anything
    unexpected exit 1 naming the command, never a traceback.  Numerical warnings are errors
    inside commands: a result that silently overflowed is not a result."""

    @functools.wraps(func)
    def wrapper(*args, **kwargs):
        import warnings

        from ..errors import Interrupted, RunFailed

        try:
            interrupts.check()  # one that typer's argument parsing swallowed
            with warnings.catch_warnings():
                warnings.simplefilter("error")
                warnings.filterwarnings("ignore", category=DeprecationWarning)
                warnings.filterwarnings("ignore", category=PendingDeprecationWarning)
                # an unclosed file is no numerical result; one left by an interrupt inside
                # open() (an import, a journal) would become an "Exception ignored" report
                warnings.filterwarnings("ignore", category=ResourceWarning)
                try:
                    return func(*args, **kwargs)
                finally:
                    close_cluster()
        except Interrupted as exc:
            fail(interrupted_line(command_name(func), exc), INTERRUPTED)
        except (IntegrationError, RunFailed) as exc:
            fail(str(exc), 1)
        except CfdynError as exc:
            fail(str(exc), 2)
        except KeyboardInterrupt:
            fail(f"{command_name(func)}: interrupted before it finished: no result is given "
                 "(run it again)", INTERRUPTED)
        except (typer.Exit, _click_exc.ClickException, typer.Abort):
            raise
        except (ArithmeticError, RuntimeWarning) as exc:
            fail(f"{command_name(func)}: the values given overflow ({exc}): "
                  "allowed are magnitudes whose products stay finite", 2)
        except MemoryError:
            fail(f"{command_name(func)}: out of memory; ask for a smaller run", 1)
        except BrokenPipeError:  # the reader closed the pipe (`| head`): stop quietly, as a
            import os  # Unix tool stopped by SIGPIPE does (status 128 + 13)
            import sys

            os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
            raise SystemExit(141) from None
        except Exception as exc:  # a defect: say where, in one line, and keep the exit status
            fail(f"{command_name(func)} failed unexpectedly: "
                  f"{type(exc).__name__}: {' '.join(str(exc).split())[:300]} (a cfdyn defect: "
                  "please report it with the command line)", 1)

    return wrapper


def plot_path(plot, name: str = "--plot"):
    """``--plot``: checked before any work (a figure format matplotlib writes, a writable
    place, a file that does not exist yet), and the CLI draws without a display."""
    if plot is None:
        return None
    from .. import validate

    return validate.new_file(name, plot, validate.PLOT_SUFFIXES)


def data_path(out, resume: bool = False):
    """``--out``: a new HDF5 file that can be written, checked before any work (``resume``: a
    campaign file, whose message names `cfdyn campaign resume`)."""
    if out is None:
        return None
    from .. import validate

    p = validate.output_path("--out", out, validate.DATA_SUFFIXES)
    return validate.not_existing("--out", p) if resume else validate.new_file(
        "--out", p, validate.DATA_SUFFIXES)


def derived_figure(plot, data, scratch: bool = False):
    """The figure of a command that writes ``data``: ``--plot`` when given, else ``data`` with
    .png, checked like ``--plot`` before any work, unless the data file is the command's
    default scratch output (``scratch``), whose figure is replaced with it."""
    if plot is not None:
        return plot
    from .. import validate

    derived = Path(data).with_suffix(".png")
    if scratch:
        return validate.output_path("--plot", derived, validate.PLOT_SUFFIXES)
    return validate.new_file("--plot", derived, validate.PLOT_SUFFIXES,
                             remedy="remove it or give --plot")


def write_new(path, write, name: str = "--out") -> None:
    """``write`` a new file at ``path`` without ever replacing one: the file is written
    whole beside it and then linked into place, which fails if ``path`` exists by then
    (another run made it, a campaign being written included).  An interrupt while it is
    written waits until it is complete; the line then says the file is there."""
    import os
    import tempfile

    from .. import validate
    from ..campaign.lock import WriterLock, lock_path
    from ..errors import Interrupted, ParameterError

    path = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=path.suffix, dir=path.parent)
    os.close(fd)
    try:
        with interrupts.deferred():
            validate.new_file(name, path, (path.suffix.lower(),))
            if lock_path(path).exists():  # a campaign run's lock: refused while it is held
                with WriterLock(path):
                    pass
            write(Path(tmp))
            try:
                os.link(tmp, path)
            except FileExistsError:
                raise ParameterError(f"option '{name}' = {path} exists: "
                                     f"{validate.NO_OVERWRITE}; another run made it while this "
                                     "one computed") from None
            except OSError:  # a file system without hard links: the check above must do
                os.replace(tmp, path)
    except KeyboardInterrupt:
        raise Interrupted(f"interrupted; {path} was written before it stopped and is complete",
                          kept=True) from None
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


def check_workers(workers):
    if workers is None:
        return None
    from .. import validate

    return validate.integer("--workers", workers, 1, 1024, "workers")


def gather_values(config: Path | None, assignments: list[str] | None) -> dict:
    from ..params import load_toml, parse_assignments

    values = load_toml(config) if config is not None else {}
    values.update(parse_assignments(assignments or []))
    return values


def print_json(obj: dict) -> None:
    from ..studies import finite_json

    typer.echo(json.dumps(finite_json(obj), indent=2))


def version_callback(value: bool):
    if value:
        from .. import __version__

        typer.echo(f"cfdyn {__version__}")
        raise typer.Exit()


@app.callback()
def _main(
    version: Annotated[
        bool | None,
        typer.Option("--version", callback=version_callback, is_eager=True,
                     help="Print the version and exit."),
    ] = None,
):
    """cfdyn: simulate a curve-face gear pair, sweep its speed, find the reverse-contact limit."""


campaign_app = typer.Typer(help="Run, inspect and resume campaigns stored in HDF5.",
                           no_args_is_help=True, rich_markup_mode=None)
app.add_typer(campaign_app, name="campaign")

QuietOpt = Annotated[bool, typer.Option("--quiet", "-q", help="No progress bar.")]
QuietLinesOpt = Annotated[bool, typer.Option(
    "--quiet", "-q", help="Print no result lines, only warnings (to stderr) and errors; the "
                          "files asked for are still written and --json still prints.")]


class ResultLines:
    """What a single-point command prints: its result lines unless ``--quiet``; warnings
    always (on stderr when quiet, so that a quiet run's stdout stays empty)."""

    def __init__(self, quiet: bool):
        self.quiet = quiet

    def __call__(self, text: str) -> None:
        if not self.quiet:
            typer.echo(text)

    def warning(self, text: str) -> None:
        typer.echo(text, err=self.quiet)
WorkersOpt = Annotated[int | None, typer.Option(help="Workers: threads of this process for "
                                                     "a sweep's points, processes for limit "
                                                     "searches (default: all cores, at most "
                                                     "one per branch).")]
SegmentsOpt = Annotated[int, typer.Option(
    help="Split each continued branch into N segments that run in parallel, each started "
         "from rest; every seam is checked and a segment whose start settled onto another "
         "attractor is recomputed from the carried state (docs/campaigns.md).")]


def progress_bar(quiet: bool):
    """A rich progress callback on a terminal, else None."""
    if quiet or not sys.stderr.isatty():
        return None, None
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        Progress,
        TextColumn,
        TimeElapsedColumn,
        TimeRemainingColumn,
    )

    prog = Progress(TextColumn("points"), BarColumn(), MofNCompleteColumn(),
                    TextColumn("{task.fields[rate]}"), TimeElapsedColumn(),
                    TextColumn("elapsed,"), TimeRemainingColumn(), TextColumn("left"),
                    transient=False)
    task = prog.add_task("points", total=None, rate="")
    t0 = [None, 0]

    def update(done, total):
        import time as _t

        if t0[0] is None:
            t0[0], t0[1] = _t.monotonic(), done
        dt = _t.monotonic() - t0[0]
        rate = (done - t0[1]) / dt if dt > 0 else 0.0
        prog.update(task, completed=done, total=total, rate=f"{rate:.1f}/s")

    return prog, update


SchedulerOpt = Annotated[str | None, typer.Option(
    "--scheduler", help="Run the points on this Dask scheduler, tcp://HOST:PORT (default: "
                        "$CFDYN_SCHEDULER when set); this process stays the only writer.")]
ClusterOpt = Annotated[str | None, typer.Option(
    "--cluster", help="local: start a Dask LocalCluster of --workers processes on this machine "
                      "(loopback only).")]

_CLUSTER: dict = {"executor": None}


def open_cluster(scheduler, cluster, workers):
    """The Dask executor that ``--scheduler``, ``--cluster local`` or ``$CFDYN_SCHEDULER`` ask
    for (None: the embedded process pool), connected before anything is written; its
    dashboard is named on stderr.  Closed when the command ends (``reports_errors``)."""
    import os

    from ..campaign.dask_executor import SCHEDULER_ENV, DaskExecutor
    from ..errors import ParameterError

    if cluster not in (None, "local"):
        raise ParameterError(f"option '--cluster' = {cluster!r} is not allowed: allowed is "
                             "local (or --scheduler tcp://HOST:PORT for a running cluster)")
    if scheduler is not None and cluster is not None:
        raise ParameterError("options '--scheduler' and '--cluster' exclude each other: give "
                             "one")
    if scheduler is None and cluster is None and not os.environ.get(SCHEDULER_ENV):
        return None
    ex = DaskExecutor.connect(scheduler, local_workers=(workers or 2) if cluster else None)
    _CLUSTER["executor"] = ex
    board = ex.dashboard
    typer.echo(f"Dask: {ex.workers} workers" + (f"; dashboard {board}" if board else ""),
               err=True)
    return ex


def close_cluster():
    ex, _CLUSTER["executor"] = _CLUSTER["executor"], None
    if ex is not None:
        ex.shutdown()


def run_with_progress(path, data, workers, quiet):
    """Run a campaign with a progress bar on a terminal (none when quiet or piped), on the
    Dask cluster when one is open (``open_cluster``)."""
    from ..campaign import run_campaign

    executor = _CLUSTER["executor"]
    prog, update = progress_bar(quiet)
    if prog is None:
        return run_campaign(path, data, workers=workers, executor=executor)
    with prog:
        return run_campaign(path, data, workers=workers, progress=update, executor=executor)

