"""The paper's response panels: time history chart and phase diagram (Figs. 6-10 conventions).

Time history: delta/b against tau.  Phase diagram: d(delta/b)/dtau against delta/b.  The
backlash band |delta/b| <= 1 (tooth separation) is shaded; below -1 is back-flank contact.
Functions take data and an optional Axes and return the Axes: no computation, no I/O.
"""

from __future__ import annotations

from dataclasses import dataclass

import matplotlib.pyplot as plt

from .output import finish

BAND_COLOR = "0.88"


@dataclass(frozen=True)
class AxisNames:
    """What the axes of a response figure say: the paper's delta/b for the models with backlash
    (with the backlash band), the first state for the textbook models (no band)."""

    value: str = r"$\delta/b$"
    value_long: str = r"dimensionless DTE $\delta/b$"
    rate: str = r"$d(\delta/b)/d\tau$"
    time: str = r"dimensionless time $\tau = \omega_n t$"
    frequency: str = "frequency [mesh orders]  (1 = mesh frequency)"
    band: bool = True


GEAR_NAMES = AxisNames()


def axis_names(system) -> AxisNames:
    """The axis names of a bound system (asks the model, never its name)."""
    if system.model.backlash:
        return GEAR_NAMES
    x = system.state_names[0]
    freq = ("frequency [forcing orders]  (1 = forcing frequency)" if system.model.forced
            else "frequency [cycles per time unit]")
    return AxisNames(value=f"${x}$", value_long=f"${x}$", rate=f"$d{x}/dt$", time="time $t$",
                     frequency=freq, band=False)


def _band(ax, horizontal: bool):
    if horizontal:
        ax.axhspan(-1.0, 1.0, color=BAND_COLOR, zorder=0, label=r"backlash $|\delta/b|\leq 1$")
        ax.axhline(1.0, color="0.5", lw=0.8, ls="--", zorder=1)
        ax.axhline(-1.0, color="0.5", lw=0.8, ls="--", zorder=1)
    else:
        ax.axvspan(-1.0, 1.0, color=BAND_COLOR, zorder=0, label=r"backlash $|\delta/b|\leq 1$")
        ax.axvline(1.0, color="0.5", lw=0.8, ls="--", zorder=1)
        ax.axvline(-1.0, color="0.5", lw=0.8, ls="--", zorder=1)


def wrap_title(text: str, width: int = 120) -> str:
    """Wrap each line of a figure title so that it fits the figure."""
    import textwrap

    return "\n".join(w for part in text.split("\n") for w in (textwrap.wrap(part, width) or [""]))


def plot_time_history(tau, delta, ax=None, label=None, names: AxisNames = GEAR_NAMES, **kw):
    """delta/b against tau, with the backlash band (``names``: the axes of another model)."""
    ax = ax or plt.gca()
    if names.band:
        _band(ax, horizontal=True)
    ax.plot(tau, delta, lw=0.9, label=label, **kw)
    ax.set_xlabel(names.time)
    ax.set_ylabel(names.value_long)
    ax.set_title("time history chart", fontsize=10)
    ax.set_xlim(tau[0], tau[-1])
    from matplotlib.ticker import MaxNLocator

    ax.xaxis.set_major_locator(MaxNLocator(4))
    return ax


def plot_phase_diagram(delta, ddelta, ax=None, label=None, names: AxisNames = GEAR_NAMES,
                       **kw):
    """d(delta/b)/dtau against delta/b, with the backlash band."""
    ax = ax or plt.gca()
    if names.band:
        _band(ax, horizontal=False)
    ax.plot(delta, ddelta, lw=0.8, label=label, **kw)
    ax.set_xlabel(names.value)
    ax.set_ylabel(names.rate)
    ax.set_title("phase diagram", fontsize=10)
    return ax


def parameter_caption(system) -> str:
    """One line naming the model and the values shown; assumed values (docs/model.md 6) starred."""
    p = system.params
    if not system.model.gear_geometry:
        import dataclasses

        def fmt(v):
            return ",".join(f"{x:g}" for x in v) if isinstance(v, tuple) else f"{v:g}"

        freq = system.model.frequency
        head = f"{system.name} model" + ("" if freq is None else
                                         f", {freq} = {system.omega_h:g}")
        vals = ", ".join(f"{f.name} = {fmt(getattr(p, f.name))}" for f in dataclasses.fields(p)
                         if f.name != freq and getattr(p, f.name) != ())  # empty: not shown
        return f"{head}, {vals}"
    return (
        rf"{system.name} model, $\omega_h$ = {system.omega_h:g} ({system.rpm:,.0f} rpm pinion), "
        + gear_values(p) + "\n* assumed value (not in the paper, docs/model.md section 6); "
        f"forcing period = {system.mesh_per_period} mesh periods"
    )


def gear_values(p) -> str:
    """The gear's defining values for a caption; assumed ones starred (docs/model.md 6)."""
    return (rf"k = {p.k:g}*, $n_1$ = {p.n1}*, $z_1/z_2$ = {p.z1}/{p.z2}, $T_2$ = {p.T2:g} N m, "
            rf"b = {p.b * 1e3:g} mm*, $e_r$ = {p.e_r * 1e6:g} µm*")


def plot_response(record, path=None, title: str | None = None):
    """The paper's panel pair for one record: time history beside phase diagram."""
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4.4), constrained_layout=True)
    names = axis_names(record.system)
    plot_time_history(record.tau, record.delta, ax=ax1, color="C0", names=names)
    plot_phase_diagram(record.delta, record.ddelta, ax=ax2, color="C0", names=names)
    if names.band:
        ax1.legend(loc="lower right", fontsize=8, framealpha=0.9)
    fig.suptitle(title or parameter_caption(record.system), fontsize=9)
    return finish(fig, path)
