#!/usr/bin/env python
"""The substrate under the droplet on the axis, from relaxation files (the soft thin-layer corner).

On a thin layer bonded to the wafer at R/ℓ ≪ 1 the droplet's Laplace pressure p ≫ G squeezes the layer
under it into a film stretched radially (docs/numerics.md, "The film on the axis"). For each
relaxation file (`softdrop relax --out`, or a study's `results/<study>/relax/**/rx*.nc`) this prints
G (kPa), H and r_x (µm), status, Newton iterations, p (kPa), p/G and (p/G)^½, the film on the axis
h₀ = the height of the liquid–substrate interface there above the wafer (µm) and h₀/H, the area stretch
a₀ of that interface on the axis (its radial and hoop stretch are equal there, √a₀), 1/a₀ (the film's
h₀/H if every column under the axis were stretched like its top), and the barrier energy (fJ) and
`min_orientation` of the state.

Usage::

    .venv/bin/python benchmarks/corner_film.py chain/h03-*.nc
    .venv/bin/python benchmarks/corner_film.py results/regime_corner/relax/SG186/V0.85738_H0.3_G*_ts0/rx0.46.nc
"""

from __future__ import annotations

import argparse
import math

import numpy as np


def axis_film(ds) -> dict[str, float]:
    """The film on the axis of one relaxation Dataset: h₀ (µm, the liquid–substrate interface's
    height on the axis above the wafer, ``far_field_z − indentation``), a₀ (that interface's area
    stretch there, ``ls_stretch`` at ``ls_R0`` = 0), the pressure ratio p/G, and the case's G (kPa),
    H, r_x (µm) and ϑ_s (°)."""
    G = float(ds["G"])  # the case parameters are scalar coordinates of a relaxation file
    axis = int(np.abs(ds["ls_R0"].values).argmin())
    return {
        "G": G,
        "H": float(ds["H"]),
        "rx": float(ds["rx"]),
        "theta_s": float(ds["theta_s"]),
        "p_over_G": float(ds["pressure"]) / G,
        "h0": float(ds["far_field_z"] - ds["indentation"]),
        "a0": float(ds["ls_stretch"][axis]),
    }


def main(argv=None):
    import xarray as xr

    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("files", nargs="+", help="relaxation files (netCDF)")
    args = p.parse_args(argv)
    print(f"{'G/kPa':>10} {'H/um':>6} {'rx/um':>7} {'ts/deg':>6} {'status':>10} {'newton':>6} {'p/kPa':>7} {'p/G':>8} "
          f"{'(p/G)^.5':>8} {'h0/um':>9} {'h0/H':>8} {'a0^.5':>7} {'1/a0':>8} {'barrier/fJ':>10} {'min_orient':>10}")
    rows = []
    for path in args.files:
        with xr.open_dataset(path) as ds:
            film = axis_film(ds)
            film.update(status=ds.attrs.get("status", "?").split(":")[0][:10], newton=int(ds["n_newton"]),
                        pressure=float(ds["pressure"]), barrier=float(ds["energy_barrier"]),
                        orientation=float(ds["min_orientation"]))
        rows.append(film)
    for f in sorted(rows, key=lambda f: (f["theta_s"], f["H"], -f["G"], f["rx"])):
        print(f"{f['G']:10.4g} {f['H']:6.3g} {f['rx']:7.4g} {f['theta_s']:6.3g} {f['status']:>10} {f['newton']:6d} {f['pressure']:7.3f} "
              f"{f['p_over_G']:8.1f} {math.sqrt(f['p_over_G']):8.2f} {f['h0']:9.3g} {f['h0'] / f['H']:8.4f} "
              f"{math.sqrt(f['a0']):7.2f} {1 / f['a0']:8.4f} {f['barrier']:10.2g} {f['orientation']:10.3f}")


if __name__ == "__main__":
    main()
