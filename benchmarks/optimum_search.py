"""Optimum search (issue 12) against the grid mode: relaxations and Newton iterations per optimum.

For every case of the chosen studies of a config, runs the search of `softdrop optimise`
(softdrop.solver.optimum.run_search, iterate records kept in --records so that a rerun reuses
them) and, when --reference points at the results directory of a grid-mode run of the same
config (rules relax, fit, optimum), compares with it:

  r_x* (quartic of the 7–13 point grid) vs r_x* (search), relative difference (target ≤ 2e-4);
  the physical energies of the two optimum relaxations, and the search optimum's against the quartic's
  minimum, relative to the grid's energy range (target ≤ 1e-4; the quartic's own rms residual beside);
  relaxations and Newton iterations per optimum, before (grid + optimum) and after (search);
  summed relaxation wall times (the machine may be shared: these are per-job sums).

    .venv/bin/python benchmarks/optimum_search.py --config config/paper.yaml --studies thickness stretch \
        --reference /path/to/grid/results --records /tmp/search-records
    .venv/bin/python benchmarks/optimum_search.py --config config/paper.yaml --mode energy ...   # energy only
    .venv/bin/python benchmarks/optimum_search.py --config config/paper.yaml --results results \
        --reference /path/to/grid/results        # read the searches of a workflow run (optimum: search)
    .venv/bin/python benchmarks/optimum_search.py --results results --reference <run of config/paper-grid.yaml> \
        --reference-alias intro=lens_narrow        # the fair reference: same meshes, the lens on a narrow grid

The last columns compare the curvature prior c₀ (rigid cap / (1 + 1.77 λ_c/r_cap)) with the secant curvature of
the converged search and give the factor a that would make the prior exact, c_rigid/c_secant = 1 + a λ_c/r_cap.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

import yaml

from softdrop.core import registry
from softdrop.study import config as sd
from softdrop.core import search as sr


def case_kwargs(case, spec: dict, config: dict) -> dict:
    kw = {k: (float(v) if registry.BY_NAME[k].numeric else v) for k, v in case.values.items()}
    kw["resolution"] = spec.get("resolution", config.get("resolution", "default"))
    solver = {**(config.get("solver") or {}), **{k: v for k, v in spec.items() if k in sd.SOLVER_KEYS}}
    for key in ("max_steps", "max_wall", "energy"):
        if solver.get(key) is not None:
            kw[key] = solver[key]
    return kw


def reference_study(ref: Path, study: str, case, aliases: dict[str, str]) -> str | None:
    """The reference run's study holding this case's fit: the alias first (e.g. intro=lens_narrow), then its own."""
    for name in (aliases.get(study), study):
        if name and (ref / name / "fit" / f"{case.stem}.json").exists():
            return name
    return None


def reference(ref: Path, study: str, case) -> dict | None:
    fit = ref / study / "fit" / f"{case.stem}.json"
    if not fit.exists():
        return None
    import xarray as xr

    f = json.loads(fit.read_text())
    newton, wall, n = 0, 0.0, 0
    for p in sorted((ref / study / "relax" / case.stem).glob("rx*.nc")):  # the reference's own grid
        if p.exists():
            ds = xr.load_dataset(p)
            n += 1
            newton += int(ds["n_newton"]) if "n_newton" in ds else 0
            wall += float(ds["wall_time"]) if "wall_time" in ds else 0.0
    opt = ref / study / "optimum" / f"{case.stem}.nc"
    e_opt = math.nan
    if opt.exists():
        ds = xr.load_dataset(opt)
        if "n_newton" in ds:
            n += 1
            newton += int(ds["n_newton"])
            wall += float(ds["wall_time"])
            e_opt = float(ds["energy_physical"])
    used = f.get("energy_used") or []
    return {"study": study, "rx_opt": f["rx_opt"], "status": f["status"], "n": n, "newton": newton, "wall": wall, "energy": e_opt,
            "energy_fit": f.get("energy_opt", math.nan), "relative_residual": f.get("relative_residual", math.nan),
            "range": (max(used) - min(used)) if used else math.nan}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--config", default="config/paper.yaml")
    ap.add_argument("--studies", nargs="*", help="studies (default: all of the config)")
    ap.add_argument("--reference", type=Path, help="results directory of a grid-mode run of the config")
    ap.add_argument("--reference-alias", nargs="*", default=[], metavar="STUDY=REFSTUDY",
                    help="look up STUDY's cases in the reference's REFSTUDY first (config/paper-grid.yaml: "
                         "intro=lens_narrow, the 13 nm lens on a narrow grid)")
    ap.add_argument("--records", type=Path, default=Path("/tmp/softdrop-search-records"))
    ap.add_argument("--mode", choices=("derivative", "energy"), default="derivative")
    ap.add_argument("--cold", action="store_true", help="no warm starts")
    ap.add_argument("--resolution", help="override the resolution of every study")
    ap.add_argument("--results", type=Path, help="read results/<study>/search/<case>.json of a workflow run "
                                                  "instead of searching")
    args = ap.parse_args()
    args.aliases = dict(a.split("=", 1) for a in args.reference_alias)

    from softdrop.cli.optimise import RTOL
    from softdrop.solver.optimum import run_search

    config = yaml.safe_load(Path(args.config).read_text())
    if args.studies:
        config["run"] = args.studies
    studies = sd.check_config(config)
    settings = sr.Settings(rtol=RTOL[args.mode], use_derivative=args.mode == "derivative")
    rows = []
    for name, study in studies.items():
        for case in study.cases:
            kw = case_kwargs(case, study.spec, config)
            if args.resolution:
                kw["resolution"] = args.resolution
            t0 = time.perf_counter()
            if args.results:
                import xarray as xr

                res = sr.SearchResult.from_json(json.loads((args.results / name / "search" / f"{case.stem}.json")
                                                           .read_text()))
                ds = xr.load_dataset(args.results / name / "search" / f"{case.stem}.nc")
                if "energy_physical" not in ds:
                    ds = None
            else:
                res, ds = run_search(kw, args.records / kw["resolution"] / args.mode / name / case.stem, settings,
                                     warm=not args.cold)
            wall = time.perf_counter() - t0
            res.prior_factor = prior_factor(kw, res)
            ref_name = reference_study(args.reference, name, case, args.aliases) if args.reference else None
            ref = reference(args.reference, ref_name, case) if ref_name else None
            e = float(ds["energy_physical"]) if ds is not None else math.nan
            rows.append((name, case.stem, res, wall, e, ref))
            if ref_name and ref_name != name:
                print(f"  (reference of {case.stem}: study {ref_name})")
            print_row(rows[-1])
            sys.stdout.flush()
    summary(rows)
    if args.reference:
        observables(rows, args)
    return 0


OBSERVABLES = (("tpcl_r", 1e3, "r_TPCL/nm"), ("indentation", 1e3, "indent./nm"), ("tpcl_elevation", 1e3, "elev./nm"),
               ("contact_angle", 1.0, "theta_app/deg"), ("energy_physical", 1.0, "E_phys/fJ"))


def observables(rows, args):
    """The optimum relaxations' headline observables, search against grid (docs/reproduction.md)."""
    import xarray as xr

    print(f"\n{'study':<14} {'case':<34} " + " ".join(f"{h:>24}" for _, _, h in OBSERVABLES))
    for name, stem, res, _, _, ref in rows:
        grid = args.reference / (ref["study"] if ref else name) / "optimum" / f"{stem}.nc"
        if res.status != "converged" or not grid.exists():
            continue
        a = xr.load_dataset(args.results / name / "search" / f"{stem}.nc") if args.results else None
        if a is None:
            rec = sorted((args.records / a_res(args, name, stem)).glob("iter*.nc"))
            a = xr.load_dataset(rec[-1])
        b = xr.load_dataset(grid)
        cells = []
        for var, scale, _ in OBSERVABLES:
            x, y = float(a[var]) * scale, float(b[var]) * scale
            cells.append(f"{x:11.4f} vs {y:11.4f}" if var != "energy_physical" else f"{x - y:+24.2e}")
        print(f"{name:<14} {stem:<34} " + " ".join(f"{c:>24}" for c in cells))


def a_res(args, name, stem):
    return Path(args.resolution or "default") / args.mode / name / stem


def prior_factor(kw: dict, res) -> float:
    """a with c_rigid/c_secant = 1 + a λ_c/r_cap (NaN without a secant curvature)."""
    from softdrop.core import materials
    from softdrop.solver.optimum import case_prior

    if not (res.curvature > 0):
        return math.nan
    r_cap, c0 = case_prior(kw)
    c_rigid = c0 * (1 + sr.SOFT_CURVATURE * lam(kw) / r_cap)
    return (c_rigid / res.curvature - 1) * r_cap / lam(kw)


def lam(kw: dict) -> float:
    from softdrop.core import materials, registry

    sub = materials.get_substrate(kw["substrate"])
    t = materials.case_tensions(sub, kw.get("theta_s", 0.0), *(kw.get(k) for k in registry.TENSIONS))
    return t.gamma_al / (kw.get("G") or sub.G)


HEADER = (f"{'study':<14} {'case':<34} {'status':<16} {'r_x* search':>12} {'± unc.':>9} {'r_x* grid':>12} "
          f"{'rel. diff':>10} {'dE/range':>9} {'dEfit/rng':>9} {'fit res.':>8} {'n before':>8} {'n after':>7} {'Newton before':>13} "
          f"{'Newton after':>12} {'wall before/s':>13} {'wall after/s':>12} {'c0/c_secant':>11} {'a':>6}")


def print_row(row, header=[True]):
    name, stem, res, wall, e, ref = row
    if header[0]:
        print(HEADER)
        header[0] = False
    rx_g = ref["rx_opt"] if ref else math.nan
    diff = (res.rx_opt - rx_g) / rx_g if ref else math.nan
    de = abs(e - ref["energy"]) / ref["range"] if ref else math.nan
    de_fit = abs(e - ref["energy_fit"]) / ref["range"] if ref else math.nan
    resid = ref["relative_residual"] if ref else math.nan
    nb = ref["n"] if ref else "-"
    newb = ref["newton"] if ref else "-"
    wb = f"{ref['wall']:.1f}" if ref else "-"
    print(f"{name:<14} {stem:<34} {res.status:<16} {res.rx_opt:12.6f} {res.rx_uncertainty:9.2g} {rx_g:12.6f} "
          f"{diff:10.2e} {de:9.2e} {de_fit:9.2e} {resid:8.1e} {nb:>8} {res.n_relaxations:7d} {newb:>13} {res.n_newton:12d} {wb:>13} "
          f"{sum_wall(res):12.1f} {res.curvature_prior / res.curvature:11.3f} {res.prior_factor:6.2f}")


def sum_wall(res) -> float:
    return res.wall_time


def summary(rows):
    n = [r[2].n_relaxations for r in rows]
    newton = [r[2].n_newton for r in rows]
    print(f"\n{len(rows)} cases: relaxations per optimum mean {sum(n) / len(n):.2f}, max {max(n)}; "
          f"Newton iterations per optimum mean {sum(newton) / len(newton):.1f}; "
          f"converged {sum(r[2].status == 'converged' for r in rows)}")
    refs = [r for r in rows if r[5]]
    if refs:
        nb = [r[5]["n"] for r in refs]
        newb = [r[5]["newton"] for r in refs]
        diffs = [abs(r[2].rx_opt - r[5]["rx_opt"]) / r[5]["rx_opt"] for r in refs]
        print(f"grid reference: relaxations per optimum mean {sum(nb) / len(nb):.2f}; Newton iterations per optimum "
              f"mean {sum(newb) / len(newb):.1f}; max |r_x* search / grid − 1| = {max(diffs):.2e}")


if __name__ == "__main__":
    sys.exit(main())
