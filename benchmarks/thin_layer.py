#!/usr/bin/env python
"""Mesh convergence of a droplet on a thin layer (the regime study's H/R = 0.05 panel).

The presets keep ``FAR_FIELD_ELEMENTS_PER_H`` = 2 elements across a layer thinner than the
droplet (softdrop.solver.mesh). This relaxes one case of the H/R panel with every size of the
preset capped at H/k for k elements across the layer, and, with ``--tip-only``, with only the
contact-point size h_min capped (the layer keeps its preset sizes). Prints per k: status, Newton
iterations, DOFs, wall time, the physical energy (fJ), the apparent angle (°), TPCL elevation and
indentation (µm) and ``min_orientation`` (≤ 0: a substrate cell folded between its quadrature
points). Numbers: docs/numerics.md, "The thin layer's mesh error".

Usage::

    .venv/bin/python benchmarks/thin_layer.py                       # hybrid R/ℓ = 0.1, H/R = 0.05, r_x = 0.75 R; k = 2 4 8
    .venv/bin/python benchmarks/thin_layer.py --theta-s 40 --elements-per-H 2 4
    .venv/bin/python benchmarks/thin_layer.py --tip-only --elements-per-H 2 8
"""

from __future__ import annotations

import argparse
import time

VOLUME = 0.85738  # µm³: the rigid cap of base radius R = 1 µm at SG186's Young angle


def parse_args(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--G", type=float, default=1.88, help="kPa (1.88: R/ℓ = 0.1 for the hybrid tensions)")
    p.add_argument("--H", type=float, default=0.05, help="µm")
    p.add_argument("--rx", type=float, default=0.75, help="µm")
    p.add_argument("--L", type=float, default=3.09, help="µm (the study's L for the H/R panel)")
    p.add_argument("--theta-s", type=float, default=0.0)
    p.add_argument("--resolution", default="default", choices=("coarse", "default", "fine"))
    p.add_argument("--elements-per-H", type=float, nargs="+", default=[2.0, 4.0, 8.0])
    p.add_argument("--tip-only", action="store_true", help="cap h_min only")
    p.add_argument("--max-steps", type=int, default=400)
    return p.parse_args(argv)


def main(argv=None):
    args = parse_args(argv)
    import dolfinx_solver  # noqa: F401  (must precede dolfinx)
    from mpi4py import MPI

    from softdrop.solver.case import CaseSpec, run_case

    case = dict(substrate="SG186", volume=VOLUME, rx=args.rx, H=args.H, L=args.L, G=args.G, theta_s=args.theta_s,
                resolution=args.resolution, max_steps=args.max_steps)
    preset = CaseSpec.create(**case).resolution
    print(f"# SG186 V = {VOLUME} µm³, r_x = {args.rx} µm, H = {args.H} µm, L = {args.L} µm, G = {args.G} kPa, "
          f"ϑs = {args.theta_s}°, {args.resolution} (h_min {preset.h_min:.3g}, h_interface {preset.h_interface:.3g}, "
          f"h_far {preset.h_far:.3g} µm){', h_min capped only' if args.tip_only else ''}")
    print(f"{'k':>4} {'h_min':>8} {'h_far':>8} {'status':>10} {'newton':>6} {'dofs':>7} {'wall/s':>7} "
          f"{'E_phys/fJ':>13} {'theta_app':>9} {'elev/um':>8} {'indent/um':>9} {'orient':>8}")
    for k in args.elements_per_H:
        cap = args.H / k
        sizes = {"h_min": min(preset.h_min, cap)}
        if not args.tip_only:
            sizes.update(h_interface=min(preset.h_interface, cap), h_far=min(preset.h_far, cap))
        spec = CaseSpec.create(**case, **sizes)
        t0 = time.perf_counter()
        ds, _, result = run_case(spec, comm=MPI.COMM_SELF, quiet=True)
        wall = time.perf_counter() - t0
        print(f"{k:4g} {spec.resolution.h_min:8.3g} {spec.resolution.h_far:8.3g} {result.status.split(':')[0]:>10} "
              f"{result.n_newton:6d} {int(ds.n_dofs):7d} {wall:7.1f} {float(ds.energy_physical):13.6f} "
              f"{float(ds.contact_angle):9.4f} {float(ds.tpcl_elevation):8.5f} {float(ds.indentation):9.5f} "
              f"{float(ds.min_orientation):8.3g}", flush=True)


if __name__ == "__main__":
    main()
