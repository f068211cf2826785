#!/usr/bin/env python
"""Why a relaxation creeps: the backtracked steps, the energy terms their quadratic model misses,
and where in the substrate their full step folds cells (the soft thin-layer corner).

Relaxes one case (`softdrop.solver.case.run_case`) with the line search wrapped: before each
line search the energy parts (``DropletModel.energy_parts``, the pressure work −p ΔV and the
dissipation) are evaluated along u_n + α δu at α = 0, ±1e-3 and 1 without restoring the volume,
each part's quadratic model along δu taken from the three small α, and the orientation barrier's
factors read at α = 1. For every line search that backtracks it prints τ (capillary times), the
accepted α, the two parts with the largest mismatch |Δ(1) − model(1)| (fJ), and the number and
reference (r, z) range (µm) of the substrate cells whose smallest barrier factor falls below ε/2
at the full step. Then the count of backtracks per largest-mismatch part, and the liquid–substrate
interface of the stationary state (deformed r, z in µm, nine points from the axis to the tip).

The instrument of docs/numerics.md, "What the thin layer's creep is: a draining front" (measured
there: 147 Newton iterations, 38 of 143 line searches backtracked, the folded cells' front moving
inwards from r ≈ 1.1 µm to 0.62 µm). Costs four energy assemblies per Newton iteration more than
the relaxation; the orientation barrier must be on (the default).

Usage::

    .venv/bin/python benchmarks/corner_front.py --H 0.05 --G 0.594508 --rx 1 --h-min 0.005
"""

from __future__ import annotations

import argparse
from collections import Counter

import numpy as np

#: the small step of the central differences along δu (a fraction of the full step)
PROBE = 1e-3


def add_case_arguments(parser: argparse.ArgumentParser, **G_options) -> None:
    """The options of one corner case, by default hybrid H/R = 0.05, R/ℓ = 0.032, r_x = R (also used by
    benchmarks/corner_scatter.py, which passes its own ``--G`` options)."""
    parser.add_argument("--substrate", default="SG186")
    parser.add_argument("--volume", type=float, default=0.85738, help="µm³")
    parser.add_argument("--rx", type=float, default=1.0, help="µm")
    parser.add_argument("--H", type=float, default=0.05, help="µm")
    parser.add_argument("--G", type=float, **{"default": 0.594508, "help": "kPa", **G_options})
    parser.add_argument("--theta-s", type=float, default=0.0, help="degree")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    add_case_arguments(parser)
    parser.add_argument("--h-min", type=float, default=None, help="µm (default: the preset's)")
    parser.add_argument("--max-steps", type=int, default=400)
    args = parser.parse_args()

    import dolfinx_solver  # noqa: F401  (before dolfinx and petsc4py)

    import softdrop.solver.relax as relax
    from softdrop.solver.case import CaseSpec, run_case
    from softdrop.solver.mesh import SUBSTRATE
    from softdrop.solver.model import ORIENTATION_BARRIER_THRESHOLD

    records = []
    line_search = relax.Relaxation._line_search

    def parts_along(self, alpha, x, start):
        start.copy(x)
        x.axpy(alpha, self.du)
        self.model.u.x.scatter_forward()
        parts = self.model.energy_parts()
        parts["pressure work"] = -self.pressure * self.model.volume_violation()
        parts["dissipation"] = self.model.incremental_value() - self.model.relative_energy()
        return parts

    def folded_cells(self):
        cells = self._phase_cells[SUBSTRATE]
        factors = self._barrier_orientation.eval(self.model.mesh, cells).min(axis=1)
        low = cells[factors < 0.5 * ORIENTATION_BARRIER_THRESHOLD]
        x, dofmap = self.model.mesh.geometry.x, self.model.mesh.geometry.dofmaps[0]
        return x[dofmap[low]][:, :, :2].mean(axis=1)  # reference centroids (r, z)

    def instrumented(self, phi, slope, dp, max_backtracks=None, keep_on_failure=True):
        x = self.model.u.x.petsc_vec
        start = x.copy()
        parts = {alpha: parts_along(self, alpha, x, start) for alpha in (-PROBE, 0.0, PROBE, 1.0)}
        folded = folded_cells(self)
        start.copy(x)
        self.model.u.x.scatter_forward()
        alpha, value = line_search(self, phi, slope, dp, max_backtracks, keep_on_failure)
        mismatch = {}
        for key, at0 in parts[0.0].items():
            plus, minus = parts[PROBE][key], parts[-PROBE][key]
            first, second = (plus - minus) / (2 * PROBE), (plus - 2 * at0 + minus) / PROBE**2
            mismatch[key] = parts[1.0][key] - at0 - (first + 0.5 * second)
        records.append((float(self.model.tau.value), alpha, mismatch, folded))
        return alpha, value

    relax.Relaxation._line_search = instrumented
    spec = CaseSpec.create(args.substrate, args.volume, args.rx, G=args.G, H=args.H, theta_s=args.theta_s,
                           h_min=args.h_min, max_steps=args.max_steps)
    ds, model, result = run_case(spec, quiet=True)
    backtracked = [r for r in records if r[1] < 1.0]
    print(f"{result.status[:60]}; {result.n_newton} Newton iterations, {int(ds['n_dofs'])} DOFs; "
          f"{len(backtracked)} of {len(records)} line searches backtracked")
    print(f"{'tau':>9} {'alpha':>7}  {'largest mismatches (fJ)':<44} folded cells at the full step: n, r, z (µm)")
    largest = Counter()
    for tau, alpha, mismatch, folded in backtracked:
        top = sorted(mismatch.items(), key=lambda kv: -abs(kv[1]))[:2]
        largest[top[0][0]] += 1
        text = "  ".join(f"{k} {v:+.2e}" for k, v in top)
        where = (f"{len(folded)}, r {folded[:, 0].min():.3f}–{folded[:, 0].max():.3f}, "
                 f"z {folded[:, 1].min():.3f}–{folded[:, 1].max():.3f}") if len(folded) else "0"
        print(f"{tau:9.3g} {alpha:7.3g}  {text:<44} {where}")
    print("largest mismatch on the backtracked steps:", dict(largest))
    r, z = ds["ls_r"].values, ds["ls_z"].values
    picks = np.linspace(0, len(r) - 1, 9).astype(int)
    print("liquid–substrate interface (r, z) µm:", " ".join(f"({r[i]:.3f}, {z[i]:.4f})" for i in picks))


if __name__ == "__main__":
    main()
