"""Study definitions of the Snakemake workflow: config → cases → file names.

Imported by ``workflow/rules/common.smk`` at DAG-build time, so it stays light: the standard
library and :mod:`softdrop.core` (numpy) only — no xarray, no DOLFINx (``tests/test_layout.py``).

Vocabulary
----------
study
    one entry of ``config["studies"]``: a product (or a union of products, ``blocks``) of the
    values of its case parameters, each case with a grid of initial contact-line radii r_x
    (µm). One xarray dataset per study, one dimension per swept parameter.
case
    one combination of the parameters (substrate, V, H, G, ϑ_s and every swept ``axis``
    parameter such as K, L or the tensions; :data:`softdrop.core.registry.PARAMETERS`): its r_x
    grid is relaxed, the energy minimum over r_x fitted, and the optimum relaxed once more.
relaxation
    one (case, r_x): one ``softdrop relax`` call, one netCDF file.

A parameter of the registry enters a study as a list (a dimension) or, for ``axis``
parameters, as one number (a constant of the study). Every number that enters a file name or a
command line is written once by :func:`softdrop.core.registry.fmt`, and the solver receives
exactly that text, so file names and computed values agree.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace

from softdrop.core import registry
from softdrop.core.atomic import atomic_write
from softdrop.core.registry import fmt
from softdrop.study import figures

#: top-level config keys that change the results of a study (part of its digest)
DIGEST_KEYS = ("solver", "resolutions", "resolution", "fit", "curves")

#: keys of a custom resolution preset beside ``base``, in command-line order (option ``--<key>``)
PRESET_KEYS = ("L", *registry.MESH_SIZES, "initial_shape")

#: how a study finds the energy minimum over r_x (study key ``optimum``): ``grid`` relaxes its
#: r_x grid, fits a quartic and relaxes at r_x* (rules relax, fit, optimum); ``search`` runs
#: ``softdrop optimise`` once per case (rule search: softdrop.core.search), without a grid
OPTIMUM_MODES = ("grid", "search")
#: figures drawn from the r_x grid, which a search study does not have
GRID_FIGURES = ("energy_rx", "shapes_rx")

#: solver options a study may override
SOLVER_KEYS = ("energy", "max_steps", "max_wall", "quiet", "extra_args")

#: the continuations a study may ask for (key ``continuation``): ``G`` starts every relaxation of
#: a case's r_x grid from the converged relaxation at the same r_x of the nearest case with a
#: larger G that has this r_x, in any block (every other parameter equal; ``softdrop relax
#: --warm-start``), the others from the far-field state: the stationary state of a softer
#: substrate is a small change of a stiffer one's, where the cold start of a droplet that sinks
#: by its own radius creeps (docs/numerics.md, "Continuation in G")
CONTINUATIONS = ("G",)


class ConfigError(ValueError):
    """An invalid configuration value; ``key`` is its dotted path in the config."""

    def __init__(self, key: str, message: str):
        self.key = key
        super().__init__(f"config key {key}: {message}")


def digest(obj) -> str:
    """sha256 of the canonical JSON text of ``obj`` (first 16 hex digits)."""
    text = json.dumps(obj, sort_keys=True, separators=(",", ":"), default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


# --------------------------------------------------------------------------
# grids
# --------------------------------------------------------------------------


def rx_factors(spec) -> tuple[str, list[float]]:
    """(kind, values) of an r_x grid spec: kind "absolute" (µm) or "relative"."""
    if isinstance(spec, list):
        return "absolute", [float(v) for v in spec]
    if "relative" in spec:
        return "relative", [float(v) for v in spec["relative"]]
    span, points = float(spec["span"]), int(spec["points"])
    if points == 1:
        return "relative", [1.0]
    return "relative", [1.0 - span + 2.0 * span * i / (points - 1) for i in range(points)]


def _sweep(p: registry.Parameter, value, substrate) -> tuple[str, list[tuple[object, str]]]:
    """(kind, [(coordinate, canonical text)]) of a parameter's value in a study block.

    ``value`` is a list, one number, ``{relative: [f, …]}`` (factors of the substrate's value)
    or None (the registry's default: the substrate's value or the constant default).
    """
    if value is None:
        if p.relative:
            value = {"relative": [1.0]}
        elif p.from_substrate:
            value = [getattr(substrate, p.from_substrate)]
        else:
            value = [p.default]
    if isinstance(value, dict):
        base = getattr(substrate, p.from_substrate)
        return "relative", [(float(f), fmt(f * base)) for f in value["relative"]]
    values = value if isinstance(value, list) else [value]
    if not p.numeric:  # a name (the softening profile): the text itself
        return "absolute", [(str(p.check(v)), str(p.check(v))) for v in values]
    return "absolute", [(float(fmt(v)), fmt(v)) for v in values]


# --------------------------------------------------------------------------
# cases
# --------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class Case:
    """One case of a study with its r_x grid.

    ``values`` are the canonical texts (absolute: G in kPa) of every parameter the case sets,
    ``dims`` the study's case dimensions, ``coords`` the case's coordinate on each (G as given in
    the config: relative factors or absolute values), ``rx`` the grid in µm and ``rx_coords``
    its coordinates (relative factors or µm). ``lambda_c`` (µm, canonical text) is the case's
    own elastocapillary length γ_al/G when it differs from the substrate's nominal one (the
    length ``softdrop mesh`` refines for without ``--lambda-c``), else None: the reference
    meshes of the case are then built with ``--lambda-c`` and carry it in their stem, so that
    every relaxation runs on the mesh the presets size for its own ℓ (:func:`own_lambda_c`).
    """

    study: str
    values: Mapping[str, str]
    dims: tuple[str, ...]
    rx: tuple[str, ...]
    coords: Mapping[str, object]
    rx_coords: tuple[float, ...]
    cap_radius: float = math.nan
    lambda_c: str | None = None
    #: continuation (:data:`CONTINUATIONS`): the stems of the cases a relaxation at r_x may start
    #: from, nearest first (the first with r_x in its grid), and whether this case's relaxations
    #: store their state (for a softer case, and as the fallback of this case's optimum)
    warm_start_from: tuple[str, ...] = ()
    saves_state: bool = False

    def warm_start_source(self, rx: str, cases: Mapping[str, "Case"]) -> str | None:
        """The stem of the case whose relaxation at ``rx`` starts this case's, or None."""
        return next((stem for stem in self.warm_start_from if rx in cases[stem].rx), None)

    def optimum_fallback(self, rx_opt: float, converged: Sequence[float] | None = None) -> str | None:
        """The grid point (text) whose relaxation the optimum at ``rx_opt`` (µm) starts from if
        its far-field start does not converge (``softdrop relax --fallback-start``): the grid r_x
        nearest to r_x* (the one below on a tie) among those whose relaxation converged
        (``converged``, the fit's ``rx_used``; None: every grid r_x), under a continuation (whose
        relaxations store their state), else None. The fallback runs on that relaxation's mesh with
        its contact point moved to r_x* (softdrop.solver.warmstart.transported_mesh), which the
        smallest move keeps least distorted (docs/numerics.md, "A fallback for the optimum")."""
        candidates = [rx for rx in self.rx if converged is None
                      or any(math.isclose(float(rx), float(c), rel_tol=1e-9) for c in converged)]
        if not self.saves_state or not candidates:
            return None
        return min(candidates, key=lambda rx: (abs(float(rx) - rx_opt), float(rx)))

    @property
    def stem(self) -> str:
        """``<substrate>/V<V>_H<H>_G<G>_ts<ϑ_s>[_<token><value> per swept axis]``."""
        return registry.case_stem(self.values, self.dims)

    def mesh_stem(self, rx: str) -> str:
        return registry.mesh_stem(self.values, rx, self.lambda_c)

    def args(self, rx: str | None = None) -> str:
        """The case's ``softdrop relax`` parameter options (and ``--rx`` when given)."""
        return registry.command_line({**self.values, **({"rx": rx} if rx else {})})

    def mesh_args(self, rx: str) -> str:
        """The case's ``softdrop mesh`` parameter options at ``rx`` (and its own ``--lambda-c``)."""
        args = registry.command_line({**self.values, "rx": rx}, [p.name for p in registry.PARAMETERS if p.mesh])
        return f"{args} --lambda-c {self.lambda_c}" if self.lambda_c is not None else args


@dataclass
class Study:
    name: str
    spec: dict  # the study's config (after schema defaults)
    cases: list[Case]
    dims: tuple[str, ...]  # case dimensions, registry order (r_x is the last dimension of the dataset)
    coords: dict  # dim (and "rx") -> sorted list of coordinate values
    kinds: dict  # dim (and "rx") -> "absolute" | "relative"
    digest: str

    @property
    def rx_kind(self) -> str:
        return self.kinds["rx"]


def _block_specs(name: str, spec: dict) -> list[tuple[str, dict]]:
    keys = [p.name for p in registry.PARAMETERS]
    base = {k: spec[k] for k in keys if spec.get(k) is not None}
    blocks = spec.get("blocks") or []
    if not blocks:
        return [(f"studies.{name}", base)]
    return [(f"studies.{name}.blocks[{i}]", {**base, **b}) for i, b in enumerate(blocks)]


def study_dims(spec: dict) -> tuple[str, ...]:
    """The case dimensions: every ``case`` parameter, and every ``axis`` parameter that the study
    or one of its blocks gives as a list."""
    listed = {k for b in [spec, *(spec.get("blocks") or [])] for k, v in b.items() if isinstance(v, list)}
    return tuple(p.name for p in registry.CASE_PARAMETERS if p.sweep == registry.CASE or p.name in listed)


def _tensions(key: str, values: dict, substrate):
    """Validated tensions of one case or a ConfigError naming the offending key."""
    from softdrop.core.materials import NeumannError, case_tensions

    given = {g: float(values[g]) if g in values else None for g in registry.TENSIONS}
    try:
        return case_tensions(substrate, float(values["theta_s"]), **given)
    except NeumannError as err:
        text = str(err)
        culprit = next((g for g in given if text.startswith(g)), "gamma_al")
        sub = "" if any(v is not None for v in given.values()) else f" (substrate {substrate.name})"
        raise ConfigError(f"{key}.{culprit}", f"{text}{sub}") from None
    except ValueError as err:
        text = str(err)
        if "theta_s" in text:
            culprit = "theta_s"
        elif "missing" in text or "three" in text:
            culprit = next(g for g, v in given.items() if v is None)
        else:
            culprit = next((g for g in given if g in text), "gamma_as")
        raise ConfigError(f"{key}.{culprit}", text) from None


def own_lambda_c(substrate, tensions, G: str) -> str | None:
    """The canonical text of the case's own γ_al/G (µm) when it differs from the substrate's
    nominal γ_al/G (what ``softdrop mesh`` uses without ``--lambda-c``, the mesh rule not seeing
    G, ϑ_s or the tensions), else None (the mesh is the nominal one)."""
    own = fmt(tensions.gamma_al / float(G))
    return None if own == fmt(substrate.elastocapillary_length) else own


def _block_cases(name: str, key: str, block: dict, dims: tuple[str, ...], kinds: dict,
                 fixed_lambda: bool = False) -> list[Case]:
    """The cases of one block: the product of its parameters' values, per substrate.

    ``fixed_lambda``: the study's mesh preset sets ``lambda_c`` itself (one mesh for all cases)."""
    from softdrop.core.geometry import cap_base_radius
    from softdrop.core.materials import check_regime, get_substrate

    rx_kind, factors = rx_factors(block["rx"]) if "rx" in block else ("relative", [])  # search: no grid
    if kinds.setdefault("rx", rx_kind) != rx_kind:
        raise ConfigError(f"{key}.rx", "all blocks of a study must use the same kind of r_x grid "
                          "(explicit µm values or relative factors)")
    rx_strings = [fmt(v) for v in factors]
    if len(set(rx_strings)) != len(rx_strings):
        raise ConfigError(f"{key}.rx", f"duplicate r_x grid points {rx_strings}")
    cases = []
    for sub_name in block["substrate"]:
        try:
            sub = get_substrate(sub_name)
        except ValueError as err:
            raise ConfigError(f"{key}.substrate", str(err)) from None
        sweeps = {}  # name -> [(coordinate, text)], for every parameter the block sets
        for p in registry.CASE_PARAMETERS[1:]:
            value = block.get(p.name)
            if p.name in dims and value is not None and not isinstance(value, (list, dict)):
                value = [value]  # a study-level constant of a parameter that a block sweeps
            if value is None and p.sweep == registry.AXIS:
                if p.name in dims:
                    raise ConfigError(f"{key}.{p.name}", "is swept in this study: give its values here too")
                continue
            kind, sweeps[p.name] = _sweep(p, value, sub)
            if p.name in dims and kinds.setdefault(p.name, kind) != kind:
                raise ConfigError(f"{key}.{p.name}", f"all blocks of a study must give {p.name} the same way "
                                  f"(absolute {p.units} values or relative factors)")
        names = list(sweeps)
        for combo in itertools.product(*(sweeps[n] for n in names)):
            values = {"substrate": sub.name, **{n: text for n, (_, text) in zip(names, combo)}}
            coords = {"substrate": sub.name, **{n: c for n, (c, _) in zip(names, combo) if n in dims}}
            tensions = _tensions(key, values, sub)
            cap, rx_abs = math.nan, rx_strings
            if rx_kind == "relative":
                cap = float(cap_base_radius(float(values["volume"]), tensions.young_angle))
                rx_abs = [fmt(f * cap) for f in factors]
                if len(set(rx_abs)) != len(rx_abs):
                    raise ConfigError(f"{key}.rx", "r_x grid points coincide after rounding")
            for rx in rx_abs:  # the solver refuses R/ℓ outside its validated range: say so before any job
                try:
                    check_regime(float(rx), tensions.gamma_al / float(values["G"]))
                except ValueError as err:
                    raise ConfigError(f"{key}.G", f"{err} (case {values['substrate']}, G = {values['G']} kPa)") from None
            if rx_abs and "L" not in values and max(map(float, rx_abs)) > float(values["H"]):
                # The default L = max(3H, 3 r_x) (softdrop.solver.mesh.default_outer_radius) would move the
                # wall with r_x on a layer thinner than the droplet, and E(r_x) would include the energy of
                # the moving far field: one L for the case's whole grid, 3 × its largest r_x.
                values["L"] = fmt(3.0 * max(map(float, rx_abs)))
            lam = None if fixed_lambda else own_lambda_c(sub, tensions, values["G"])
            cases.append(Case(name, values, dims, tuple(rx_abs), coords, tuple(factors), cap, lam))
    return cases


def _continue_in_G(cases: dict[str, Case]) -> dict[str, Case]:
    """The study's cases with the continuation in G set (:data:`CONTINUATIONS`): a chain is the
    cases whose parameters other than G agree; each case lists the chain's larger-G cases,
    nearest first, of which a relaxation at r_x starts from the first that has r_x in its grid.
    Every relaxation of a chain stores its state: a softer case, or the case's own optimum
    (:meth:`Case.optimum_fallback`), may start from it."""
    chains: dict[tuple, list[Case]] = {}
    for c in cases.values():
        chains.setdefault(tuple(sorted((k, v) for k, v in c.values.items() if k != "G")), []).append(c)
    for chain in chains.values():
        chain.sort(key=lambda c: float(c.values["G"]), reverse=True)
        for i, c in enumerate(chain):
            stiffer = tuple(other.stem for other in reversed(chain[:i]))
            cases[c.stem] = replace(c, warm_start_from=stiffer, saves_state=True)
    return cases


def expand_study(name: str, spec: dict, config: dict | None = None) -> Study:
    """Expand a (schema-validated) study config into its cases.

    Raises :class:`ConfigError` naming the key for what the schema cannot check: unknown
    substrates, tensions without a Neumann triangle, blocks that mix absolute and relative
    grids, duplicate grid points or cases, figures that need a swept dimension the study does
    not have.
    """
    dims = study_dims(spec)
    kinds: dict[str, str] = {}
    cases: dict[str, Case] = {}
    config = config or {}
    preset = (config.get("resolutions") or {}).get(spec.get("resolution", config.get("resolution", "coarse")), {})
    fixed_lambda = preset.get("lambda_c") is not None
    search = optimum_mode(spec) == "search"
    if search and not spec.get("optimise", True):
        raise ConfigError(f"studies.{name}.optimise", "optimum: search finds the optimum; optimise: false contradicts it")
    for kind in spec.get("figures", []) if search else ():
        if kind in GRID_FIGURES:
            raise ConfigError(f"studies.{name}.figures", f"figure {kind} is drawn from the r_x grid: it needs "
                              "optimum: grid")
    for key, block in _block_specs(name, spec):
        for k in (p.name for p in registry.PARAMETERS if p.required):
            if k == "rx" and search:
                if "rx" in block:
                    raise ConfigError(f"{key}.rx", "a study with optimum: search has no r_x grid (remove rx, or "
                                      "use optimum: grid)")
                continue
            if k not in block:
                raise ConfigError(f"{key}.{k}", "is required")
        for c in _block_cases(name, key, block, dims, kinds, fixed_lambda):
            if c.stem in cases:
                raise ConfigError(key, f"case {c.stem} appears twice in study {name}")
            cases[c.stem] = c
    if spec.get("continuation") == "G":
        if search:
            raise ConfigError(f"studies.{name}.continuation", "continues along the r_x grid, which optimum: search "
                              "does not have")
        cases = _continue_in_G(cases)
    coords = {d: sorted({c.coords[d] for c in cases.values()}) for d in dims}
    coords["rx"] = sorted({v for c in cases.values() for v in c.rx_coords})
    for kind in spec.get("figures", []):
        need = figures.compared_dim(kind)
        if need and len(coords.get(need, [])) < 2:
            raise ConfigError(f"studies.{name}.figures", f"figure {kind} needs at least two values of {need}")
    relevant = {k: v for k, v in spec.items() if k not in ("title", "figures", "description")}
    return Study(
        name=name, spec=spec, cases=list(cases.values()), dims=dims, coords=coords,
        kinds={d: kinds.get(d, "absolute") for d in (*dims, "rx")},
        digest=digest({"study": relevant, **{k: config.get(k) for k in DIGEST_KEYS}}),
    )


def optimum_mode(spec: dict) -> str:
    """``grid`` or ``search`` (:data:`OPTIMUM_MODES`) of a study."""
    return spec.get("optimum", "grid")


def check_config(config: dict) -> dict[str, Study]:
    """Semantic checks of a schema-validated config; returns the expanded studies to run."""
    studies = config.get("studies") or {}
    run = config.get("run")
    if run is None:
        run = list(studies)
    for i, name in enumerate(run):
        if name not in studies:
            raise ConfigError(f"run[{i}]", f"unknown study {name!r}; defined studies: {', '.join(studies)}")
    presets = config.get("resolutions") or {}
    for rname, preset in presets.items():
        if rname in registry.RESOLUTIONS:
            raise ConfigError(f"resolutions.{rname}", "must not redefine a built-in preset")
        if preset.get("base", "default") not in registry.RESOLUTIONS:
            raise ConfigError(f"resolutions.{rname}.base", f"must be one of {registry.RESOLUTIONS}")
    out = {}
    for name in run:
        spec = studies[name]
        res = spec.get("resolution", config.get("resolution", "coarse"))
        if res not in registry.RESOLUTIONS and res not in presets:
            known = sorted({*registry.RESOLUTIONS, *presets})
            raise ConfigError(f"studies.{name}.resolution", f"unknown resolution {res!r}; known: {known}")
        out[name] = expand_study(name, spec, config)
        if presets.get(res, {}).get("L") is not None and any("L" in c.values for c in out[name].cases):
            raise ConfigError(f"studies.{name}.L", f"conflicts with resolutions.{res}.L: give L in one place")
    return out


# --------------------------------------------------------------------------
# command-line fragments
# --------------------------------------------------------------------------


def resolution_args(config: dict, name: str) -> str:
    """``--resolution BASE [--h-min …]`` for a built-in or custom mesh preset."""
    if name in registry.RESOLUTIONS:
        return f"--resolution {name}"
    preset = (config.get("resolutions") or {})[name]
    parts = [f"--resolution {preset.get('base', 'default')}"]
    for k in PRESET_KEYS:
        if preset.get(k) is not None:
            v = preset[k]
            parts.append(f"{registry.flag(k)} {v if isinstance(v, str) else fmt(v)}")
    return " ".join(parts)


def relax_args(config: dict, spec: dict) -> str:
    """Study-level solver options of ``softdrop relax`` (the case parameters come from the case)."""
    solver = {**(config.get("solver") or {}), **{k: v for k, v in spec.items() if k in SOLVER_KEYS}}
    parts = []
    if solver.get("energy"):
        parts.append(f"--energy {solver['energy']}")
    if solver.get("max_steps") is not None:
        parts.append(f"--max-steps {int(solver['max_steps'])}")
    if solver.get("max_wall") is not None:
        parts.append(f"--max-wall {fmt(solver['max_wall'])}")
    if solver.get("quiet", False):  # default: the step table goes to the rule's log as it runs
        parts.append("--quiet")
    if solver.get("extra_args"):
        parts.append(str(solver["extra_args"]))
    return " ".join(parts)


def fit_args(config: dict) -> str:
    f = config.get("fit") or {}
    parts = []
    for k, opt in (("degree", "--degree"), ("min_points", "--min-points"),
                   ("max_condition", "--max-condition"), ("max_relative_residual", "--max-residual")):
        if f.get(k) is not None:
            parts.append(f"{opt} {f[k]}")
    return " ".join(parts)


# --------------------------------------------------------------------------
# manifest: what ``softdrop collect`` needs to know about a study
# --------------------------------------------------------------------------


def manifest(study: Study, paths: dict, config: dict) -> dict:
    """JSON-able description of a study: dims, coords, and the files of every case.

    ``paths`` maps "relax", "fit", "optimum" (and "search", "search_optimum" for search studies) to
    format strings with the fields study, case, rx.
    """
    optimise = study.spec.get("optimise", True)
    search = optimum_mode(study.spec) == "search"
    cases = []
    for c in study.cases:
        files = {k: paths[k].format(study=study.name, case=c.stem, rx="{rx}") for k in paths}
        cases.append({
            "coords": dict(c.coords),
            "values": {k: (float(v) if registry.BY_NAME[k].numeric else v) for k, v in c.values.items()},
            "cap_radius": c.cap_radius,
            "rx": [float(v) for v in c.rx],
            "rx_coords": list(c.rx_coords),
            "relax": [files["relax"].format(rx=r) for r in c.rx],
            "fit": files["fit"] if optimise and not search else None,
            "optimum": (files["search_optimum"] if search else files["optimum"]) if optimise else None,
            "search": files["search"] if search else None,
        })
    return {
        "study": study.name,
        "title": study.spec.get("title", study.name),
        "description": study.spec.get("description", ""),
        "dims": list(study.dims),
        "kinds": study.kinds,
        "coords": study.coords,
        "resolution": study.spec.get("resolution", config.get("resolution", "coarse")),
        "config_digest": study.digest,
        "config": study.spec,
        "curves": config.get("curves") or {},
        "fit": config.get("fit") or {},
        "cases": cases,
    }


def write_manifest(study: Study, paths: dict, config: dict, out: str, log: str | None = None) -> None:
    """Write the manifest of ``study`` to ``out`` atomically (and a one-line log)."""
    m = manifest(study, paths, config)
    with atomic_write(out) as tmp:
        tmp.write_text(json.dumps(m, indent=1))
    if log:
        with atomic_write(log) as tmp:
            tmp.write_text(f"{len(m['cases'])} cases, config digest {study.digest}\n")
