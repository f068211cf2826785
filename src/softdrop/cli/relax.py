"""``softdrop relax``: one stationary droplet, written to a netCDF file."""

from __future__ import annotations

import argparse
import sys

from softdrop.cli import options
from softdrop.core import registry


def add_arguments(parser: argparse.ArgumentParser) -> None:
    options.add_parameters(parser)
    options.add_mesh_options(parser)
    parser.add_argument("--energy", choices=registry.ENERGY_VARIANTS, default=registry.ENERGY_VARIANTS[0],
                        help="substrate energy variant")
    parser.add_argument("--mesh", metavar="FILE", help="reference mesh from `softdrop mesh` (default: mesh in memory)")
    parser.add_argument("--max-steps", type=int, default=200, help="cap on pseudo-time steps")
    parser.add_argument("--max-wall", type=float, default=float("inf"), metavar="s", help="cap on wall time")
    parser.add_argument("--linear-solver", choices=registry.LINEAR_SOLVERS, default=registry.LINEAR_SOLVERS[0])
    parser.add_argument("--scheme", choices=registry.SCHEMES, default=registry.SCHEMES[0],
                        help="one Newton iteration per Kelvin–Voigt step (default) or full minimisation of each step")
    options.add_orientation_barrier(parser)
    parser.add_argument("--quiet", action="store_true", help="no progress output")
    parser.add_argument("--out", required=True, metavar="FILE.nc", help="netCDF output")
    parser.add_argument("--save-state", action="store_true", help="also store the final displacement in the "
                        "output's netCDF group `state`, for --warm-start of other relaxations")
    parser.add_argument("--warm-start", metavar="FILE.nc", help="start from the state stored in FILE.nc by --save-state "
                        "(a relaxation of the same V, r_x, H and L, e.g. the neighbour in G: continuation); the "
                        "far-field start if that relaxation did not converge or the warm start does not")
    parser.add_argument("--fallback-start", metavar="FILE.nc", help="if the relaxation does not converge, relax again "
                        "from the state stored in FILE.nc by --save-state (a converged relaxation of the same V, H and "
                        "L; r_x may differ: the optimum at r_x* falls back on the nearest converged grid point, on that relaxation's "
                        "mesh with its contact point moved to r_x*)")
    parser.add_argument("--fields", metavar="DIR", help="also write ParaView folders (VTX): displacement, subdomain "
                        "tags, the substrate's stretch; written together with --out (both or neither)")


def run(args: argparse.Namespace) -> int:
    from softdrop.core.atomic import writable_problem

    try:
        for option, path, directory in (("--out", args.out, False), ("--fields", args.fields, True)):
            problem = None if path is None else writable_problem(path, directory=directory)
            if problem:
                raise ValueError(f"{option}: cannot write {path}: {problem}")
        if args.max_steps < 1:
            raise ValueError(f"max_steps must be at least 1, got {args.max_steps}")
        spec = options.case_spec(args, energy=args.energy, max_steps=args.max_steps, max_wall=args.max_wall,
                                 linear_solver=args.linear_solver, scheme=args.scheme,
                                 orientation_barrier=args.orientation_barrier)
    except ValueError as err:
        print(f"softdrop relax: error: {err}", file=sys.stderr)
        return 2
    from softdrop.solver.case import run_case
    from softdrop.solver.fields import write_outputs
    from softdrop.solver.warmstart import relax_from_state, relax_with_fallback, saved_state

    def relax():
        if args.warm_start:
            return relax_from_state(spec, args.warm_start, msh=args.mesh, quiet=args.quiet)
        return run_case(spec, msh=args.mesh, quiet=args.quiet)

    try:
        if args.fallback_start:
            ds, model, result = relax_with_fallback(spec, args.fallback_start, relax, msh=args.mesh, quiet=args.quiet)
        else:
            ds, model, result = relax()
    except ValueError as err:  # e.g. a mesh file made for another geometry
        print(f"softdrop relax: error: {err}", file=sys.stderr)
        return 2
    state = saved_state(spec, model, result) if args.save_state else None
    try:
        write_outputs(ds, args.out, model, args.fields, state=state)
    except OSError as err:  # e.g. the disk filled up: neither output is left behind
        print(f"softdrop relax: error: writing --out {args.out}"
              + (f" and --fields {args.fields}" if args.fields else "") + f" failed: {err}", file=sys.stderr)
        return 1
    if model.mesh.comm.rank == 0:
        v = ds
        print(
            f"{result.status}: energy {float(v.energy):.6f} fJ, TPCL elevation {1e3 * float(v.tpcl_elevation):.2f} nm, "
            f"indentation {1e3 * float(v.indentation):.2f} nm, contact angle {float(v.contact_angle):.3f}°, "
            f"{result.n_newton} Newton iterations, {result.wall_time:.1f} s"
        )
        print(f"wrote {args.out}" + (f" and fields in {args.fields}" if args.fields else ""))
    return 0
