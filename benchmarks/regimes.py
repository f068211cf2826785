#!/usr/bin/env python
"""Relaxations across the elastocapillary regime map (issue 8, "Benchmark").

A case is given by R/ℓ (ℓ = γ_al/G the elastocapillary length), H/R and the tension set
(``hybrid``: the substrate's own tensions, ϑ_s = 0; ``neumann``: the Neumann construction with
ϑ_s = 40° at the same Young angle). The droplet is the rigid cap of base radius R = r_x at Young's
angle (R = 1 µm unless the point says otherwise), G = (R/ℓ)·γ_al/R and H = (H/R)·R; L, the mesh
and every solver setting are at their defaults. Prints, per relaxation as it finishes: status,
Newton iterations, accepted/rejected steps, wall time, DOFs, volume error, apparent angle,
indentation/R, TPCL elevation/R, pressure·R/γ_al and the substrate's min_orientation (≤ 0: a P2 cell folded
between its quadrature points).

* ``--points`` (default): about ten fixed points spread over the map, plus the paper's reference
  case and its 13 nm lens at r_x = 0.3 r_cap.
* ``--grid``: every combination of ``--R-over-ell`` and ``--H-over-R`` for both tension sets.

Usage::

    .venv/bin/python benchmarks/regimes.py [--resolution coarse|default|fine] [--points | --grid]
        [--R-over-ell 1e-3 1e-2 ...] [--H-over-R 0.05 1 20] [--sets hybrid neumann] [--verbose]
"""

from __future__ import annotations

import argparse
import math
import sys
import time

#: name -> (R/ℓ, H/R, tension set, R in µm); ``reference`` and ``lens13`` are the paper's cases.
POINTS = {
    "rigid": (1e3, 7.0, "hybrid", 1.0),
    "stiff-thin": (1e2, 0.05, "hybrid", 1.0),
    "paper-like": (10.0, 7.0, "neumann", 1.0),
    "moderate-thick": (1.0, 20.0, "hybrid", 1.0),
    "moderate-thin": (1.0, 0.05, "neumann", 1.0),
    "soft": (0.1, 5.0, "hybrid", 1.0),
    "lens": (1e-2, 1.0, "neumann", 1.0),
    "lens-thin": (1e-3, 0.05, "hybrid", 1.0),
    "lens-thick": (1e-3, 20.0, "neumann", 1.0),
    "engulfed": (1e-3, 2.0, "hybrid", 1.0),
}
#: The paper's cases: (substrate, V / µm³, r_x / µm, keywords).
PAPER = {
    "reference": ("SG186", 0.85, 1.0, {}),
    "lens13 (0.3 r_cap)": ("SG186", 1.88e-6, 0.3 * 0.0130, {"max_steps": 1000}),
}
NEUMANN_THETA_S = 40.0


def parse_args(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--resolution", default="default", choices=("coarse", "default", "fine"))
    mode = p.add_mutually_exclusive_group()
    mode.add_argument("--points", action="store_true", help="the fixed points (default)")
    mode.add_argument("--grid", action="store_true", help="the grid --R-over-ell × --H-over-R × --sets")
    p.add_argument("--R-over-ell", type=float, nargs="+", default=[1e-3, 1e-2, 1e-1, 1.0, 10.0, 1e2, 1e3])
    p.add_argument("--H-over-R", type=float, nargs="+", default=[0.05, 0.3, 2.0, 20.0])
    p.add_argument("--sets", nargs="+", default=["hybrid", "neumann"], choices=("hybrid", "neumann"))
    p.add_argument("--only", nargs="+", help="only these named points")
    p.add_argument("--verbose", action="store_true", help="step log of every relaxation (stderr)")
    p.add_argument("--orientation-barrier", action=argparse.BooleanOptionalAction, default=True,
                   help="relax with the orientation barrier (the default; softdrop relax --no-orientation-barrier)")
    p.add_argument("--max-steps", type=int, help="cap on pseudo-time steps (default: the solver's, 200)")
    return p.parse_args(argv)


def map_case(r_over_ell: float, h_over_r: float, tension_set: str, R: float, resolution: str, **settings):
    """The CaseSpec of one map point (SG186 tensions, or the Neumann set at ϑ_s = 40°)."""
    from softdrop.core import materials
    from softdrop.core.geometry import cap_volume
    from softdrop.solver.case import CaseSpec

    theta_s = NEUMANN_THETA_S if tension_set == "neumann" else 0.0
    tensions = materials.case_tensions("SG186", theta_s)
    volume = cap_volume(R, R * math.tan(math.radians(tensions.young_angle) / 2))
    G = r_over_ell * tensions.gamma_al / R
    return CaseSpec.create("SG186", volume, R, G=G, H=h_over_r * R, theta_s=theta_s, resolution=resolution, **settings)


HEADER = (f"{'case':>20} {'R/l':>8} {'H/R':>6} {'set':>7} {'status':>10} {'newton':>6} {'steps':>5} {'rej':>4} "
          f"{'wall/s':>7} {'dofs':>7} {'vol_err':>9} {'theta':>7} {'ind/R':>8} {'elev/R':>9} {'pR/g':>7} {'orient':>7}")


def run(name, spec, verbose):
    import dolfinx_solver  # noqa: F401
    from mpi4py import MPI

    from softdrop.solver.case import run_case

    R, ell = spec.geometry.rx, spec.tensions.gamma_al / spec.G
    tension_set = "neumann" if spec.theta_s else "hybrid"
    t0 = time.perf_counter()
    try:
        ds, _, result = run_case(spec, comm=MPI.COMM_SELF, quiet=not verbose)
    except Exception as err:  # a survey: report and go on
        print(f"{name:>20} {R / ell:8.2g} {spec.geometry.H / R:6.3g} {tension_set:>7} error: {err!r}", flush=True)
        return
    v = {k: float(ds[k]) for k in ("volume_error", "contact_angle", "indentation", "tpcl_elevation", "pressure",
                                     "min_orientation")}
    status = "converged" if result.converged else result.status.split(":")[0].split(";")[0]
    print(f"{name:>20} {R / ell:8.2g} {spec.geometry.H / R:6.3g} {tension_set:>7} {status:>10} {result.n_newton:6d} "
          f"{result.n_steps:5d} {result.n_rejected:4d} {time.perf_counter() - t0:7.1f} {int(ds.n_dofs):7d} "
          f"{v['volume_error']:9.1e} {v['contact_angle']:7.2f} {v['indentation'] / R:8.4f} "
          f"{v['tpcl_elevation'] / R:9.2e} {v['pressure'] * R / spec.tensions.gamma_al:7.3f} {v['min_orientation']:7.3f}", flush=True)


def main(argv=None) -> int:
    args = parse_args(argv)
    import dolfinx_solver  # noqa: F401  (must precede dolfinx / petsc4py)

    from softdrop.solver.case import CaseSpec

    print(f"softdrop regime map, resolution {args.resolution}; R = r_x = rigid-cap radius, V its volume, "
          f"everything else at its default", flush=True)
    print(HEADER, flush=True)
    settings = {"orientation_barrier": args.orientation_barrier}
    if args.max_steps is not None:
        settings["max_steps"] = args.max_steps
    if args.grid:
        for tension_set in args.sets:
            for r_over_ell in args.R_over_ell:
                for h_over_r in args.H_over_R:
                    spec = map_case(r_over_ell, h_over_r, tension_set, 1.0, args.resolution, **settings)
                    run("grid", spec, args.verbose)
        return 0
    for name, (substrate, volume, rx, kw) in PAPER.items():
        if args.only and name not in args.only:
            continue
        run(name, CaseSpec.create(substrate, volume, rx, resolution=args.resolution, **{**kw, **settings}), args.verbose)
    for name, (r_over_ell, h_over_r, tension_set, R) in POINTS.items():
        if args.only and name not in args.only:
            continue
        run(name, map_case(r_over_ell, h_over_r, tension_set, R, args.resolution, **settings), args.verbose)
    return 0


if __name__ == "__main__":
    sys.exit(main())
