"""Figures of the hypotheses studies (issue 11, ``config/hypotheses.yaml``), drawn from the
study dataset only; registered in :data:`softdrop.study.figures.KINDS`.

hypotheses_shapes
    the optimised shape of every case overlaid on the base model's (the case with s = 1, Λ = 0,
    Υ = γ and the substrate's own G, black): global shape, and a close-up of the contact line in
    nm relative to the base model's TPCL;
hypotheses_trends
    TPCL elevation above the far field, TPCL shift (radial and vertical, against the base
    model), apparent angle θ_app and indentation of every case: against s (log axis, one line
    per w) when the study sweeps the softening s, else per case. The dashed line is the base
    model, the dotted one 3× its elevation (the paper: the measured elevation is about three
    times the computed one).

Cases without an optimised shape (fit not ok, failed) fall back to the lowest-energy grid
relaxation, as in :mod:`softdrop.study.figures`, and are marked in the legend.
"""

from __future__ import annotations

import math

KINDS = ("hypotheses_shapes", "hypotheses_trends")

#: hypothesis dimensions and their neutral value (the paper's model); Υ: the case's γ
NEUTRAL = {"softening_s": 1.0, "Lambda_as": 0.0, "Lambda_ls": 0.0}
#: the paper: the measured TPCL elevation is about three times the computed one
MEASURED_ELEVATION_RATIO = 3.0


def _value(ds, case, name):
    """An input of a case (the same on its whole r_x grid): its first finite value."""
    import numpy as np

    sub = ds.sel(case)
    if name not in sub:
        return math.nan
    values = np.asarray(sub[name].values, float).ravel()
    values = values[np.isfinite(values)]
    return float(values[0]) if values.size else math.nan


def is_base(ds, case) -> bool:
    """The case is the paper's model: s = 1, Λ = 0, Υ = γ, G the substrate's (factor 1 if relative)."""
    if case.get("softening") == "none":  # a swept profile: s means nothing without one
        case = {k: v for k, v in case.items() if k not in ("softening_s", "softening_w")}
    for d, v in case.items():
        if d in NEUTRAL and v != NEUTRAL[d]:
            return False
        if d in ("upsilon_as", "upsilon_ls"):
            gamma = case.get(d.replace("upsilon", "gamma"), _value(ds, case, d.replace("upsilon", "gamma")))
            if not math.isclose(v, gamma, rel_tol=1e-9):
                return False
        if d == "G" and ds["G"].attrs.get("units") == "1" and v != 1.0:
            return False
    return True


def optimised_observables(ds, case) -> dict[str, float]:
    """Optimised observables of a case (grid minimum when there is no optimum)."""
    import numpy as np

    sub = ds.sel(case)
    names = ("tpcl_elevation", "tpcl_r", "tpcl_z", "contact_angle", "indentation")
    if "opt_tpcl_r" in sub and np.isfinite(float(sub["opt_tpcl_r"].values)):
        return {n: float(sub[f"opt_{n}"].values) for n in names}
    if "energy" in sub and np.isfinite(sub["energy"].values).any():
        g = sub.isel(rx=int(np.nanargmin(sub["energy"].values)))
        return {n: float(g[n].values) for n in names}
    return {n: math.nan for n in names}


def hypothesis_groups(ds):
    """[(base case or None, [cases])] per combination of the non-hypothesis dimensions."""
    from softdrop.study.figures import case_dims, requested_cases

    keep = [d for d in case_dims(ds) if d in ("substrate", "volume", "H", "theta_s")]
    groups: dict[tuple, list] = {}
    for c in requested_cases(ds):
        groups.setdefault(tuple(c[d] for d in keep), []).append(c)
    return [(next((c for c in cases if is_base(ds, c)), None), cases) for cases in groups.values()]


def hypothesis_label(ds, case):
    """``base model``, ``global G × 0.0625``, ``local s = 0.0625, w = 50 nm``, ``Λas = 300 mN/m``, …"""
    if is_base(ds, case):
        return "base model"
    parts = []
    if "G" in case and ds["G"].attrs.get("units") == "1" and case["G"] != 1.0:
        parts.append(f"global G × {case['G']:g}")
    if case.get("softening_s", 1.0) != 1.0 and case.get("softening") != "none":
        w = case.get("softening_w", _value(ds, case, "softening_w"))
        parts.append(f"local s = {case['softening_s']:g}, w = {1e3 * w:g} nm")
    for d, symbol in (("Lambda_as", "Λas"), ("Lambda_ls", "Λls")):
        if case.get(d, 0.0) != 0.0:
            parts.append(f"{symbol} = {case[d]:g}")
    for d, symbol in (("upsilon_as", "Υas"), ("upsilon_ls", "Υls")):
        gamma = _value(ds, case, d.replace("upsilon", "gamma"))
        if d in case and not math.isclose(case[d], gamma, rel_tol=1e-9):
            parts.append(f"{symbol} = {case[d]:g}")
    text = ", ".join(parts)
    return text + (" mN/m" if any(p.startswith(("Λ", "Υ")) for p in parts) else "")


def fig_shapes(ds, nodes, out):
    import matplotlib.pyplot as plt
    import numpy as np

    from softdrop.study.figures import _finish, _global_limits, _no_data, case_label, draw_shape, shape_of, undeformed

    groups = [(b, cs) for b, cs in hypothesis_groups(ds) if cs][:3]
    if not groups:
        return _no_data(out, "no cases")
    fig, axes = plt.subplots(len(groups), 2, figsize=(13.0, 4.2 * len(groups)), squeeze=False,
                             gridspec_kw={"width_ratios": [1.6, 1]})
    colors = plt.get_cmap("tab10")
    for (ax0, ax1), (base, cases) in zip(axes, groups):
        shapes = [(c, shape_of(ds, c)) for c in cases]
        shapes = [(c, s) for c, s in shapes if s is not None]
        if not shapes:
            ax0.text(0.5, 0.5, "no result", ha="center", transform=ax0.transAxes)
            continue
        ref = next((s for c, s in shapes if base is not None and c == base), shapes[0][1])
        origin = ref["tpcl"] if np.isfinite(ref["tpcl"][0]) else (0.0, ref["H"])
        i = 0
        for c, shp in shapes:
            mine = base is not None and c == base
            color = "k" if mine else colors(i % 10)
            i += 0 if mine else 1
            label = hypothesis_label(ds, c) + (f" ({shp['note']})" if shp["note"] else "")
            draw_shape(ax0, shp, color=color, lw=2.0 if mine else 1.1, label=label, alpha=1.0 if mine else 0.85)
            draw_shape(ax1, shp, color=color, lw=2.0 if mine else 1.1, mirror=False, scale=1e3, origin=origin)
        undeformed(ax0, ref["H"])
        undeformed(ax1, (ref["H"] - origin[1]) * 1e3)
        R = _global_limits(ax0, [s for _, s in shapes])
        ax0.set_xlabel("r (µm)")
        ax0.set_ylabel("z (µm)")
        fixed = case_label(ds, shapes[0][0], skip=[d for d in shapes[0][0] if d not in ("substrate", "volume")])
        ax0.set_title(f"{fixed}: optimised shapes", fontsize=9)
        ax0.legend(fontsize=8, loc="upper right")
        half = max(0.12 * R, 0.1) * 1e3  # nm
        ax1.set_xlim(-half, half)
        ax1.set_ylim(-0.6 * half, 0.6 * half)
        ax1.set_aspect("equal", adjustable="box")
        ax1.set_xlabel("r − r_TPCL,base (nm)")
        ax1.set_ylabel("z − z_TPCL,base (nm)")
        ax1.set_title("close-up of the contact line (base model's TPCL at 0)", fontsize=9)
    _finish(fig, out)


PANELS = (
    ("tpcl_elevation", "TPCL elevation (nm)", 1e3, False),
    ("tpcl_r", "TPCL shift Δr vs base (nm)", 1e3, True),
    ("tpcl_z", "TPCL shift Δz vs base (nm)", 1e3, True),
    ("contact_angle", "apparent angle θ_app (°)", 1.0, False),
    ("indentation", "indentation on the axis (nm)", 1e3, False),
)


def fig_trends(ds, nodes, out):
    import matplotlib.pyplot as plt
    import numpy as np

    from softdrop.study.figures import _finish, _no_data, case_label

    groups = [(b, cs) for b, cs in hypothesis_groups(ds) if cs]
    if not groups:
        return _no_data(out, "no cases")
    fig, axes = plt.subplots(len(groups), len(PANELS), figsize=(3.5 * len(PANELS), 3.6 * len(groups)), squeeze=False)
    for row, (base, cases) in zip(axes, groups):
        ref = optimised_observables(ds, base) if base is not None else None
        values = {id(c): optimised_observables(ds, c) for c in cases}
        by_s = "softening_s" in cases[0] and len({c["softening_s"] for c in cases}) > 1 and "softening" not in cases[0]
        title = case_label(ds, cases[0], skip=[d for d in cases[0] if d not in ("substrate", "volume")])
        for ax, (name, ylabel, scale, shift) in zip(row, PANELS):
            def y(c):
                v = values[id(c)][name]
                return (v - ref[name]) * scale if shift and ref is not None else v * scale

            if ref is not None:
                ax.axhline(0.0 if shift else ref[name] * scale, color="k", ls="--", lw=0.9, label="base model")
                if name == "tpcl_elevation":
                    ax.axhline(MEASURED_ELEVATION_RATIO * ref[name] * scale, color="k", ls=":", lw=0.9,
                               label=f"{MEASURED_ELEVATION_RATIO:g}× base (measured scale)")
            if by_s:
                soft = [c for c in cases if "G" not in c or ds["G"].attrs.get("units") != "1" or c["G"] == 1.0]
                for w in sorted({c["softening_w"] for c in soft}):
                    line = sorted((c for c in soft if c["softening_w"] == w and c["softening_s"] < 1),
                                  key=lambda c: c["softening_s"])
                    if base is not None:
                        line = line + [base]
                    ax.plot([c["softening_s"] for c in line], [y(c) for c in line], "o-", ms=4,
                            label=f"local, w = {1e3 * w:g} nm")
                for c in cases:  # a global softening: G factor < 1 at s = 1
                    if "G" in c and ds["G"].attrs.get("units") == "1" and c["G"] != 1.0:
                        ax.plot([c["G"]], [y(c)], "s", color="tab:red", ms=6, label=f"global G × {c['G']:g}")
                ax.set_xscale("log")
                ax.set_xlabel("s = G/G₀ at the contact point")
            else:
                others = [c for c in cases if c is not base]
                xs = np.arange(len(others))
                ax.plot(xs, [y(c) for c in others], "o", color="tab:blue")
                ax.set_xticks(xs)
                ax.set_xticklabels([hypothesis_label(ds, c) for c in others], rotation=60, ha="right", fontsize=8)
            ax.set_ylabel(ylabel)
            ax.grid(alpha=0.3)
        row[0].set_title(title, fontsize=8, loc="left")
        handles, labels = row[0].get_legend_handles_labels()
        if handles:
            row[0].legend(fontsize=8)
    _finish(fig, out)


def draw(kind: str, ds, nodes, out: str) -> None:
    {"hypotheses_shapes": fig_shapes, "hypotheses_trends": fig_trends}[kind](ds, nodes, out)
