"""The figure of a finished campaign, chosen by what it holds: a limit chart (task limit), a
regime map (two axes over omega_h), or orbit diagrams (one per value of axis 2)."""

from __future__ import annotations

from pathlib import Path

from .captions import campaign_caption


def quantities_path(png: Path) -> Path:
    """The figure of the per-speed quantities beside ``png``: ``PNG_quantities.png``."""
    png = Path(png)
    return png.with_name(f"{png.stem}_quantities{png.suffix}")


def figure_paths(spec, png: Path) -> list[Path]:
    """The files ``campaign_figures`` writes for a campaign of ``spec``: ``png``, or one per
    value of axis 2 for a two-axis orbit diagram (``PNG_<axis2>NNN.png``); and for a sweep
    over the speed of a gear model with quantities their figure (``quantities_path``)."""
    from ..campaign.spec import stores_quantities

    png = Path(png)
    if stores_quantities(spec):
        return [png, quantities_path(png)]
    if spec.task == "limit" or len(spec.axes) == 1 or spec.axes[0].name == "omega_h":
        return [png]
    name = spec.axes[1].name
    return [png.with_name(f"{png.stem}_{name}{i2:03d}{png.suffix}")
            for i2 in range(spec.axes[1].size)]


def campaign_figures(camp, png: Path) -> list[Path]:
    """Draw the campaign's figure(s) to ``png`` (one file per axis-2 value for a two-axis
    orbit diagram); returns the files written."""
    png = Path(png)
    png.parent.mkdir(parents=True, exist_ok=True)
    spec = camp.spec
    if spec.task == "limit":
        from .limits import plot_limit_chart

        plot_limit_chart(camp, png, title=campaign_caption(spec))
        return [png]
    if camp.axis2 is not None and camp.axis_name == "omega_h":
        from .limits import plot_regime_map

        d = "up" if spec.direction in ("up", "both") else "down"
        plot_regime_map(camp, png, title=campaign_caption(spec), direction=d)
        return [png]
    files = orbit_diagrams(camp, png)
    from ..campaign.speed_quantities import has_quantities, speed_quantities

    if has_quantities(camp):
        from .quantities import plot_quantities

        plot_quantities(speed_quantities(camp), quantities_path(png),
                        title=campaign_caption(spec))
        files.append(quantities_path(png))
    return files


def orbit_diagrams(camp, png: Path) -> list[Path]:
    """Orbit diagram(s) of an orbit campaign, with a pinion-rpm axis for the gear models."""
    from ..models import get_model
    from .sweeps import plot_orbit_diagram

    rpm = None
    if get_model(camp.spec.model).gear_geometry:
        from ..derived import GearScales
        from ..params import make_params

        rpm = GearScales(make_params(camp.spec.model, camp.spec.params)).rpm_per_omega_h
    if camp.axis2 is None:
        plot_orbit_diagram(camp, png, title=campaign_caption(camp.spec), rpm_per_unit=rpm)
        return [png]
    out = []
    for i2, (v, p) in enumerate(zip(camp.axis2, figure_paths(camp.spec, png), strict=True)):
        title = campaign_caption(camp.spec) + f"; {camp.spec.axes[1].name} = {v:g}"
        plot_orbit_diagram(camp, p, rpm_per_unit=rpm, title=title,
                           branch_filter=lambda br, i2=i2: br["index2"] == i2)
        out.append(p)
    return out
