#!/usr/bin/env python
"""The optimised observables of a hypotheses study (config/hypotheses.yaml), one row per case, against its base model.

Reads the study dataset only (``results/<study>/<study>.nc``, written by the workflow) and prints, for every
case, the fit status, r_x*, the TPCL elevation above the far field and its ratio to the base model's, the TPCL
shift against the base model (radial Δr, vertical Δz), θ_app, the indentation, and the largest change of the
substrate–air contour (Γ_as, height above its own far field) within 0.3 µm outside the base model's TPCL: the
numbers of docs/hypotheses.md ("Optimised over r_x"). The base model is the case with s = 1, Λ = 0, Υ = γ and the
substrate's own G (softdrop.study.figures_hypotheses.is_base). Lengths in nm, angles in degree.

    .venv/bin/python benchmarks/hypotheses_table.py results/softening/softening.nc results/shuttleworth/shuttleworth.nc
"""

from __future__ import annotations

import argparse
import math

import numpy as np

#: the contour change is measured over this distance outside the base model's TPCL (µm)
CONTOUR_WINDOW = 0.3


def contour(ds, case):
    """(r, z − z_far) of the optimised Γ_as of a case (µm), sorted by r; None without an optimised shape."""
    sub = ds.sel(case)
    if "opt_as_r" not in sub:
        return None
    r, z = (np.asarray(sub[f"opt_as_{k}"].values, float) for k in ("r", "z"))
    ok = np.isfinite(r) & np.isfinite(z)
    if not ok.any():
        return None
    order = np.argsort(r[ok])
    return r[ok][order], z[ok][order] - float(sub["opt_far_field_z"].values)


def contour_change(ds, case, base, r_tpcl: float) -> float:
    """max |Δz| of Γ_as between the case and the base model for r in [r_TPCL, r_TPCL + CONTOUR_WINDOW] (nm)."""
    a, b = contour(ds, case), contour(ds, base)
    if a is None or b is None:
        return math.nan
    r = np.linspace(r_tpcl, r_tpcl + CONTOUR_WINDOW, 301)
    r = r[(r >= max(a[0][0], b[0][0])) & (r <= min(a[0][-1], b[0][-1]))]
    if not r.size:
        return math.nan
    return 1e3 * float(np.max(np.abs(np.interp(r, *a) - np.interp(r, *b))))


def table(path: str) -> None:
    import xarray as xr

    from softdrop.study.figures_hypotheses import hypothesis_groups, hypothesis_label, optimised_observables

    ds = xr.load_dataset(path)
    print(f"\n{path}")
    print(f"{'case':<50} {'fit':<12} {'r_x*/µm':>8} {'elev/nm':>8} {'× base':>7} {'Δr_TPCL':>8} {'Δz_TPCL':>8} "
          f"{'θ_app/°':>8} {'indent/nm':>9} {'max Δz Γas':>10}")
    for base, cases in hypothesis_groups(ds):
        ref = optimised_observables(ds, base) if base is not None else None
        for case in cases:
            obs = optimised_observables(ds, case)
            sub = ds.sel(case)
            fit = str(sub["fit_status"].values) if "fit_status" in sub else "-"
            rx = float(sub["opt_rx"].values) if "opt_rx" in sub else math.nan
            d = {k: (obs[k] - ref[k]) * 1e3 if ref else math.nan for k in ("tpcl_r", "tpcl_z")}
            ratio = obs["tpcl_elevation"] / ref["tpcl_elevation"] if ref else math.nan
            dz = contour_change(ds, case, base, ref["tpcl_r"]) if ref else math.nan
            print(f"{hypothesis_label(ds, case):<50} {fit:<12.12} {rx:8.4f} {1e3 * obs['tpcl_elevation']:8.2f} {ratio:7.3f} "
                  f"{d['tpcl_r']:+8.1f} {d['tpcl_z']:+8.1f} {obs['contact_angle']:8.2f} "
                  f"{1e3 * obs['indentation']:9.1f} {dz:10.1f}")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("datasets", nargs="+", help="study datasets results/<study>/<study>.nc")
    for path in ap.parse_args().datasets:
        table(path)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
