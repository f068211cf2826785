"""The resumable optimum search of one case: relaxations chosen by :mod:`softdrop.core.search`.

Each iterate is one relaxation (mesh in memory), written atomically as its own record
``<records>/iter<k>.nc`` (the relaxation file plus its dE/dr_x as ``contact_line_force``) before
the next radius is chosen. A killed job that is started again reads the finished records, checks
that each lies at the radius the (deterministic) search proposes, and continues after the last
one; a record at another radius (changed settings) ends the reuse and is recomputed. Every
iterate after the first starts from the converged neighbour nearest to its r_x, mapped onto its
own reference mesh (:mod:`softdrop.solver.warmstart`).

The result: the :class:`softdrop.core.search.SearchResult` (JSON) and the optimum relaxation
(the last iterate's file); a search that does not converge gives a failure record with the
search status and NaN values, never the last iterate as if it were the optimum.
"""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

from softdrop.core.registry import fmt
from softdrop.core import search as sr


def _evaluation(ds) -> sr.Evaluation:
    return sr.Evaluation(
        rx=float(ds["rx"]), energy=float(ds["energy_physical"]) if "energy_physical" in ds else math.nan,
        derivative=float(ds["contact_line_force"]) if "contact_line_force" in ds else math.nan,
        converged=bool("converged" in ds and float(ds["converged"]) == 1),
        n_newton=int(ds.get("n_newton", 0) or 0) + int(ds.get("n_newton_wasted", 0) or 0),
        status=str(ds.attrs.get("status", "")), wall_time=float(ds["wall_time"]) if "wall_time" in ds else 0.0,
    )


def case_prior(kwargs: dict) -> tuple[float, float]:
    """(r_cap, curvature prior) of the case ``kwargs`` (CaseSpec.create keywords without rx)."""
    from softdrop.core import materials, registry

    given = registry.validate({k: kwargs.get(k) for k in ("substrate", "volume", "H", "G", "theta_s", "K", "L",
                                                          *registry.TENSIONS)} | {"rx": 1.0})
    sub = materials.get_substrate(given["substrate"])
    G = sub.G if given["G"] is None else given["G"]
    t = materials.case_tensions(sub, *(given[k] for k in ("theta_s", *registry.TENSIONS)))
    return sr.curvature_prior(given["volume"], t.young_angle, t.gamma_al, G)


def mesh_length(kwargs: dict) -> float:
    """The refinement length of the case's meshes: the one rule mesh uses (`softdrop mesh`, with
    ``--lambda-c`` = the case's own γ_al/G in 6 digits whenever that differs from the substrate's
    nominal γ_al/G; softdrop.study.config.own_lambda_c), so that a search relaxes on the meshes the
    grid mode uses and the two modes agree for every G, ϑ_s and tension set
    (tests/test_mesh_length.py checks both against each other)."""
    from softdrop.core import materials, registry

    given = registry.validate({k: kwargs.get(k) for k in ("substrate", "G", "theta_s", *registry.TENSIONS)})
    sub = materials.get_substrate(given["substrate"])
    G = sub.G if given["G"] is None else given["G"]
    theta_s = 0.0 if given["theta_s"] is None else given["theta_s"]
    own = materials.case_tensions(sub, theta_s, *(given[k] for k in registry.TENSIONS)).gamma_al / G
    nominal = sub.elastocapillary_length
    return nominal if fmt(own) == fmt(nominal) else float(fmt(own))


def run_search(kwargs: dict, records: str | Path, settings: sr.Settings | None = None, *, warm: bool = True,
               quiet: bool = True, fields_dir=None, log=None):
    """Search r_x* of the case ``kwargs`` (:meth:`CaseSpec.create` keywords without ``rx``).

    Returns (SearchResult, Dataset of the optimum relaxation or None). ``records``: the directory
    of the iterate records (resume)."""
    import xarray as xr

    from softdrop.core.output import write_netcdf
    from softdrop.solver.case import CaseSpec, run_case
    from softdrop.solver.shape_derivative import contact_line_force
    from softdrop.solver.warmstart import MAX_DISTANCE, map_displacement, relax_warm

    settings = settings or sr.Settings()
    log = sys.stderr if log is None else log  # looked up per call: a stream bound at import may be closed since
    records = Path(records)
    if kwargs.get("lambda_c") is None:
        kwargs = {**kwargs, "lambda_c": mesh_length(kwargs)}
    r0, c0 = case_prior(kwargs)
    r0 = float(fmt(r0))
    points: list[sr.Evaluation] = []
    datasets: list = []
    states: dict[float, tuple] = {}  # rx -> (model, spec) of converged iterates (warm starts)
    while True:
        proposal = sr.propose(points, r0, c0, r0, settings)
        if proposal.status:
            break
        rx = float(fmt(proposal.rx))  # the radius as written in file names and records
        k = len(points)
        path = records / f"iter{k}.nc"
        if path.exists():
            ds = xr.load_dataset(path)
            if math.isclose(float(ds["rx"]), rx, rel_tol=1e-9):
                points.append(_evaluation(ds))
                datasets.append(ds)
                print(f"search: iterate {k} at r_x = {rx:.6g} µm reused from {path}", file=log, flush=True)
                continue
            for stale in sorted(records.glob("iter*.nc")):  # another search: start afresh from here
                if int(stale.stem[4:]) >= k:
                    stale.unlink()
        spec = CaseSpec.create(**kwargs, rx=rx)
        near = min(states, key=lambda r: abs(r - rx)) if warm and states else None
        if near is not None and abs(near - rx) <= MAX_DISTANCE * r0:
            old_model = states[near][0]
            ds, model, result = relax_warm(
                spec, lambda m, old=old_model: map_displacement(m.u, old.u, rx), quiet=quiet,
                log=lambda message, k=k: print(f"search: iterate {k} at r_x = {rx:.6g} µm: {message}", file=log,
                                               flush=True))
        else:
            ds, model, result = run_case(spec, quiet=quiet)
        warm_started = bool(int(ds["warm_start"]))
        g = contact_line_force(model) if result.converged else math.nan
        ds["contact_line_force"] = xr.Variable((), g, {"units": "fJ/um", "long_name": (
            "dE/dr_x of the stationary state: configurational force on the pinned contact line")})
        ds.attrs["warm_start_rx"] = f"{near:.6g}" if warm_started else "none"  # µm: the neighbour it started from
        write_netcdf(ds, path)
        ev = _evaluation(ds)
        points.append(ev)
        datasets.append(ds)
        if result.converged:
            states[rx] = (model, spec)
        print(f"search: iterate {k} at r_x = {rx:.6g} µm: {result.status}, E_phys = {ev.energy:.9f} fJ, "
              f"dE/dr_x = {g:.6g} fJ/µm, {result.n_newton} Newton iterations"
              f"{f' (warm start from r_x = {near:.6g} µm)' if warm_started else ''}, {result.wall_time:.1f} s",
              file=log, flush=True)
    res = sr.result(points, proposal, c0, settings)
    print(f"search: {res.status}: {res.message}", file=log, flush=True)
    if res.status != "converged":
        return res, None
    opt = datasets[-1]
    if fields_dir is not None:  # the optimum's fields: the last iterate's model, if relaxed in this run
        from softdrop.solver.fields import write_fields

        if points[-1].rx in states:
            write_fields(states[points[-1].rx][0], fields_dir)
    return res, opt


def write_result(res: sr.SearchResult, path: str | Path) -> None:
    from softdrop.core.atomic import atomic_write

    with atomic_write(path) as tmp:
        tmp.write_text(json.dumps(res.to_json(), indent=1, default=float) + "\n")
