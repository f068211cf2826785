"""Every figure kind renders from a tiny synthetic study (tests/test_collect.make_study), and
what a reader would check by eye holds: fonts ≥ 8 pt, G₀ named wherever G is relative, no
empty grid cells, no inset over a contact line, no interface clipped in shapes_rx, one stretch
panel per requested case with its map."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from softdrop.study import collect as co  # noqa: E402
from softdrop.study import figures  # noqa: E402
from test_collect import make_study  # noqa: E402

BASE = {"substrate": ["SG186"], "volume": [0.85], "rx": {"span": 0.1, "points": 5}, "G": {"relative": [1.0]},
        "H": [7.0], "theta_s": [0.0]}
#: two values of every dimension a compare_<dim> figure can overlay
SWEEPS = {"volume": [0.85, 0.042], "H": [5.0, 7.0], "G": {"relative": [1.0, 0.25]}, "theta_s": [0.0, 40.0],
          "K": [22400.0, 224000.0], "L": [21.0, 30.0], "gamma_as": [15.0, 16.0], "gamma_al": [17.0, 18.8],
          "gamma_ls": [3.8, 4.5],
          # the paper's hypotheses (softdrop.core.hypotheses; HYPOTHESIS_CONSTANTS completes each case)
          "softening_s": [0.25, 1.0], "softening_w": [0.05, 0.2], "skin_depth": [0.05, 0.1],
          "upsilon_as": [15.0, 22.5], "upsilon_ls": [3.8, 5.7], "Lambda_as": [0.0, 100.0], "Lambda_ls": [0.0, 100.0]}
HYPOTHESIS_CONSTANTS = {"softening_s": {"softening": "local", "softening_w": 0.05},
                        "softening_w": {"softening": "local", "softening_s": 0.25},
                        "skin_depth": {"softening": "skin", "softening_s": 0.25}}
TENSIONS = {"gamma_as": 15.0, "gamma_al": 18.8, "gamma_ls": 3.8}


def study_spec(key):
    if key == "four":  # four cases, as the paper's stretch figure (its R ≈ 1 µm, G = G₀ case is the fourth)
        return {**BASE, "volume": SWEEPS["volume"], "G": SWEEPS["G"]}
    if key == "soft":  # G₀/16: the indentation is deeper than 0.4 of the droplet's height
        return {**BASE, "G": {"relative": [1.0, 0.0625]}}
    spec = {**BASE, key: SWEEPS[key], **HYPOTHESIS_CONSTANTS.get(key, {})}
    if key.startswith("gamma"):
        spec.update({k: v for k, v in TENSIONS.items() if k != key})
    return spec


@pytest.fixture(scope="module")
def studies(tmp_path_factory):
    cache = {}

    def get(dim):
        if dim not in cache:
            m = make_study(tmp_path_factory.mktemp(dim), study_spec(dim), stretch=True, name=f"s{dim}")
            cache[dim] = co.build(m)
        return cache[dim]

    return get


def swept(kind):
    """The dimension the study of a figure kind sweeps (compare_<dim>: that one; else G)."""
    dim = figures.compared_dim(kind)
    if dim is None:
        return "G"
    return dim if dim in SWEEPS else None


@pytest.fixture
def captured(monkeypatch):
    """The figures ``draw`` makes, kept open for inspection (and still saved)."""
    kept = []
    finish = figures._finish

    def keep(fig, path, *, layout=True):
        kept.append(fig)
        fig.savefig(path, dpi=60)
        if layout:
            fig.tight_layout()

    monkeypatch.setattr(figures, "_finish", keep)
    yield kept
    monkeypatch.setattr(figures, "_finish", finish)
    for fig in kept:
        plt.close(fig)


def texts(fig):
    return [t for t in fig.findobj(matplotlib.text.Text) if t.get_visible() and t.get_text().strip()]


@pytest.mark.parametrize("kind", figures.KINDS)
def test_every_kind_renders_legibly(kind, studies, captured, tmp_path):
    dim = swept(kind)
    if dim is None:
        pytest.fail(f"no sweep defined for {kind}: add it to SWEEPS")
    ds, nodes = studies(dim)
    out = tmp_path / f"{kind}.png"
    figures.draw(kind, ds, nodes, str(out))
    assert out.stat().st_size > 5000
    (fig,) = captured
    small = {t.get_text(): t.get_fontsize() for t in texts(fig) if t.get_fontsize() < 8}
    assert not small, f"{kind}: text below 8 pt: {small}"
    for t in texts(fig):
        if "G₀" in t.get_text():  # a relative G comes with the value it is relative to
            assert "G₀ = " in t.get_text(), t.get_text()
    for ax in fig.axes:  # no empty cell: every visible axes draws something
        if ax.get_visible() and ax.get_label() != "<colorbar>":
            assert ax.lines or ax.collections or ax.texts or ax.images, f"{kind}: empty axes {ax.get_title()!r}"


def test_energy_figure_has_the_history_panel_next_to_every_energy_panel(studies, captured, tmp_path):
    ds, nodes = studies("G")
    figures.draw("energy_rx", ds, nodes, str(tmp_path / "e.png"))
    (fig,) = captured
    n = len(figures.requested_cases(ds))
    titles = [ax.get_title() for ax in fig.axes if ax.get_visible()]
    assert len(titles) == 2 * n
    assert sum("F(t)" in t for t in titles) == n
    history = [ax for ax in fig.axes if "F(t)" in ax.get_title()]
    assert all(ax.get_xscale() == "log" and ax.lines for ax in history)


def test_droplet_insets_leave_the_contact_lines_visible(studies, captured, tmp_path):
    ds, nodes = studies("volume")
    figures.draw("droplets", ds, nodes, str(tmp_path / "d.png"))
    (fig,) = captured
    fig.canvas.draw()
    parents = [ax for ax in fig.axes if ax.child_axes]
    assert len(parents) == len(figures.requested_cases(ds))
    for ax in parents:
        (ins,) = ax.child_axes
        box = ins.get_tightbbox(fig.canvas.get_renderer())  # with its tick labels
        tpcl = [line.get_xydata()[0] for line in ax.lines if line.get_marker() == "o"]
        assert len(tpcl) == 2  # both contact lines are drawn
        for point in tpcl:
            assert not box.contains(*ax.transData.transform(point)), ax.get_title()


def test_shapes_rx_clips_no_interface_vertically(studies, captured, tmp_path):
    ds, nodes = studies("soft")
    figures.draw("shapes_rx", ds, nodes, str(tmp_path / "s.png"))
    (fig,) = captured
    globals_ = [ax for ax in fig.axes if ax.get_title() != "contact line region"]
    assert globals_
    for ax in globals_:
        lo, hi = ax.get_ylim()
        x0, x1 = ax.get_xlim()
        for line in ax.lines:
            x, y = np.asarray(line.get_xdata(), float), np.asarray(line.get_ydata(), float)
            inside = np.isfinite(y) & (x >= x0) & (x <= x1)
            assert (y[inside] >= lo).all() and (y[inside] <= hi).all(), ax.get_title()


def test_stretch_draws_every_requested_case_with_its_map(studies, captured, tmp_path):
    for data, node_data in (studies("volume"), studies("four")):
        captured.clear()
        figures.draw("stretch", data, node_data, str(tmp_path / "st.png"))
        (fig,) = captured
        panels = [ax for ax in fig.axes if ax.get_xlabel() == "r − r_TPCL (nm)"]
        assert len(panels) == len(figures.requested_cases(data)) in (2, 4)
        for ax in panels:
            assert ax.collections, "no colour map"  # the tricontourf of the stored field
            legend = " ".join(t.get_text() for t in ax.get_legend().get_texts())
            assert "within 0 nm" not in legend and "stretch > 1.1" in legend
            assert any(t.get_text() == "100 nm" for t in ax.texts)


def test_a_not_converged_point_far_above_does_not_flatten_the_energy_panel(studies, captured, tmp_path):
    """A relaxation that ended unsunk lies tens of fJ above a valley of 0.01 fJ (study regime_corner_thin):
    the panel keeps the converged points' range and draws that point at its top edge."""
    from softdrop.study.fit import FITTED_ENERGY

    ds, nodes = studies("G")
    case = figures.requested_cases(ds)[0]
    sub = ds.sel(case)
    energy = sub[FITTED_ENERGY].values
    span = float(np.ptp(energy))
    ds = ds.copy(deep=True)
    rx_bad = ds["rx"].values[0]
    ds["converged"].loc[{**case, "rx": rx_bad}] = 0
    ds[FITTED_ENERGY].loc[{**case, "rx": rx_bad}] = float(energy.max()) + 1000 * span
    figures.draw("energy_rx", ds, nodes, str(tmp_path / "e.png"))
    (fig,) = captured
    ax = next(a for a in fig.axes if "stationary energy" in a.get_title())
    low, high = ax.get_ylim()
    assert high - low < 3 * span  # not stretched to the outlier
    (cross,) = [line for line in ax.lines if line.get_marker() == "x"]
    assert low <= cross.get_ydata()[0] <= high
    assert "top edge" in cross.get_label()
