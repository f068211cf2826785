#!/usr/bin/env python
"""Continuation in G against the far-field start (``softdrop relax --warm-start``; docs/numerics.md,
"Continuation in G").

A chain is one droplet (V = 0.85738 µm³: the rigid cap of base radius R = 1 µm at SG186's Young
angle; r_x and H in units of R) on substrates of decreasing G, G = (R/ℓ)·18.8 kPa for the hybrid
tensions. Each relaxation of the chain after the first is run twice: from the far-field state
(cold) and from the previous G's stationary state (warm, as config key ``continuation: G`` does).
Prints, per G: R/ℓ, status, Newton iterations and wall time of both, and the difference of their
stationary energies (fJ) and indentations (µm) — the same stationary state to the stopping rule.
A chain goes on from its last converged state. The ``corner …`` chains (thin layers at the
liquid-like end) run only when named.

Usage::

    .venv/bin/python benchmarks/continuation.py [--resolution coarse|default] [--chains NAME ...]
    .venv/bin/python benchmarks/continuation.py --chains "corner hybrid H/R=0.3" "corner neumann H/R=0.05"
"""

from __future__ import annotations

import argparse
import sys

VOLUME = 0.85738  # µm³, the rigid cap of base radius 1 µm at the Young angle of SG186
#: R/ℓ of the regime study's liquid-like block (4 per decade, softdrop config/regime.yaml)
R_OVER_ELL = [0.1 * 10 ** (-k / 4) for k in range(9)]
#: name -> (r_x / R, H / R, ϑ_s / °, L / R or None, list of R/ℓ); hybrid R/ℓ = G/18.8 kPa
CHAINS = {
    "hybrid-sinking r_x=0.5": (0.5, 5.0, 0.0, None, R_OVER_ELL),
    "neumann-sinking r_x=0.5": (0.5, 5.0, 40.0, None, R_OVER_ELL),
    "hybrid-sinking r_x=0.62": (0.62, 5.0, 0.0, None, R_OVER_ELL),
    "hybrid H/R=0.3 r_x=0.61": (0.61, 0.3, 0.0, 3.09, [1.0, 0.1]),
    "neumann H/R=0.05 r_x=0.68": (0.68, 0.05, 40.0, 3.09, [1.0, 0.1]),
    # the thin-layer corner, not in the default set (cold starts there run to max_steps)
    "corner hybrid H/R=0.3": (0.54, 0.3, 0.0, 3.09, R_OVER_ELL),
    "corner neumann H/R=0.05": (0.54, 0.05, 40.0, 3.09, R_OVER_ELL),
}
DEFAULT_CHAINS = [name for name in CHAINS if not name.startswith("corner")]
GAMMA_AL_HYBRID = 18.8  # mN/m: G = (R/ℓ)·γ_al/R kPa at R = 1 µm (the Neumann set's R/ℓ is 2.6 % larger at that G)


def parse_args(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--resolution", default="default", choices=("coarse", "default", "fine"))
    p.add_argument("--chains", nargs="+", choices=sorted(CHAINS), default=DEFAULT_CHAINS)
    p.add_argument("--max-steps", type=int, default=400)
    return p.parse_args(argv)


def main(argv=None) -> int:
    args = parse_args(argv)
    import dolfinx_solver  # noqa: F401  (before dolfinx)

    from softdrop.solver.case import CaseSpec, run_case
    from softdrop.solver.warmstart import WARM_TAU_INITIAL, gather_state, set_displacement

    print(f"resolution {args.resolution}; Newton iterations (wall s), cold → warm; ΔE, Δind: warm − cold")
    print(f"{'chain':28s} {'R/ℓ':>8s} {'cold':>22s} {'warm':>22s} {'ΔE/fJ':>9s} {'Δind/µm':>9s}")
    for name in args.chains:
        rx, H, theta_s, L, ratios = CHAINS[name]
        previous = None
        for R_over_ell in ratios:
            G = float(f"{R_over_ell * GAMMA_AL_HYBRID:.6g}")
            kw = dict(G=G, H=H, theta_s=theta_s, resolution=args.resolution, max_steps=args.max_steps,
                      **({"L": L} if L else {}))
            spec = CaseSpec.create("SG186", VOLUME, rx, **kw)
            cold_ds, cold_model, cold = run_case(spec, quiet=True)
            line = f"{name:28s} {R_over_ell:8.3g} {_run(cold):>22s}"
            start = previous
            if start is not None:
                warm_spec = CaseSpec.create("SG186", VOLUME, rx, tau_initial=WARM_TAU_INITIAL, **kw)
                warm_ds, warm_model, warm = run_case(warm_spec, quiet=True,
                                                     initial_guess=lambda m, s=start: set_displacement(m, s))
                d_energy = float(warm_ds.energy) - float(cold_ds.energy)
                d_ind = float(warm_ds.indentation) - float(cold_ds.indentation)
                line += f" {_run(warm):>22s} {d_energy:9.1e} {d_ind:9.1e}"
                reached = (warm_model, warm) if warm.converged else (cold_model, cold)
            else:
                line += f" {'(chain start)':>22s}"
                reached = (cold_model, cold)
            if reached[1].converged:  # else the chain goes on from its last converged state
                previous = gather_state(reached[0], reached[1].pressure)
            print(line, flush=True)
    return 0


def _run(result) -> str:
    status = "" if result.converged else f"{result.status.split(':')[0].split(' ')[0]} "
    return f"{status}{result.n_newton} ({result.wall_time:.1f})"


if __name__ == "__main__":
    sys.exit(main())
