"""``softdrop optimise``: the energy minimum over r_x of one case by an adaptive search.

Instead of a grid of r_x, a fit and an optimum relaxation (rules ``relax``, ``fit``,
``optimum``), a few relaxations chosen one after the other (:mod:`softdrop.core.search`,
:mod:`softdrop.solver.optimum`). Writes the search result (JSON: status, r_x*, its uncertainty,
the iterates) and the optimum relaxation (netCDF; a NaN record with the search status when the
search does not converge). The iterate records in ``--records`` let a killed run resume.
"""

from __future__ import annotations

import argparse
import sys

from softdrop.cli import options
from softdrop.core import registry
from softdrop.core import search as sr


def add_arguments(parser: argparse.ArgumentParser) -> None:
    options.add_parameters(parser, [p for p in registry.PARAMETERS if p.name != "rx"])
    options.add_mesh_options(parser)
    parser.add_argument("--energy", choices=registry.ENERGY_VARIANTS, default=registry.ENERGY_VARIANTS[0],
                        help="substrate energy variant")
    parser.add_argument("--max-steps", type=int, default=200, help="cap on pseudo-time steps per relaxation")
    parser.add_argument("--max-wall", type=float, default=float("inf"), metavar="s", help="cap on wall time per relaxation")
    parser.add_argument("--linear-solver", choices=registry.LINEAR_SOLVERS, default=registry.LINEAR_SOLVERS[0])
    parser.add_argument("--scheme", choices=registry.SCHEMES, default=registry.SCHEMES[0])
    options.add_orientation_barrier(parser)
    parser.add_argument("--search", choices=("energy", "derivative"), default="derivative",
                        help="secant method on dE/dr_x (the configurational force, default) or search on the energies "
                             "alone (least-squares parabola/cubic); docs/numerics.md 'Optimum search'")
    parser.add_argument("--max-relaxations", type=int, default=sr.Settings.max_relaxations,
                        help=f"budget of relaxations (default {sr.Settings.max_relaxations})")
    parser.add_argument("--rtol", type=float, default=None,
                        help="stop when the next step is below rtol·r_cap (default: 5e-5 derivative, 1e-4 energy)")
    parser.add_argument("--cold", action="store_true", help="no warm starts (every iterate from the far-field state)")
    parser.add_argument("--records", required=True, metavar="DIR", help="directory of the iterate records (resume)")
    parser.add_argument("--result", required=True, metavar="FILE.json", help="search result")
    parser.add_argument("--out", required=True, metavar="FILE.nc", help="the optimum relaxation (netCDF)")
    parser.add_argument("--fields", metavar="DIR", help="also write the optimum's ParaView fields")
    parser.add_argument("--quiet", action="store_true", help="no relaxation progress output")


#: default stopping tolerance per mode: the energy mode's iterates close in on a minimum where the
#: energy differences are small; 1e-4 r_cap is half the 0.02 % asked of the search
RTOL = {"derivative": sr.RTOL, "energy": 1e-4}


def run(args: argparse.Namespace) -> int:
    try:
        if args.max_steps < 1:
            raise ValueError(f"max_steps must be at least 1, got {args.max_steps}")
        settings = sr.Settings(rtol=RTOL[args.search] if args.rtol is None else args.rtol,
                               max_relaxations=args.max_relaxations, use_derivative=args.search == "derivative")
        values = options.parameter_values(args, [p for p in registry.PARAMETERS if p.name != "rx"])
        mesh = {name: getattr(args, name) for name in ("initial_shape", "resolution", *registry.MESH_SIZES)}
        kwargs = {**values, **mesh, "energy": args.energy, "max_steps": args.max_steps, "max_wall": args.max_wall,
                  "linear_solver": args.linear_solver, "scheme": args.scheme,
                  "orientation_barrier": args.orientation_barrier}
        from softdrop.solver.optimum import case_prior

        r_cap, _ = case_prior(kwargs)
        from softdrop.solver.case import CaseSpec

        spec = CaseSpec.create(**kwargs, rx=r_cap)  # every parameter checked before any relaxation
        if args.search == "derivative":
            from softdrop.solver.shape_derivative import unsupported

            why = unsupported(spec.softening, spec.surface)
            if why is not None:
                raise ValueError(f"--search derivative needs the configurational force, which is not dE/dr_x here: "
                                 f"{why}; use --search energy or an r_x grid")
    except ValueError as err:
        print(f"softdrop optimise: error: {err}", file=sys.stderr)
        return 2
    from softdrop.core.output import failure_dataset, write_netcdf
    from softdrop.solver.optimum import run_search, write_result

    res, ds = run_search(kwargs, args.records, settings, warm=not args.cold, quiet=args.quiet,
                         fields_dir=args.fields)
    if ds is None:
        status = f"not relaxed: search status {res.status}: {res.message}"
        write_netcdf(failure_dataset(status, values), args.out)
        print(f"WARNING: {status}; recorded as a NaN case: {args.out}", file=sys.stderr)
    else:
        write_netcdf(ds, args.out)
    write_result(res, args.result)
    print(f"{res.status}: r_x* = {res.rx_opt:.6g} ± {res.rx_uncertainty:.2g} µm after {res.n_relaxations} "
          f"relaxations ({res.n_newton} Newton iterations); wrote {args.result} and {args.out}")
    return 0
