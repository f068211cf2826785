#!/usr/bin/env python
"""How much a relaxation's cost scatters with the last digits of its input.

Relaxes one case (`softdrop.solver.case.run_case`, from the far field) at each of a list of G that differ in their
last digits and prints, per run, the status, Newton iterations, rejected steps and the stationary state's energy (fJ), apparent angle (°)
and TPCL elevation (nm); then the range and median of the Newton count and the spread of the energy. A state that
is the same to its printed digits with a Newton count that is not says that the cost is a chaotic function of the
input: a remedy for a costly case must then be compared on such an ensemble, not on one run.

Measured in docs/numerics.md, "The corner's cost is chaotic in its input": the thin layer's corner (the defaults
below; hybrid H/R = 0.05, R/ℓ = 0.032, r_x = R) takes 160–325 Newton iterations over nine G within 2e-6 of each
other, the paper's reference case (``--volume 0.85 --H 7 --G 224``) 28 at every one.

Usage::

    .venv/bin/python benchmarks/corner_scatter.py                      # the corner case, 9 runs, minutes
    .venv/bin/python benchmarks/corner_scatter.py --volume 0.85 --H 7 --G 224 224.0002 224.0004 224.0008
"""

from __future__ import annotations

import argparse
import statistics

#: R/ℓ = 0.032 for the hybrid tensions (γ_al = 18.8 mN/m), perturbed by parts in 10⁷
CORNER_G = [0.5945080, 0.5945082, 0.5945084, 0.5945086, 0.59450864, 0.5945088, 0.5945090, 0.5945095, 0.5945100]


def main() -> None:
    from corner_front import add_case_arguments  # the sibling script (benchmarks/ is sys.path[0])

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    add_case_arguments(parser, nargs="+", default=CORNER_G, help="kPa, one run each")
    parser.add_argument("--resolution", default="default")
    parser.add_argument("--max-steps", type=int, default=400)
    args = parser.parse_args()

    import dolfinx_solver  # noqa: F401  (before dolfinx and petsc4py)

    from softdrop.solver.case import CaseSpec, run_case

    print(f"{'G (kPa)':>12} {'status':<10} {'Newton':>6} {'rejected':>8} {'energy (fJ)':>15} {'theta_app':>9} "
          f"{'elev (nm)':>9}")
    newton, energy = [], []
    for G in args.G:
        spec = CaseSpec.create(args.substrate, args.volume, args.rx, G=G, H=args.H, theta_s=args.theta_s,
                               resolution=args.resolution, max_steps=args.max_steps)
        ds, _, result = run_case(spec, quiet=True)
        newton.append(result.n_newton)
        energy.append(float(ds["energy"]))
        print(f"{G:12.9g} {result.status[:10]:<10} {result.n_newton:6d} {result.n_rejected:8d} {energy[-1]:15.6f} "
              f"{float(ds['contact_angle']):9.3f} {1e3 * float(ds['tpcl_elevation']):9.2f}")
    print(f"Newton iterations: {min(newton)}–{max(newton)}, median {statistics.median(newton):g}; "
          f"energy spread {max(energy) - min(energy):.2e} fJ over a relative change of G of "
          f"{max(args.G) / min(args.G) - 1:.1e}")


if __name__ == "__main__":
    main()
