"""The one declaration of every case parameter and of every option's allowed values.

A *case parameter* is a physical input of one relaxation: substrate, droplet volume V, substrate
thickness H, shear modulus G, solid opening angle ϑ_s, bulk modulus K, domain radius L, the three
surface tensions, the paper's hypotheses (softening profile of G and surface elasticity of the
solid interfaces, :mod:`softdrop.core.hypotheses`) and the initial contact-line radius r_x. Each is declared once, in
:data:`PARAMETERS`, with its name, units, validation, default, stem token and how a study may
sweep it. Everything else reads this table:

* ``softdrop relax | mesh | record-failure``: one command-line option per parameter
  (``--<name>``, ``_`` written ``-``), validated by :class:`softdrop.solver.case.CaseSpec`;
* the relaxation's netCDF file: every parameter is a scalar coordinate (:mod:`softdrop.core.output`);
* the workflow: the config schema (generated, :mod:`softdrop.study.schema`), study expansion and
  file stems (:mod:`softdrop.study.config`), collection into a dataset whose dimensions are the
  swept parameters (:mod:`softdrop.study.collect`) and the figures (:mod:`softdrop.study.figures`).

How a study may use a parameter (``sweep``):

``case``
    always a dimension of the study dataset and a token of the case stem (substrate, V, H, G, ϑ_s:
    the stems ``<substrate>/V<V>_H<H>_G<G>_ts<ϑ_s>`` of every study so far);
``axis``
    a study key that is either one number (a constant of the study, passed to every relaxation)
    or a list (a dimension of the dataset; its token is then appended to the case stem);
``grid``
    the initial contact-line radius r_x: the grid of every case, the last dimension, one
    relaxation file ``rx<r_x>.nc`` per value.

Numbers in file names and solver calls are written once by :func:`fmt`, and the solver receives
exactly that text, so file names and computed values agree. Units: µm, µm³, kPa, mN/m, degree.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass

from softdrop.core import hypotheses, materials

#: mesh presets of ``softdrop mesh`` (their factors: softdrop.solver.mesh.PRESETS)
RESOLUTIONS = ("coarse", "default", "fine")
#: substrate energy variants (softdrop.solver.model)
ENERGY_VARIANTS = ("paper", "stress-free")
#: shapes of the reference liquid domain (softdrop.solver.mesh)
INITIAL_SHAPES = ("cap", "ellipse")
#: Kelvin–Voigt schemes (softdrop.solver.relax)
SCHEMES = ("linearised", "minimising")
#: linear solvers (their PETSc options: softdrop.solver.linalg.LINEAR_SOLVERS)
LINEAR_SOLVERS = ("mumps", "superlu_dist")

#: mesh-size overrides of a resolution preset: name -> (units, meaning); option ``--<name>``
MESH_SIZES: Mapping[str, tuple[str, str]] = {
    "h_min": ("um", "element size at the contact point"),
    "growth": ("1", "grading rate of the element size away from the contact point"),
    "h_interface": ("um", "element size on Gamma_ls and Gamma_al"),
    "h_far": ("um", "far-field element size"),
    "lambda_c": ("um", "refinement length scale (default: the case's own gamma_al/G)"),
}


def fmt(x: float) -> str:
    """Canonical text of a number in file names and solver calls (6 significant digits)."""
    x = float(x)
    if not math.isfinite(x):
        raise ValueError(f"cannot format non-finite number {x!r}")
    if x == 0.0:
        return "0"
    return f"{x:.6g}"


def flag(name: str) -> str:
    """The command-line option of a parameter or option name: ``theta_s`` -> ``--theta-s``."""
    return "--" + name.replace("_", "-")


@dataclass(frozen=True)
class Domain:
    """The values a parameter admits: ``check(name, value)`` returns the validated value or
    raises ``ValueError`` naming the parameter; ``schema`` is the JSON schema of one value."""

    check: Callable[[str, object], object]
    schema: Mapping


def _solid_angle(name, value):
    return materials.require_angle(name, value, 0.0, 180.0, lo_closed=True)


def _substrate(name, value):
    return materials.get_substrate(value).name


POSITIVE = Domain(materials.require_positive, {"type": "number", "exclusiveMinimum": 0})
NONNEGATIVE = Domain(materials.require_nonnegative, {"type": "number", "minimum": 0})
SOLID_ANGLE = Domain(_solid_angle, {"type": "number", "minimum": 0, "exclusiveMaximum": 180})
SUBSTRATE = Domain(_substrate, {"type": "string", "minLength": 1})
PROFILE = Domain(hypotheses.check_profile, {"type": "string", "enum": list(hypotheses.PROFILES)})
FRACTION = Domain(hypotheses.check_fraction, {"type": "number", "exclusiveMinimum": 0, "maximum": 1})
REAL = Domain(lambda name, value: hypotheses._finite(name, value), {"type": "number"})


@dataclass(frozen=True)
class Parameter:
    """One case parameter (see the module docstring).

    Attributes:
        name: config key, dataset coordinate, ``CaseSpec.create`` keyword; option ``--<name>``.
        units: udunits spelling (ASCII) of the coordinate; "" for the substrate name.
        long_name: CF long_name.
        symbol: short label in figures and help texts.
        domain: validation and JSON schema of one value.
        token: prefix of the value in file stems (``V0.85``, ``ts40``, ``K1e+06``).
        sweep: ``case``, ``axis`` or ``grid``.
        default: the constant default, or None.
        derived: how the default is found when there is no constant (for help texts and docs).
        from_substrate: the attribute of :class:`softdrop.core.materials.Substrate` that is the
            default (a study may also give factors of it when ``relative``).
        relative: a study may give ``{relative: [f, …]}`` factors of the substrate's value.
        mesh: the reference mesh depends on it (it is part of the mesh file name).
        required: every study gives it; so does ``softdrop relax`` unless there is a default.
    """

    name: str
    units: str
    long_name: str
    symbol: str
    domain: Domain
    token: str
    sweep: str
    default: float | str | None = None
    derived: str = ""
    from_substrate: str | None = None
    relative: bool = False
    mesh: bool = False
    required: bool = False

    @property
    def flag(self) -> str:
        return flag(self.name)

    @property
    def numeric(self) -> bool:
        return self.domain.schema.get("type") == "number"

    def check(self, value):
        return self.domain.check(self.name, value)

    def default_text(self) -> str:
        if self.default is not None:
            text = self.default if isinstance(self.default, str) else f"{self.default:g}"
            return f"{text} ({self.derived})" if self.derived else text
        return self.derived or (f"the substrate's {self.from_substrate}" if self.from_substrate else "")


CASE, AXIS, GRID = "case", "axis", "grid"

#: every case parameter, in the order of dataset dimensions, stem tokens and command lines
PARAMETERS: tuple[Parameter, ...] = (
    Parameter("substrate", "", "substrate (softdrop.core.materials.SUBSTRATES)", "substrate", SUBSTRATE,
              token="", sweep=CASE, default="SG186", mesh=True, required=True),
    Parameter("volume", "um3", "droplet volume V", "V", POSITIVE, token="V", sweep=CASE, mesh=True,
              required=True),
    Parameter("H", "um", "substrate thickness H", "H", POSITIVE, token="H", sweep=CASE, from_substrate="H",
              mesh=True),
    Parameter("G", "kPa", "shear modulus G", "G", POSITIVE, token="G", sweep=CASE, from_substrate="G",
              relative=True),
    Parameter("theta_s", "degree", "solid opening angle theta_s of the Neumann construction", "ϑs", SOLID_ANGLE,
              token="ts", sweep=CASE, default=0.0, derived="the substrate's hybrid tensions; > 0: the Neumann "
              "construction at the substrate's Young angle"),
    Parameter("K", "kPa", "substrate bulk modulus K in K/2 (J - 1)^2 (the liquid is incompressible)", "K", POSITIVE, token="K", sweep=AXIS,
              derived="a fixed multiple of G (softdrop.solver.model.K_OVER_G)"),
    Parameter("L", "um", "outer radius L of the computational domain", "L", POSITIVE, token="L", sweep=AXIS,
              derived="max(3 H, 3 r_x) (softdrop.solver.mesh.default_outer_radius)", mesh=True),
    Parameter("gamma_as", "mN/m", "substrate-air surface tension gamma_as", "γas", POSITIVE, token="gas",
              sweep=AXIS, derived="the substrate's (or the Neumann construction's at theta_s); give all three"),
    Parameter("gamma_al", "mN/m", "liquid-air surface tension gamma_al", "γal", POSITIVE, token="gal",
              sweep=AXIS, derived="the substrate's (or the Neumann construction's at theta_s); give all three"),
    Parameter("gamma_ls", "mN/m", "liquid-substrate surface tension gamma_ls", "γls", NONNEGATIVE, token="gls",
              sweep=AXIS, derived="the substrate's (or the Neumann construction's at theta_s); give all three"),
    # The paper's hypotheses (softdrop.core.hypotheses): a spatially varying G, strain-dependent
    # surface energies W_ij(J_s) = gamma_ij + upsilon_ij (J_s - 1) + Lambda_ij (J_s - 1)^2 / 2.
    Parameter("softening", "", "shear-modulus profile G(X) (none, local: Gaussian around the reference contact "
              "point, skin: soft layer below the surface)", "softening", PROFILE, token="sf", sweep=AXIS,
              default="none", mesh=True),
    Parameter("softening_s", "1", "softened over bulk shear modulus s = G/G0 at the contact point (local) or in "
              "the skin layer (skin)", "s", FRACTION, token="ss", sweep=AXIS, default=1.0),
    Parameter("softening_w", "um", "width w of the local softening exp(-|X - X_c|^2 / (2 w^2))", "w", POSITIVE,
              token="sw", sweep=AXIS, derived="required with softening local", mesh=True),
    Parameter("skin_depth", "um", "depth delta of the soft skin layer", "δ", POSITIVE, token="sd", sweep=AXIS,
              derived="required with softening skin", mesh=True),
    Parameter("upsilon_as", "mN/m", "reference surface stress upsilon_as of the substrate-air interface", "Υas",
              REAL, token="Yas", sweep=AXIS, derived="the case's gamma_as (no Shuttleworth effect)"),
    Parameter("upsilon_ls", "mN/m", "reference surface stress upsilon_ls of the liquid-substrate interface", "Υls",
              REAL, token="Yls", sweep=AXIS, derived="the case's gamma_ls (no Shuttleworth effect)"),
    Parameter("Lambda_as", "mN/m", "surface elastic modulus Lambda_as of the substrate-air interface "
              "(100 mN/m: 1 mN/m per percent of stretch)", "Λas", REAL, token="Las", sweep=AXIS, default=0.0),
    Parameter("Lambda_ls", "mN/m", "surface elastic modulus Lambda_ls of the liquid-substrate interface "
              "(100 mN/m: 1 mN/m per percent of stretch)", "Λls", REAL, token="Lls", sweep=AXIS, default=0.0),
    Parameter("rx", "um", "initial contact-line radius r_x (pinned)", "r_x", POSITIVE, token="rx", sweep=GRID,
              mesh=True, required=True),
)

BY_NAME: Mapping[str, Parameter] = {p.name: p for p in PARAMETERS}
#: parameters that can be dimensions of a study dataset besides the grid r_x
CASE_PARAMETERS = tuple(p for p in PARAMETERS if p.sweep in (CASE, AXIS))
#: the three surface tensions: all three or none (softdrop.core.materials.case_tensions)
TENSIONS = ("gamma_as", "gamma_al", "gamma_ls")


def validate(values: Mapping[str, object]) -> dict[str, object]:
    """The validated values (floats, the canonical substrate name) of the given parameters;
    ``None`` means "default" and is kept. Raises ``ValueError`` naming the first bad parameter."""
    out = {}
    for name, value in values.items():
        out[name] = None if value is None else BY_NAME[name].check(value)
    return out


def _tokens(values: Mapping[str, str], names: Iterable[str]) -> str:
    return "_".join(f"{BY_NAME[n].token}{values[n]}" for n in names)


def case_stem(values: Mapping[str, str], axes: Iterable[str] = ()) -> str:
    """``<substrate>/V<V>_H<H>_G<G>_ts<ϑ_s>`` plus ``_<token><value>`` for every swept ``axis``
    parameter among ``axes``; ``values`` holds the canonical texts (:func:`fmt`)."""
    axes = set(axes)
    names = [p.name for p in CASE_PARAMETERS[1:] if p.sweep == CASE or p.name in axes]
    return f"{values['substrate']}/{_tokens(values, names)}"


def mesh_stem(values: Mapping[str, str], rx: str, lambda_c: str | None = None) -> str:
    """``<substrate>/V<V>_H<H>_rx<r_x>`` (with ``_L<L>`` before ``_rx`` when L is given, and
    ``_lc<λ_c>`` when the mesh is refined for a length λ_c other than the substrate's nominal
    γ_al/G): one reference mesh serves every G, ϑ_s, K and tension set of a geometry with the
    same refinement length, and every study."""
    names = [p.name for p in PARAMETERS[1:] if p.mesh and p.sweep != GRID and p.name in values]
    lc = f"_lc{lambda_c}" if lambda_c is not None else ""
    return f"{values['substrate']}/{_tokens({**values}, names)}{lc}_rx{rx}"


def command_line(values: Mapping[str, str], names: Iterable[str] | None = None) -> str:
    """``--substrate SG186 --volume 0.85 …``: the options of the given parameter texts, in
    registry order (only ``names`` when given)."""
    keep = set(values) if names is None else set(names) & set(values)
    return " ".join(f"{p.flag} {values[p.name]}" for p in PARAMETERS if p.name in keep)
