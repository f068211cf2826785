"""Figures of a study, drawn from its datasets only (``softdrop figures``).

``draw(kind, ds, nodes, out)`` draws one of :data:`KINDS` from a study dataset (and its
companion file of raw nodes):

energy_rx
    stationary energy vs r_x with the 4th-order fit and its minimum r_x* (the paper's
    energy-minima figure; with one case also the energy history of every relaxation);
shapes_rx
    stationary shapes for every r_x of the grid, the optimised shape in red, and a
    close-up of the contact line;
droplets
    the optimised droplets of a substrate × volume study (the six comparison droplets)
    with an inset magnifying the liquid–substrate interface at the contact line;
compare_<dim>
    optimised shapes overlaid along one swept parameter, for every numeric case parameter of
    :mod:`softdrop.core.registry` (compare_H, compare_G, compare_theta_s, compare_K, …): global
    view and close-up (for H the base height is subtracted from z, with an inset of the
    indentation);
stretch
    the local stretch sqrt(tr(FᵀF)/3) near the contact line (when the solver stored the
    field) or the stretch radius drawn around the contact line, with a 100 nm bar;
intro
    the introductory droplets: all at one fixed 3 µm scale, then each at its own scale;
regime
    θ_app against R/ℓ with the Young and Neumann-lens asymptotes, the solid angle, ridge height
    and indentation, and θ_app against H/R (:mod:`softdrop.study.figures_regime`).

Axes are in µm (close-ups in nm, relative to the contact line); the undeformed
substrate surface z = H is dotted.  Where a case has no optimised shape (fit not ok,
failed), the lowest-energy grid relaxation is drawn and the legend says so.
"""

from __future__ import annotations

import math

from softdrop.core import registry
from softdrop.core.atomic import atomic_write
from softdrop.study import figures_hypotheses

#: the parameters a compare_<dim> figure can overlay
COMPARED = tuple(p.name for p in registry.CASE_PARAMETERS if p.numeric)
KINDS = ("energy_rx", "shapes_rx", "droplets", *(f"compare_{d}" for d in COMPARED), "stretch", "intro",
         "regime", *figures_hypotheses.KINDS)
#: units as shown in labels
SHOWN_UNITS = {"um": " µm", "um3": " µm³", "degree": "°", "kPa": " kPa", "mN/m": " mN/m"}
COLOR_AL, COLOR_LS, COLOR_AS = "tab:blue", "tab:red", "0.35"
MAX_PANELS = 12


def compared_dim(kind: str) -> str | None:
    """The swept dimension a figure kind overlays (None for the other kinds)."""
    dim = kind.removeprefix("compare_")
    return dim if dim != kind and dim in COMPARED else None


# --------------------------------------------------------------------------
# dataset helpers
# --------------------------------------------------------------------------


def case_dims(ds) -> tuple[str, ...]:
    """The case dimensions of a study dataset (those of ``requested``)."""
    return ds["requested"].dims


def requested_cases(ds):
    """[{dim: coordinate value}] of the requested cases, in dataset order."""
    import numpy as np

    req = ds["requested"].values
    out = []
    for idx in zip(*np.nonzero(req)):
        out.append({d: ds[d].values[i].item() if hasattr(ds[d].values[i], "item") else ds[d].values[i]
                    for d, i in zip(case_dims(ds), idx)})
    return out


def case_label(ds, case, skip=(), full=False):
    """``SG186, V = 0.85 µm³, G = 0.25 × G₀ (G₀ = 224 kPa)``: the substrate and every swept
    value of a case (``full``: every case parameter, swept or not)."""
    parts = []
    for d in case_dims(ds):
        if d in skip or not full and ds.sizes[d] < 2 and d != "substrate":
            continue
        v = case[d]
        if d == "substrate" or isinstance(v, str):  # a name: the substrate, the softening profile
            parts.append(str(v) if d == "substrate" else f"{registry.BY_NAME[d].symbol} = {v}")
            continue
        symbol, units = registry.BY_NAME[d].symbol, ds[d].attrs.get("units", "")
        if units == "1":  # relative to the substrate's value, which is named
            parts.append(f"{symbol} = {v:g} × {symbol}₀" + _reference_value(ds, case, d))
        else:
            parts.append(f"{symbol} = {v:g}{SHOWN_UNITS.get(units, ' ' + units)}")
    return ", ".join(parts)


def _wrap(text: str, width: int) -> str:
    """``text`` on lines of about ``width`` characters, broken only after the commas."""
    lines = [""]
    for part in text.split(", "):
        if lines[-1] and len(lines[-1]) + 2 + len(part) > width:
            lines[-1] += ","
            lines.append(part)
        else:
            lines[-1] = f"{lines[-1]}, {part}" if lines[-1] else part
    return "\n".join(lines)


def _reference_value(ds, case, dim) -> str:
    """`` (G₀ = 224 kPa)``: the substrate's value a relative coordinate refers to ('' unknown)."""
    import numpy as np

    absolute = f"{dim}_value"
    if absolute not in ds or not case[dim]:
        return ""
    try:
        value = float(ds[absolute].sel({k: case[k] for k in ds[absolute].dims}).values) / case[dim]
    except (KeyError, TypeError, ValueError):
        return ""
    if not np.isfinite(value):
        return ""
    units = ds[absolute].attrs.get("units", "")
    return f" ({registry.BY_NAME[dim].symbol}₀ = {value:.3g}{SHOWN_UNITS.get(units, ' ' + units)})"


def shape_of(ds, case):
    """The shape to draw for a case: the optimised one, else the lowest-energy grid one.

    Returns a dict with r/z arrays of al, ls, as, the TPCL, H and a note.
    """
    import numpy as np

    sub = ds.sel(case)
    H = float(case["H"])
    out = {"H": H, "note": "", "optimised": False}
    if "opt_al_r" in ds and np.isfinite(sub["opt_al_r"].values).any():
        for k in ("al", "ls", "as"):
            out[k] = (sub[f"opt_{k}_r"].values, sub[f"opt_{k}_z"].values)
        out["tpcl"] = (_scalar(sub, "opt_tpcl_r"), _scalar(sub, "opt_tpcl_z"))
        out["stretch_radius"] = _scalar(sub, "opt_stretch_radius")
        out["indentation"] = _scalar(sub, "opt_indentation")
        out["rx"] = _scalar(sub, "opt_rx")
        out["z_far"] = _scalar(sub, "opt_far_field_z")
        out["optimised"] = True
        return out
    if "energy" in ds and np.isfinite(sub["energy"].values).any():
        i = int(np.nanargmin(sub["energy"].values))
        g = sub.isel(rx=i)
        for k in ("al", "ls", "as"):
            out[k] = (g[f"{k}_r"].values, g[f"{k}_z"].values)
        out["tpcl"] = (_scalar(g, "tpcl_r"), _scalar(g, "tpcl_z"))
        out["stretch_radius"] = _scalar(g, "stretch_radius")
        out["indentation"] = _scalar(g, "indentation")
        out["rx"] = float(g["rx_value"])
        out["z_far"] = _scalar(g, "far_field_z")
        out["note"] = "grid minimum, not optimised"
        return out
    return None


def _scalar(sub, name):
    if name not in sub:
        return math.nan
    try:
        return float(sub[name].values)
    except (TypeError, ValueError):
        return math.nan


def draw_shape(ax, shp, *, color=None, lw=1.2, label=None, mirror=True, z_offset=0.0, scale=1.0,
               origin=(0.0, 0.0), ls_color=None, tpcl=True, alpha=1.0):
    """Draw Γ_al, Γ_ls, Γ_as of a shape (µm × scale, relative to origin)."""
    import numpy as np

    r0, z0 = origin
    sides = (1, -1) if mirror else (1,)
    first = True
    for k, default in (("al", COLOR_AL), ("ls", ls_color or COLOR_LS), ("as", COLOR_AS)):
        r, z = shp[k]
        if not np.isfinite(r).any():
            continue
        c = color or default
        for sgn in sides:
            ax.plot((sgn * r - r0) * scale, (z - z_offset - z0) * scale, color=c, lw=lw, alpha=alpha,
                    label=label if first else None)
            first = False
    if tpcl and np.isfinite(shp["tpcl"][0]):
        for sgn in sides:
            ax.plot((sgn * shp["tpcl"][0] - r0) * scale, (shp["tpcl"][1] - z_offset - z0) * scale, "o",
                    color=color or "k", ms=3.5, zorder=5)


def undeformed(ax, z, **kw):
    ax.axhline(z, color="k", ls=":", lw=0.8, **kw)


def _finish(fig, path, *, layout=True):
    """Lay out, save atomically and close ``fig``."""
    import matplotlib.pyplot as plt

    if layout:
        fig.tight_layout()
    try:
        with atomic_write(path) as tmp:
            fig.savefig(tmp, dpi=150, bbox_inches="tight")
    finally:
        plt.close(fig)


def _grid(n, ncols_max=3, size=(4.2, 3.4)):
    import matplotlib.pyplot as plt

    # the column count (≤ ncols_max) that leaves the fewest empty cells, then the most columns
    ncols = min(range(1, min(n, ncols_max) + 1), key=lambda c: (math.ceil(n / c) * c - n, -c))
    nrows = math.ceil(n / ncols)
    fig, axes = plt.subplots(nrows, ncols, figsize=(size[0] * ncols, size[1] * nrows), squeeze=False)
    flat = axes.ravel()
    for ax in flat[n:]:
        ax.set_visible(False)
    return fig, flat[:n]


def _no_data(path, text):
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(5, 3))
    ax.text(0.5, 0.5, text, ha="center", va="center", wrap=True)
    ax.set_axis_off()
    _finish(fig, path, layout=False)


def _global_limits(ax, shapes, z_offset=False, pad_below=0.35):
    """x/y limits (equal aspect) showing whole droplets: [-1.35 R, 1.35 R] and the full height."""
    import numpy as np

    R = max((s["tpcl"][0] for s in shapes if np.isfinite(s["tpcl"][0])), default=1.0)
    tops, bottoms, bases = [], [], []
    for s in shapes:
        off = s["H"] if z_offset else 0.0
        if np.isfinite(s["al"][1]).any():
            tops.append(np.nanmax(s["al"][1]) - off)
        if np.isfinite(s["ls"][1]).any():
            bottoms.append(np.nanmin(s["ls"][1]) - off)
        bases.append(s["H"] - off)
    top = max(tops, default=1.0)
    base = min(bases)
    height = max(top - base, 1e-3)
    bottom = min(bottoms + [base]) - pad_below * height
    ax.set_xlim(-1.35 * R, 1.35 * R)
    ax.set_ylim(bottom, top + 0.12 * height)
    ax.set_aspect("equal")
    return R


def _zoom(ax, centre, half_width, aspect=1.0):
    ax.set_xlim(centre[0] - half_width, centre[0] + half_width)
    ax.set_ylim(centre[1] - half_width * aspect, centre[1] + half_width * aspect)


# --------------------------------------------------------------------------
# the figures
# --------------------------------------------------------------------------


def _history_panel(ax, ds, sub):
    """F(t) − F(∞) of every relaxation of a case over its pseudo-time t = Σ τ (capillary times
    μ₀ r_x/γ_al), the grid coloured by r_x, the optimised shape's relaxation in red."""
    import matplotlib.pyplot as plt
    import numpy as np

    cmap = plt.get_cmap("viridis")
    n = ds.sizes.get("rx", 0)
    runs = [(sub["history_tau"].isel(rx=i).values, sub["history_energy"].isel(rx=i).values,
             cmap(i / max(1, n - 1)), f"r_x = {float(sub['rx_value'].isel(rx=i)):.4g} µm", 0.9) for i in range(n)]
    if "opt_history_energy" in sub:
        runs.append((sub["opt_history_tau"].values, sub["opt_history_energy"].values, "tab:red",
                     f"optimised, r_x* = {_scalar(sub, 'opt_rx'):.4g} µm", 1.6))
    drawn = False
    for tau, energy, color, label, lw in runs:
        ok = np.isfinite(tau) & np.isfinite(energy)
        tau, energy = tau[ok], energy[ok]
        if energy.size < 2:
            continue
        t = np.cumsum(tau)
        excess = energy - energy[-1]
        keep = (t > 0) & (excess > 0)
        if keep.sum() < 1:
            continue
        ax.loglog(t[keep], excess[keep], ".-", color=color, lw=lw, ms=3, label=label)
        drawn = True
    ax.set_xlabel("pseudo-time t = Σ τ (capillary times μ₀ r_x/γ_al)")
    ax.set_ylabel("F(t) − F(∞) (fJ)")
    ax.set_title("energy relaxation F(t)", fontsize=9)
    if drawn:
        ax.legend(fontsize=8, ncol=2 if len(runs) > 5 else 1)
    else:
        ax.text(0.5, 0.5, "no energy history", ha="center", va="center", transform=ax.transAxes)


def fig_energy_rx(ds, nodes, out):
    """Per requested case one row: the stationary energy over r_x with the quartic fit and
    its minimum r_x* (the paper's energy-minima figure), and next to it the energy relaxation
    F(t) of its relaxations (the paper's F(t) panel)."""
    import matplotlib.pyplot as plt
    import numpy as np

    from softdrop.study.fit import DATASET_VARIABLES, FITTED_ENERGY, FitResult

    cases = requested_cases(ds)[:MAX_PANELS // 2]
    if not cases:
        return _no_data(out, "no cases")
    with_history = "history_energy" in ds
    ncols = 2 if with_history else 1
    fig, axes = plt.subplots(len(cases), ncols, figsize=(5.2 * ncols, 3.9 * len(cases)), squeeze=False)
    for row, case in zip(axes, cases):
        ax = row[0]
        sub = ds.sel(case)
        rx = sub["rx_value"].values
        e = sub[FITTED_ENERGY].values if FITTED_ENERGY in sub else np.full(rx.shape, np.nan)
        conv = sub["converged"].values if "converged" in sub else np.ones(rx.shape)
        ref = _scalar(sub, "energy_opt")
        if not np.isfinite(ref):
            ref = np.nanmin(e) if np.isfinite(e).any() else 0.0
        ok = np.isfinite(e) & (conv == 1)
        ax.plot(rx[ok], (e[ok] - ref), "o", color="tab:blue", label="stationary energy (without mesh terms)")
        bad = np.isfinite(e) & (conv != 1)
        clipped = None  # y limits when a not-converged point lies far above the converged ones
        if bad.any():
            y_bad = e[bad] - ref
            if ok.any():
                y_ok = e[ok] - ref
                span = max(float(np.ptp(y_ok)), 1e-12)
                top = float(y_ok.max()) + 0.3 * span
                if (y_bad > float(y_ok.max()) + 2 * span).any():  # e.g. a droplet that did not sink: tens of fJ up
                    clipped = (float(y_ok.min()) - 0.1 * span, top + 0.05 * span)
                    y_bad = np.minimum(y_bad, top)
            ax.plot(rx[bad], y_bad, "x", color="tab:red",
                    label="not converged (not fitted)" + ("; drawn at the top edge if above it" if clipped else ""))
        status = str(sub["fit_status"].values) if "fit_status" in sub else "no fit"
        if "fit_coefficient" in sub and np.isfinite(sub["fit_coefficient"].values).all() and ok.any():
            scales = ("rx_center", "rx_halfwidth", "energy_offset", "energy_scale")
            fit = FitResult(coefficients=list(sub["fit_coefficient"].values),
                            **{k: _scalar(sub, DATASET_VARIABLES[k]["variable"]) for k in scales})
            lo, hi = np.nanmin(rx[ok]), np.nanmax(rx[ok])
            xx = np.linspace(lo, hi, 200)
            ax.plot(xx, fit.evaluate(xx) - ref, "k:", label="4th-order fit" if len(fit.coefficients) == 5 else "fit")
            if np.isfinite(_scalar(sub, "rx_opt")):
                ax.plot(_scalar(sub, "rx_opt"), _scalar(sub, "energy_opt") - ref, "*", color="tab:red", ms=11,
                        label=f"r_x* = {_scalar(sub, 'rx_opt'):.4g} µm")
        ax.set_xlabel("initial radius r_x (µm)")
        ax.set_ylabel("F − F* (fJ)" if np.isfinite(_scalar(sub, "energy_opt")) else "F − min F (fJ)")
        ax.set_title(f"{case_label(ds, case, full=True)}\nstationary energy over r_x; fit: {status}", fontsize=9,
                     color="k" if status == "ok" else "tab:red")
        if clipped is not None:
            ax.set_ylim(*clipped)
        ax.legend(fontsize=8)
        ax.ticklabel_format(axis="y", style="sci", scilimits=(-3, 3))
        if with_history:
            _history_panel(row[1], ds, sub)
    _finish(fig, out)


def fig_shapes_rx(ds, nodes, out):
    import matplotlib.pyplot as plt
    import numpy as np

    cases = requested_cases(ds)[:4]
    if not cases:
        return _no_data(out, "no cases")
    fig, axes = plt.subplots(len(cases), 2, figsize=(10, 3.8 * len(cases)), squeeze=False,
                             gridspec_kw={"width_ratios": [1.6, 1]})
    cmap = plt.get_cmap("viridis")
    for row, case in zip(axes, cases):
        sub = ds.sel(case)
        H = float(case["H"])
        n = ds.sizes["rx"]
        opt = shape_of(ds, case)
        for ax in row:
            for i in range(n):
                g = sub.isel(rx=i)
                if not np.isfinite(g["al_r"].values).any():
                    continue
                shp = {k: (g[f"{k}_r"].values, g[f"{k}_z"].values) for k in ("al", "ls", "as")}
                shp["tpcl"] = (_scalar(g, "tpcl_r"), _scalar(g, "tpcl_z"))
                draw_shape(ax, shp, color=cmap(i / max(1, n - 1)), lw=0.9, mirror=False,
                           label=f"r_x = {float(g['rx_value']):.4g} µm")
            if opt is not None and opt["optimised"]:
                draw_shape(ax, opt, color="tab:red", lw=1.8, mirror=False, label=f"optimised, r_x* = {opt['rx']:.4g} µm")
            undeformed(ax, H)
        ax0, ax1 = row
        ax0.set_aspect("equal")
        ax0.set_xlabel("r (µm)")
        ax0.set_ylabel("z (µm)")
        ax0.set_title(case_label(ds, case), fontsize=9)
        top = np.nanmax(sub["al_z"].values) if np.isfinite(sub["al_z"].values).any() else H + 1
        rmax = np.nanmax(sub["tpcl_r"].values) if "tpcl_r" in sub and np.isfinite(sub["tpcl_r"].values).any() else 1
        ax0.set_xlim(0, 1.5 * rmax)
        # down to the lowest interface point of any r_x (the indentation), not a fixed fraction
        lowest = min([H] + [np.nanmin(sub[f"{k}_z"].values) for k in ("ls", "as") if np.isfinite(sub[f"{k}_z"].values).any()]
                     + [np.nanmin(opt[k][1]) for k in ("ls", "as") if opt is not None and np.isfinite(opt[k][1]).any()])
        # and below it room for the legend, in the substrate, where it covers no interface
        ax0.set_ylim(lowest - 0.75 * (top - lowest), top + 0.1 * (top - H))
        ax0.legend(fontsize=8, loc="lower right", ncol=2, framealpha=0.9)
        tr = sub["tpcl_r"].values if "tpcl_r" in sub else np.array([np.nan])
        tz = sub["tpcl_z"].values if "tpcl_z" in sub else np.array([np.nan])
        if np.isfinite(tr).any():
            c = (np.nanmean(tr), np.nanmean(tz))
            w = max(0.6 * (np.nanmax(tr) - np.nanmin(tr)), 0.05 * c[0])
            _zoom(ax1, c, w)
        ax1.set_xlabel("r (µm)")
        ax1.set_ylabel("z (µm)")
        ax1.set_title("contact line region", fontsize=9)
        ax1.set_aspect("equal", adjustable="box")
    _finish(fig, out)


def _inset(ax, shp, half_width_um, *, loc=(0.58, 0.08, 0.38, 0.38), transform=None):
    """Inset magnifying the contact line (nm, relative to the TPCL); ``loc`` in axes fractions
    or, with ``transform=ax.transData``, in data coordinates."""
    import numpy as np

    if not np.isfinite(shp["tpcl"][0]):
        return None
    ins = ax.inset_axes(list(loc), **({"transform": transform} if transform is not None else {}))
    draw_shape(ins, shp, mirror=False, scale=1e3, origin=shp["tpcl"], lw=1.0)
    undeformed(ins, (shp["H"] - shp["tpcl"][1]) * 1e3)
    w = half_width_um * 1e3
    ins.set_xlim(-w, w)
    ins.set_ylim(-w, w)
    ins.set_aspect("equal")
    ins.tick_params(labelsize=8)
    ins.set_xlabel("Δr (nm)", fontsize=8, labelpad=2)
    ins.set_ylabel("Δz (nm)", fontsize=8, labelpad=1)
    return ins


def fig_droplets(ds, nodes, out):
    import matplotlib.pyplot as plt
    import numpy as np

    cases = requested_cases(ds)
    rows: dict[tuple, list] = {}
    for c in cases:  # one row per substrate (and per value of any other swept parameter)
        key = tuple((d, c[d]) for d in case_dims(ds) if d != "volume")
        rows.setdefault(key, []).append(c)
    if not rows:
        return _no_data(out, "no cases")
    rows = dict(list(rows.items())[:6])
    nrows = len(rows)
    ncols = max(len(v) for v in rows.values())
    fig, axes = plt.subplots(nrows, ncols, figsize=(5.0 * ncols, 2.6 * nrows + 0.4), squeeze=False)
    for r, cs in enumerate(rows.values()):
        cs = sorted(cs, key=lambda c: -c["volume"])  # largest left, as in the paper
        for j in range(ncols):
            ax = axes[r, j]
            if j >= len(cs):
                ax.set_visible(False)
                continue
            shp = shape_of(ds, cs[j])
            if shp is None:
                ax.text(0.5, 0.5, "no result", ha="center", transform=ax.transAxes)
                continue
            draw_shape(ax, shp, label=shp["note"] or None)
            undeformed(ax, shp["H"])
            R = _global_limits(ax, [shp], pad_below=1.8)  # room for the inset below the interfaces
            ax.set_xlabel("r (µm)")
            ax.set_ylabel("z (µm)")
            ax.set_title(f"{case_label(ds, cs[j], skip=['volume'])}, V = {cs[j]['volume']:g} µm³, R = {R:.3g} µm",
                         fontsize=9)
            # the inset sits in the substrate below the lowest interface point, so that it covers
            # neither contact line nor the indentation
            bottom, _ = ax.get_ylim()
            lowest = min(np.nanmin(shp[k][1]) for k in ("ls", "as") if np.isfinite(shp[k][1]).any())
            room = lowest - bottom
            _inset(ax, shp, max(0.06 * R, 0.01), loc=(0.2 * R, bottom + 0.2 * room, 1.1 * R, 0.74 * room),
                   transform=ax.transData)
            if shp["note"]:
                ax.legend(fontsize=8, loc="upper left")
    _finish(fig, out)


def _other_cases(ds, dim):
    """Groups of requested cases that differ only in ``dim``."""
    groups: dict[tuple, list] = {}
    for c in requested_cases(ds):
        key = tuple((d, c[d]) for d in case_dims(ds) if d != dim)
        groups.setdefault(key, []).append(c)
    return [g for g in groups.values() if len(g) >= 2] or list(groups.values())


def fig_compare(ds, nodes, out, dim):
    import matplotlib.pyplot as plt
    import numpy as np

    groups = _other_cases(ds, dim)[:4]
    if not groups:
        return _no_data(out, "no cases")
    ncols = 3 if dim == "H" else 2
    fig, axes = plt.subplots(len(groups), ncols, figsize=(12.0 + 4.0 * (ncols - 2), 3.6 * len(groups)),
                             squeeze=False, gridspec_kw={"width_ratios": [1.8, 1, 1][:ncols]})
    colors = plt.get_cmap("tab10")
    for row, group in zip(axes, groups):
        ax0, ax1 = row[0], row[1]
        row = row[:2]
        group = sorted(group, key=lambda c: c[dim])
        shapes = [(c, shape_of(ds, c)) for c in group]
        shapes = [(c, s) for c, s in shapes if s is not None]
        if not shapes:
            ax0.text(0.5, 0.5, "no result", ha="center", transform=ax0.transAxes)
            continue
        if dim == "H":  # measure against the deformed far-field surface (the base), else H
            for _, shp in shapes:
                shp["base"] = shp["z_far"] if np.isfinite(shp.get("z_far", math.nan)) else shp["H"]
        for i, (c, shp) in enumerate(shapes):
            z_off = shp["base"] if dim == "H" else 0.0
            lab = case_label(ds, c, skip=[d for d in case_dims(ds) if d != dim]) or f"{dim} = {c[dim]}"
            if shp["note"]:
                lab += f" ({shp['note']})"
            for ax in row:
                draw_shape(ax, shp, color=colors(i), mirror=ax is ax0, z_offset=z_off, label=lab, lw=1.3)
        ref = shapes[0][1]
        base = 0.0 if dim == "H" else ref["H"]
        for ax in row:
            undeformed(ax, base)
        R = _global_limits(ax0, [dict(shp, H=shp["base"]) if dim == "H" else shp for _, shp in shapes],
                           z_offset=dim == "H")
        ax0.set_xlabel("r (µm)")
        ax0.set_ylabel("z − z_base (µm)" if dim == "H" else "z (µm)")
        title = case_label(ds, group[0], skip=[dim])
        ax0.set_title(f"{title}: global shape", fontsize=9)
        ax0.legend(fontsize=8, loc="upper right")
        # magnified: contact line region (theta_s: a few nm; G: about 3x; H: the indentation)
        tp = ref["tpcl"]
        z_off = ref["base"] if dim == "H" else 0.0
        if dim == "theta_s":
            w = 0.03
        elif dim == "G":
            w = R / 3.0
        else:
            w = 0.15 * R
        if np.isfinite(tp[0]):
            _zoom(ax1, (tp[0], tp[1] - z_off), w, aspect=0.6)
            ax1.set_aspect("equal", adjustable="box")
        ax1.set_xlabel("r (µm)")
        ax1.set_ylabel("z − z_base (µm)" if dim == "H" else "z (µm)")
        ax1.set_title("magnified near the contact line", fontsize=9)
        if dim == "H":  # third panel: the indentation of Γ_ls below the droplet, in nm
            ax2 = axes[list(map(id, axes[:, 0])).index(id(ax0)), 2]
            lo, hi = np.inf, -np.inf
            for i, (c, shp) in enumerate(shapes):
                r, z = shp["ls"]
                dz = (z - shp["base"]) * 1e3
                ax2.plot(r, dz, color=colors(i), label=f"H = {c['H']:g} µm")
                inside = np.isfinite(dz) & (r <= 0.8 * R)
                if inside.any():
                    lo, hi = min(lo, dz[inside].min()), max(hi, dz[inside].max())
            ax2.axhline(0.0, color="k", ls=":", lw=0.8)
            ax2.set_xlim(0, 0.8 * R)
            if np.isfinite(lo):
                pad = 0.15 * (hi - lo) + 1.0
                ax2.set_ylim(lo - pad, max(hi, 0.0) + pad)
            ax2.set_xlabel("r (µm)")
            ax2.set_ylabel("z − z_base of Γ_ls (nm)")
            ax2.set_title("indentation below the droplet", fontsize=9)
            ax2.legend(fontsize=8)
        if dim == "theta_s":
            ax1.set_xlabel("r (µm)")
    _finish(fig, out)


def _substrate_path(shp):
    """The deformed substrate near the surface as a closed polygon (µm): Γ_ls from the axis to
    the contact line, Γ_as to the outer wall, then down and back below the lowest point."""
    import numpy as np
    from matplotlib.path import Path

    r_ls, z_ls = (np.asarray(a) for a in shp["ls"])
    r_as, z_as = (np.asarray(a) for a in shp["as"])
    ok_ls, ok_as = np.isfinite(r_ls) & np.isfinite(z_ls), np.isfinite(r_as) & np.isfinite(z_as)
    r_ls, z_ls, r_as, z_as = r_ls[ok_ls], z_ls[ok_ls], r_as[ok_as], z_as[ok_as]
    if r_ls.size and r_ls[0] > r_ls[-1]:  # from the axis to the contact line
        r_ls, z_ls = r_ls[::-1], z_ls[::-1]
    if r_as.size and r_as[0] > r_as[-1]:  # from the contact line to the wall
        r_as, z_as = r_as[::-1], z_as[::-1]
    r, z = np.concatenate([r_ls, r_as]), np.concatenate([z_ls, z_as])
    bottom = np.nanmin(z) - 1.0 - abs(np.nanmax(z))
    verts = np.column_stack([np.concatenate([r, [r[-1], r[0]]]), np.concatenate([z, [bottom, bottom]])])
    return Path(verts)


def _stretch_map(ax, f, shp, tp, window_nm):
    """Colour map of the stored substrate stretch within ``window_nm`` of the contact line, with
    its 1.1 contour; triangles outside the deformed substrate are masked. Returns the mappable."""
    import matplotlib.tri as mtri
    import numpy as np

    from softdrop.core.output import STRETCH_THRESHOLD

    rr, zz, vv = (np.asarray(f[n].values, float) for n in ("opt_stretch_r", "opt_stretch_z", "opt_stretch"))
    x, y = (rr - tp[0]) * 1e3, (zz - tp[1]) * 1e3
    near = np.isfinite(x) & np.isfinite(y) & np.isfinite(vv) & (np.abs(x) < 1.6 * window_nm) & (np.abs(y) < 1.6 * window_nm)
    if near.sum() < 3:
        return None
    x, y, v = x[near], y[near], vv[near]
    tri = mtri.Triangulation(x, y)
    centroids = np.column_stack([x[tri.triangles].mean(1) / 1e3 + tp[0], y[tri.triangles].mean(1) / 1e3 + tp[1]])
    tri.set_mask(~_substrate_path(shp).contains_points(centroids))
    # the colour range spans 1 to twice the threshold's excess: lighter colours above 1.1, as in
    # the paper; larger values (the singular contact point) saturate
    levels = np.linspace(min(1.0, float(np.nanmin(v))), 1.0 + 2 * (STRETCH_THRESHOLD - 1.0), 21)
    cs = ax.tricontourf(tri, np.clip(v, levels[0], levels[-1]), levels=levels, cmap="magma")
    if (v > STRETCH_THRESHOLD).any():
        ax.tricontour(tri, v, levels=[STRETCH_THRESHOLD], colors="c", linewidths=1.2)
    return cs


def fig_stretch(ds, nodes, out):
    """The paper's stretch map (appendix figure): sqrt(tr(FᵀF)/3) of the substrate within
    150 nm of the contact line, its 1.1 contour, a 100 nm bar; one panel per requested case."""
    import matplotlib.pyplot as plt
    import numpy as np
    from matplotlib.lines import Line2D

    cases = requested_cases(ds)[:MAX_PANELS]
    if not cases:
        return _no_data(out, "no cases")
    fig, axes = _grid(len(cases), ncols_max=3, size=(5.6, 5.0))
    w = 150.0  # nm half-width of the window
    for ax, case in zip(axes, cases):
        shp = shape_of(ds, case)
        if shp is None:
            ax.text(0.5, 0.5, "no result", ha="center", transform=ax.transAxes)
            continue
        tp = shp["tpcl"]
        cs = None
        if nodes is not None and "opt_stretch" in nodes and shp["optimised"]:
            cs = _stretch_map(ax, nodes.sel(case), shp, tp, w)
        if cs is not None:
            bar = fig.colorbar(cs, ax=ax, label="√(tr(FᵀF)/3), saturated above", shrink=0.8, format="%.2f")
            bar.set_ticks(np.linspace(cs.levels[0], cs.levels[-1], 5))
        draw_shape(ax, shp, mirror=False, scale=1e3, origin=tp, lw=1.2)
        sr = shp.get("stretch_radius", math.nan)
        if np.isfinite(sr):
            text = f"stretch > 1.1 within {sr * 1e3:.3g} nm"
        else:
            text = "stretch > 1.1: not resolved by the mesh"
        handles = [Line2D([], [], color="c", lw=1.2, label=text)]
        if cs is None:
            handles.append(Line2D([], [], color="none", label="(no stretch field stored for this shape)"))
        x0, y0 = 0.9 * w - 100, 0.55 * w  # in the air, above Γ_as
        ax.plot([x0, x0 + 100], [y0, y0], "k-", lw=3, solid_capstyle="butt")
        ax.text(x0 + 50, y0 + 0.04 * w, "100 nm", ha="center", va="bottom", fontsize=8)
        undeformed(ax, (shp["H"] - tp[1]) * 1e3)
        ax.set_xlim(-w, w)
        ax.set_ylim(-w, w)
        ax.set_aspect("equal")
        ax.set_xlabel("r − r_TPCL (nm)")
        ax.set_ylabel("z − z_TPCL (nm)")
        note = f", {shp['note']}" if shp["note"] else ""
        ax.set_title(_wrap(f"{case_label(ds, case, full=True)}, r_TPCL = {tp[0]:.3g} µm{note}", 50), fontsize=9)
        ax.legend(handles=handles, fontsize=8, loc="upper left", framealpha=0.85)
        if cs is not None:  # the region above 1.1 magnified, away from the contact line
            ins = ax.inset_axes([0.64, 0.03, 0.33, 0.33])
            _stretch_map(ins, nodes.sel(case), shp, tp, 20.0)
            draw_shape(ins, shp, mirror=False, scale=1e3, origin=tp, lw=1.0)
            ins.plot([4, 14], [15, 15], "k-", lw=2.5, solid_capstyle="butt")
            ins.text(9, 16, "10 nm", ha="center", va="bottom", fontsize=8)
            ins.set_xlim(-20, 20)
            ins.set_ylim(-20, 20)
            ins.set_aspect("equal")
            ins.set_xticks([])
            ins.set_yticks([])
    _finish(fig, out)


def fig_intro(ds, nodes, out):
    import matplotlib.pyplot as plt
    import numpy as np

    cases = sorted(requested_cases(ds), key=lambda c: -c["volume"])[:4]
    shapes = [(c, shape_of(ds, c)) for c in cases]
    shapes = [(c, s) for c, s in shapes if s is not None]
    if not shapes:
        return _no_data(out, "no cases")
    for _, shp in shapes:  # heights above the deformed far-field surface (else above H)
        shp["base"] = shp["z_far"] if np.isfinite(shp.get("z_far", math.nan)) else shp["H"]
    n = len(shapes)
    fig = plt.figure(figsize=(4.4 * n, 7.0))
    gs = fig.add_gridspec(2, n, height_ratios=[1, 1])
    top = fig.add_subplot(gs[0, :])
    radii = [s["tpcl"][0] if np.isfinite(s["tpcl"][0]) else 1.0 for _, s in shapes]
    gap = 0.8
    x, xs = 0.0, []
    for i, R in enumerate(radii):
        if i:
            x += radii[i - 1] + gap + R
        xs.append(x)
    for (c, shp), x0, R in zip(shapes, xs, radii):
        draw_shape(top, shp, origin=(-x0, 0.0), z_offset=shp["base"], tpcl=False)
        top.text(x0, -0.35, f"R ≈ {R * 1e3:.3g} nm" if R < 1 else f"R ≈ {R:.3g} µm", ha="center", fontsize=8)
    undeformed(top, 0.0)
    top.set_xlim(-radii[0] - 0.5, xs[-1] + radii[-1] + 0.5)
    top.set_ylim(-0.6, max(2.4, 1.1 * max(np.nanmax(s["al"][1]) - s["base"] for _, s in shapes)))
    top.set_aspect("equal")
    top.set_xlabel("r (µm)")
    top.set_ylabel("z − z_base (µm)")
    top.set_title("all droplets at the same scale (µm)", fontsize=9)
    for i, ((c, shp), R) in enumerate(zip(shapes, radii)):
        ax = fig.add_subplot(gs[1, i])
        unit, sc = ("nm", 1e3) if R < 0.5 else ("µm", 1.0)
        draw_shape(ax, shp, scale=sc, origin=(0.0, shp["base"]))
        undeformed(ax, 0.0)
        zs = np.concatenate([shp[k][1][np.isfinite(shp[k][1]) & (np.abs(shp[k][0]) <= 1.5 * R)]
                             for k in ("al", "ls", "as")])
        lo, hi = ((zs.min() - shp["base"]) * sc, (zs.max() - shp["base"]) * sc) if zs.size else (-1.0, 1.0)
        pad = 0.15 * (hi - lo) + 1e-3 * sc
        ax.set_xlim(-1.5 * R * sc, 1.5 * R * sc)
        ax.set_ylim(min(lo, 0.0) - pad, hi + pad)
        ax.set_aspect("equal")
        ax.set_xlabel(f"r ({unit})")
        ax.set_ylabel(f"z − z_base ({unit})")
        note = f" ({shp['note']})" if shp["note"] else ""
        ax.set_title(_wrap(f"{case_label(ds, c, full=True)}, R ≈ {R * sc:.3g} {unit}{note}", 45), fontsize=9)
    _finish(fig, out)


def draw(kind: str, ds, nodes, out: str) -> None:
    """Draw figure ``kind`` of the study dataset ``ds`` (companion ``nodes``) to ``out``."""
    dim = compared_dim(kind)
    if dim is not None:
        return fig_compare(ds, nodes, out, dim)
    if kind in figures_hypotheses.KINDS:  # issue 11 (softdrop.study.figures_hypotheses)
        return figures_hypotheses.draw(kind, ds, nodes, out)
    from softdrop.study.figures_regime import fig_regime

    figures = {"energy_rx": fig_energy_rx, "shapes_rx": fig_shapes_rx, "droplets": fig_droplets,
               "stretch": fig_stretch, "intro": fig_intro, "regime": fig_regime}
    if kind not in figures:
        raise ValueError(f"unknown figure kind {kind!r}; known: {', '.join(KINDS)}")
    figures[kind](ds, nodes, out)
