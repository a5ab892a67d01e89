"""What the command line prints and draws (issue 21): ``-q`` on every computing command, and
the limit-curve chart with its gaps drawn where they are instead of listed in the title."""

import json

import numpy as np
import pytest
from typer.testing import CliRunner

from cfdyn.cli import app

SINGLE_POINT = {
    "simulate": ["simulate", "--model", "sdof", "--omega-h", "0.9", "--transient", "5",
                 "--periods", "2"],
    "poincare": ["poincare", "--model", "sdof", "--omega-h", "0.9"],
    "spectrum": ["spectrum", "--model", "sdof", "--omega-h", "0.9"],
    "classify": ["classify", "--model", "sdof", "--omega-h", "0.9"],
    "orbit": ["orbit", "--model", "sdof", "--omega-h", "0.9"],
    "continue": ["continue", "--model", "duffing", "--param", "omega", "--start", "0.8",
                 "--stop", "0.85"],
}


def _run(args):
    return CliRunner().invoke(app, args, catch_exceptions=False)


@pytest.mark.parametrize("command", sorted(SINGLE_POINT))
def test_quiet_prints_nothing_but_json_still_prints(command):
    loud = _run(SINGLE_POINT[command])
    assert loud.exit_code == 0 and loud.stdout.strip(), loud.output
    quiet = _run([*SINGLE_POINT[command], "-q"])
    assert quiet.exit_code == 0 and quiet.stdout == "", quiet.stdout
    as_json = _run([*SINGLE_POINT[command], "-q", "--json"])
    assert as_json.exit_code == 0
    doc = json.loads(as_json.stdout)
    assert isinstance(doc, dict) and doc


def test_quiet_simulate_still_writes_the_file(tmp_path):
    out = tmp_path / "r.h5"
    res = _run([*SINGLE_POINT["simulate"], "-q", "--out", str(out)])
    assert res.exit_code == 0 and res.stdout == "" and out.stat().st_size > 0


def _curve(kind="reverse-contact grazing", values=(0.1, 0.2), omega=(0.4, 0.3),
           gaps=(), edges=(), stable=True):
    from cfdyn.orbits.limit_curve import LimitCurve

    mu = np.array([0.5, 0.1]) if stable else np.array([1.5, 0.1])
    return LimitCurve("bending-torsion", kind, "k", values=list(values), omega_h=list(omega),
                      multipliers=[mu for _ in values], rpm_per_omega_h=[29_000.0] * len(values),
                      segment=[0] * len(values), gaps=list(gaps), edges=list(edges),
                      states=[np.zeros(2) for _ in values])


def _markers(ax, marker):
    return [line for line in ax.get_lines() if line.get_marker() == marker
            and len(line.get_xdata())]


def test_limit_curve_chart_draws_its_gaps_and_keeps_a_short_title():
    import matplotlib.pyplot as plt

    from cfdyn.plotting.limits import plot_limit_curves

    none = "no reverse-contact grazing in omega_h 0.05-1.5"
    bad = "invalid geometry: the pressure angle leaves (0, 90) deg"
    curves = [_curve(gaps=[(0.0, none)]),
              _curve(values=(0.1, 0.17), gaps=[(0.0, none), (0.2, bad), (0.3, bad)],
                     edges=[0.17])]
    fig = plot_limit_curves(curves, ["n1 = 1", "n1 = 2"], title="limit chart")
    ax = fig.axes[0]
    assert ax.get_title() == "limit chart"  # the gaps are drawn, not listed above
    tops = _markers(ax, "^")
    assert sorted(float(line.get_xdata()[0]) for line in tops) == [0.0, 0.0]
    # the two triangles at k = 0 side by side, not on top of each other
    assert len({float(line.get_ydata()[0]) for line in tops}) == 2
    crosses = _markers(ax, "x")
    assert sorted(float(line.get_xdata()[0]) for line in crosses) == [0.2, 0.3]
    assert ax.get_xlim()[0] <= 0.0 and ax.get_xlim()[1] >= 0.3  # k = 0 and 0.3 in view
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert "unstable orbit" not in labels and "stable orbit" not in labels  # none dashed
    assert any("searched range" in t for t in labels)
    assert any("invalid geometry" in t for t in labels)
    assert any("last valid geometry" in t for t in labels)
    plt.close(fig)


def test_limit_curve_chart_shows_the_stability_legend_only_with_a_dashed_part():
    import matplotlib.pyplot as plt

    from cfdyn.plotting.limits import plot_limit_curves

    fig = plot_limit_curves([_curve(stable=False)], [""], title="t")
    ax = fig.axes[0]
    assert any(line.get_linestyle() == "--" and len(line.get_xdata()) == 2
               for line in ax.get_lines())
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert "stable orbit" in labels and "unstable orbit" in labels
    plt.close(fig)


def test_special_point_labels_neither_overlap_nor_cover_a_marker():
    """Two special points close in the parameter (the light sdof pair's fold at 0.729117 and
    its grazing at 0.70739, 0.23 apart in delta/b): after ``separate_labels`` no two labels
    overlap, no label covers another point's marker or the legend, and none leaves the axes;
    a lone label keeps its place where it fits, and a caller's own note is not moved."""
    import matplotlib.pyplot as plt

    from cfdyn.plotting.branches import LABEL_PLACES, POINT_LABEL, separate_labels

    fig, ax = plt.subplots(figsize=(8.5, 5), layout="constrained")
    ax.plot([0.4, 0.8], [-1.3, 1.9], alpha=0, label="an entry")
    points = [(0.451085, 1.63), (0.70739, 1.0), (0.729117, 1.23), (0.799, 1.85)]
    labels = [ax.annotate(f"F {x:.6g}", (x, y), xytext=(4, 5), textcoords="offset points",
                          fontsize=7, rotation=30, gid=POINT_LABEL) for x, y in points]
    note = ax.annotate("a note", (0.02, 0.02), xycoords="axes fraction")
    ax.legend(loc="lower right")
    ax.autoscale_view()

    def boxes():
        return [t.get_window_extent() for t in labels]

    before = boxes()
    assert before[1].overlaps(before[2])  # the premise: drawn as they were, they collide
    assert before[3].x1 > ax.get_window_extent().x1  # and the last leaves the axes
    separate_labels(ax)
    after, frame = boxes(), ax.get_window_extent()
    legend = ax.get_legend().get_window_extent()
    for i, box in enumerate(after):
        assert not any(box.overlaps(other) for other in after[i + 1:]), i
        assert not box.overlaps(legend), i
        assert frame.x0 <= box.x0 and box.x1 <= frame.x1 and box.y1 <= frame.y1, i
        for j, (x, y) in enumerate(points):
            if i != j:
                assert not box.contains(*ax.transData.transform((x, y))), (i, j)
    first = LABEL_PLACES[0]
    assert tuple(labels[0].xyann) == first[0] and labels[0].get_rotation() == first[1]
    assert tuple(note.xyann) == (0.02, 0.02) and note.get_rotation() == 0
    plt.close(fig)


def test_limit_figure_labels_the_grazings_as_located():
    """The limit figure's grazing labels print the band ends the command located (solved on
    the default grid), with as many decimals as their uncertainty supports, not the walk
    grid's values, which differ by that grid's error (some 1e-6): the figure shows the
    limits as the command prints them."""
    import matplotlib.pyplot as plt

    import cfdyn
    from cfdyn.plotting.branches import POINT_LABEL
    from cfdyn.plotting.limits import plot_limit_bands

    res = cfdyn.limit(cfdyn.model("bending-torsion"), omega_range=(0.35, 0.5),
                      method="grazing")
    kinds = {"G+1": ("separation", "separation grazing"),
             "G-1": ("double-sided impact", "reverse-contact grazing")}
    fig = plot_limit_bands(res)
    labels = [t.get_text() for t in fig.axes[0].texts if t.get_gid() == POINT_LABEL]
    plt.close(fig)
    assert sorted(x.split()[0] for x in labels) == ["G+1", "G-1"]
    for text in labels:
        short, value = text.split()
        band, special = kinds[short]
        e = min((e for b in res.bands if b.kind == band for e in (b.enter, b.leave)
                 if e.cause == "grazing"), key=lambda e: abs(e.omega_h - float(value)))
        decimals = len(value.split(".")[1])
        assert decimals == int(-np.floor(np.log10(e.uncertainty)))  # the digits it supports
        assert abs(float(value) - e.omega_h) <= 0.5 * 10.0 ** -decimals <= e.uncertainty
        # the premise: the walk's own value of this grazing is further off than that
        walk = min((sp.parameter for _, b in res.branch.tree() for sp in b.special
                    if sp.kind == special), key=lambda p: abs(p - e.omega_h))
        assert abs(walk - e.omega_h) > e.uncertainty


def test_branch_figure_keeps_a_long_legend_off_the_curves():
    """The Duffing cascade's continuation (7 periods, 15 legend entries): the legend stands
    beside the axes, clear of every curve, and no special point's label overlaps another or
    the legend."""
    import matplotlib.pyplot as plt
    from matplotlib.text import Annotation

    import cfdyn
    from cfdyn.plotting.branches import LEGEND_INSIDE, plot_branch

    branch = cfdyn.continuation(cfdyn.model("duffing"), "gamma", 0.25, 0.2925, switch=True)
    fig = plot_branch(branch)
    ax = fig.axes[0]
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    legend = ax.get_legend().get_window_extent(renderer)
    assert len(ax.get_legend().get_texts()) > LEGEND_INSIDE
    assert legend.x0 >= ax.get_window_extent(renderer).x1  # beside the axes, not on them
    boxes = [t.get_window_extent(renderer) for t in ax.texts if isinstance(t, Annotation)]
    assert len(boxes) >= 3
    for i, a in enumerate(boxes):
        assert not a.overlaps(legend)
        assert not any(a.overlaps(b) for b in boxes[i + 1:])
    plt.close(fig)
    # drawn again on the same axes (the attractors figure draws each branch of a tree): every
    # special point keeps one label
    fig, ax = plt.subplots()
    plot_branch(branch, ax=ax, separate=False)
    once = [t.get_text() for t in ax.texts]
    plot_branch(branch, ax=ax, separate=False)
    assert [t.get_text() for t in ax.texts] == once and len(once) >= 3
    plt.close(fig)
