# Shared definitions: the expanded studies, file patterns, lookup and input functions.
# Kept cheap at parse time: only softdrop.study (softdrop.core: numpy) is imported; no globbing,
# no netCDF, no DOLFINx (tests/test_layout.py). File stems and command lines come from the
# registry of case parameters (softdrop.core.registry) through the study's Case objects.
import json
import os
import shlex
import sys
from pathlib import Path

from softdrop.core.registry import fmt
from softdrop.study import config as sd
from softdrop.study.figures import KINDS as FIGURE_KINDS, compared_dim


try:
    STUDIES = sd.check_config(config)
except sd.ConfigError as err:
    raise WorkflowError(f"invalid configuration: {err}") from None

RESULTS = config["results"].rstrip("/")


def _softdrop_command():
    if config.get("softdrop"):
        return config["softdrop"]
    exe = Path(sys.executable).parent / "softdrop"
    return shlex.quote(str(exe)) if exe.exists() else "softdrop"


SOFTDROP = _softdrop_command()

# {case} is a case stem <substrate>/V<V>_H<H>_G<G>_ts<theta_s>[_<token><value>…], {mesh} a mesh
# stem <substrate>/V<V>_H<H>[_L<L>][_lc<ℓ>]_rx<rx> (softdrop.core.registry.case_stem, mesh_stem)
MESH = os.path.join(RESULTS, "meshes", "{resolution}", "{mesh}.msh")
RELAX = os.path.join(RESULTS, "{study}", "relax", "{case}", "rx{rx}.nc")
FIT = os.path.join(RESULTS, "{study}", "fit", "{case}.json")
OPTIMUM = os.path.join(RESULTS, "{study}", "optimum", "{case}.nc")
# optimum = search (optimise.smk, one softdrop optimise job per case) writes a result, the optimum
# relaxation and the iterate records
SEARCH = os.path.join(RESULTS, "{study}", "search", "{case}.json")
SEARCH_OPTIMUM = os.path.join(RESULTS, "{study}", "search", "{case}.nc")
SEARCH_RECORDS = os.path.join(RESULTS, "{study}", "search", "{case}.iterates")
FIELDS = os.path.join(RESULTS, "{study}", "fields", "{case}")
MANIFEST = os.path.join(RESULTS, "{study}", "manifest.json")
DATASET = os.path.join(RESULTS, "{study}", "{study}.nc")
NODES = os.path.join(RESULTS, "{study}", "{study}_nodes.nc")
FIGURE = os.path.join(RESULTS, "{study}", "figures", "{figure}.png")
LOGS = os.path.join(RESULTS, "logs")


def log_path(*parts):
    """Log file under results/logs/."""
    return os.path.join(LOGS, *parts)


wildcard_constraints:
    study=r"[A-Za-z0-9_]+",
    case=r"[^/]+/[^/]+",
    mesh=r"[^/]+/[^/]+",
    rx=r"[-+0-9.eE]+",
    resolution=r"[A-Za-z0-9_-]+",
    figure="|".join(FIGURE_KINDS),


# (study, case stem) -> Case
CASES = {(s.name, c.stem): c for s in STUDIES.values() for c in s.cases}
# study -> case stem -> Case
STUDY_CASES = {s.name: {c.stem: c for c in s.cases} for s in STUDIES.values()}


def case_of(wc):
    try:
        return CASES[(wc.study, wc.case)]
    except KeyError:
        raise WorkflowError(f"no case {wc.case} in study {wc.study}") from None


def study_spec(wc):
    return STUDIES[wc.study].spec


def resolution_of(name):
    return STUDIES[name].spec.get("resolution", config["resolution"])


def relax_files(name):
    return [RELAX.format(study=name, case=c.stem, rx=rx) for c in STUDIES[name].cases for rx in c.rx]


def is_search(name):
    return sd.optimum_mode(STUDIES[name].spec) == "search"


def search_files(name):
    if not is_search(name):
        return []
    return [f.format(study=name, case=c.stem) for c in STUDIES[name].cases for f in (SEARCH, SEARCH_OPTIMUM)]


def fit_files(name):
    if not STUDIES[name].spec.get("optimise", True) or is_search(name):
        return []
    return [FIT.format(study=name, case=c.stem) for c in STUDIES[name].cases]


def optimum_files(name):
    if not STUDIES[name].spec.get("optimise", True) or is_search(name):
        return []
    return [OPTIMUM.format(study=name, case=c.stem) for c in STUDIES[name].cases]


def figure_files(name):
    return [FIGURE.format(study=name, figure=f) for f in STUDIES[name].spec.get("figures", [])]


def all_targets():
    """Datasets and figures of every study, and every relaxation, fit and optimum.

    Requesting the intermediate results too makes a plain rerun recompute a deleted result file
    (and what depends on it); Snakemake would otherwise leave a missing intermediate file missing
    as long as the dataset built from it is up to date.
    """
    out = []
    for name in STUDIES:
        out.extend([DATASET.format(study=name), NODES.format(study=name)])
        out.extend(figure_files(name))
        out.extend(relax_files(name))
        out.extend(fit_files(name))
        out.extend(optimum_files(name))
        out.extend(search_files(name))
    return out


RESOLUTION_OPTIONS = {name: sd.resolution_args(config, resolution_of(name)) for name in STUDIES}

# per study: the `softdrop relax` options beyond the case parameters (one string, so that a
# job's shell command stays short: formatting it is most of the DAG-building time)
STUDY_RELAX_OPTIONS = {
    name: " ".join(filter(None, [RESOLUTION_OPTIONS[name], sd.relax_args(config, st.spec)]))
    for name, st in STUDIES.items()
}

# (resolution, mesh stem) -> `softdrop mesh` options: one mesh serves every case of a geometry
# and refinement length ℓ (the stem carries ℓ when it is not the substrate's nominal γ_al/G)
MESH_ARGS = {
    (resolution_of(name), c.mesh_stem(rx)): f"{c.mesh_args(rx)} {RESOLUTION_OPTIONS[name]}"
    for name, st in STUDIES.items()
    for c in st.cases
    for rx in c.rx
}


def mesh_file(wc):
    """The reference mesh of the relaxation of wildcards (study, case, rx)."""
    return MESH.format(resolution=resolution_of(wc.study), mesh=case_of(wc).mesh_stem(wc.rx))


def mesh_args(wc):
    """Every option of `softdrop mesh` for the mesh of wildcards (resolution, mesh)."""
    return MESH_ARGS[(wc.resolution, wc.mesh)]


def warm_start_file(wc):
    """The relaxation this one starts from (study key `continuation`: the same r_x of the nearest
    case with a larger G, softdrop.study.config.CONTINUATIONS), or none."""
    source = case_of(wc).warm_start_source(wc.rx, STUDY_CASES[wc.study])
    return [] if source is None else [RELAX.format(study=wc.study, case=source, rx=wc.rx)]


def state_args(wc, input):
    """`softdrop relax` options of the continuation: --warm-start from the source relaxation,
    --save-state for a softer case, or the case's optimum, to start from this one."""
    warm = [input.warm] if isinstance(input.warm, str) else list(input.warm)
    args = ["--save-state"] if case_of(wc).saves_state else []
    return " ".join(args + [f"--warm-start {shlex.quote(f)}" for f in warm])


def case_args(wc):
    """The case parameters of the relaxation of wildcards as `softdrop relax` options."""
    return case_of(wc).args(wc.rx)


def relax_args(wc):
    """Every option of `softdrop relax` for one relaxation except --mesh and --out."""
    return f"{case_args(wc)} {STUDY_RELAX_OPTIONS[wc.study]}"


def optimum_args(wc, input):
    """(fit ok, case options, relax options at r_x*, mesh options at r_x*, status) of an optimum job."""
    fit = fit_result(input)
    case = case_of(wc)
    ok = fit["status"] == "ok"
    rx = fmt(fit["rx_opt"]) if ok else None
    # a continuation falls back on the converged grid relaxation nearest to r_x* if the far-field
    # start does not converge (Case.optimum_fallback); that file is one of the fit's inputs, so it exists
    nearest = case.optimum_fallback(float(rx), fit.get("rx_used")) if ok else None
    fallback = f" --fallback-start {shlex.quote(RELAX.format(study=wc.study, case=case.stem, rx=nearest))}" if nearest else ""
    return {
        "ok": int(ok),
        "case": case.args(rx),
        "relax": f"{case.args(rx)} {STUDY_RELAX_OPTIONS[wc.study]}{fallback}",
        "mesh": f"{case.mesh_args(rx)} {RESOLUTION_OPTIONS[wc.study]}" if ok else "",
        "status": shlex.quote(f"not relaxed: fit status {fit['status']}: {fit['message']}"),
    }


def mpi_tasks():
    return int(config["mpi"]["tasks"])


def mpi_launcher():
    # an empty `mpi` resource on single-rank jobs: the SLURM executor refuses MPI jobs with
    # tasks = 1, and a single rank needs no launcher anyway
    return config["mpi"]["launcher"] if mpi_tasks() > 1 else ""


def launch_prefix(wildcards, resources):
    """`mpiexec -n N` / `srun -n N` in front of a relaxation, nothing for one rank."""
    tasks = int(resources.get("tasks", 1) or 1)
    mpi = resources.get("mpi", "") or ""
    return f"{mpi} -n {tasks}" if tasks > 1 and mpi else ""


def on_failure():
    return config["failures"]


def fit_inputs(wc):
    return [RELAX.format(study=wc.study, case=wc.case, rx=rx) for rx in case_of(wc).rx]


def fit_result(input):
    with open(input.fit) as fh:
        return json.load(fh)


def fields_option(wc):
    if not study_spec(wc).get("fields"):
        return ""
    return f"--fields {FIELDS.format(study=wc.study, case=wc.case)}"


CAPTION_DIR = Path(workflow.current_basedir.get_path_or_uri(secret_free=True)).parent / "report" / "figures"


def _caption(kind):
    """The report caption of a figure kind: its own file, else the generic compare caption."""
    own = CAPTION_DIR / f"{kind}.rst"
    if own.exists():
        return own.read_text()
    return (CAPTION_DIR / "compare.rst").read_text().replace("{parameter}", compared_dim(kind))


CAPTIONS = {kind: _caption(kind) for kind in FIGURE_KINDS}
