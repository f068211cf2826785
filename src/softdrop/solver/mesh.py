"""Reference domain and mesh of one droplet (gmsh → DOLFINx).

The axisymmetric reference domain Ω⁰ of the paper (Fig. 1) in the (r, z) half plane:

* substrate Ω⁰_s = [0, L] × [0, H], bonded to the rigid wafer at z = 0;
* liquid Ω⁰_ℓ = half ellipse r²/r_x² + (z − H)²/r_z² ≤ 1, z ≥ H, with r_z = r_z(V) (the paper's
  ``ellipse``), or the spherical cap of the same base radius r_x and volume V (``cap``);
* interfaces Γ_ls (liquid–substrate, interior facets), Γ_as (air–substrate), Γ_al (air–liquid),
  the wafer (bottom), the symmetry axis r = 0 and the outer wall r = L.

The mesh is graded towards the contact point (r_x, H) where the elastocapillary ridge is
singular: element size

    h = min(h_far, h_min + g_tip·d_tip, h_ridge + g·d_tip, h_interface + g·d_interface),

with d_tip the distance to the contact point, d_interface the distance to Γ_ls ∪ Γ_al, g the
growth and g_tip = :data:`TIP_GROWTH`. Around the ridge (d_tip ≲ λ_c) the elements grow slowly
(g) from h_ridge; inside, where the interfaces turn towards their Neumann directions only as a
power of the distance (docs/numerics.md, "Contact-line angles"), the mesh refines further to
h_min at the contact point at the faster rate g_tip, which costs ≈ 2π/g_tip² elements per
decade of scale. h_ridge = h_min (the ``coarse`` and ``default`` presets) is the plain
grading h_min + g·d_tip.

A spatially varying shear modulus (:mod:`softdrop.core.hypotheses`) adds one term to the min,
h_G = ℓ_G/:data:`SOFTENING_ELEMENTS` where G varies over the length ℓ_G (the width w of a local
softening, the transition width of a skin layer), growing at g beyond (:func:`softening_size`).

Resolution presets are *relative* to the problem's own length scales, so that one preset
serves droplets from nanometres to micrometres, every R/ℓ of the regime map and nondimensional
benchmarks alike: h_min scales with ℓ_tip = min(λ_c, r_x) (λ_c = γ_al/G the elastocapillary
length), h_interface with the droplet size r_x and h_far with max(H, r_x); a layer thinner than
the droplet keeps a few elements across its thickness. The outer radius L defaults to
max(3H, 3r_x). Lengths in µm (or any consistent unit).

Why a ``cap`` reference liquid gives the paper's stationary state: the liquid has no shear
energy and its volume is constrained exactly, so its reference shape enters the problem only
through its boundary: the base disk r ≤ r_x (the pinned Γ⁰_ls, same material points of the
substrate) and the volume V. Any reference liquid with the same base and volume reaches the same
stationary state (tested in ``tests/test_solver.py``), while the relaxation from the rigid
equilibrium cap is shorter than from the half ellipse.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from softdrop.core import registry
from softdrop.core.atomic import atomic_write
from softdrop.core.geometry import cap_height, ellipsoid_rz
from softdrop.core.materials import require_positive

# Physical group tags: cells ...
SUBSTRATE, LIQUID = 1, 2
# ... and facets.
GAMMA_LS, GAMMA_AS, GAMMA_AL, WAFER, AXIS, WALL = 11, 12, 13, 14, 15, 16
FACET_NAMES = {
    GAMMA_LS: "liquid_substrate",
    GAMMA_AS: "air_substrate",
    GAMMA_AL: "air_liquid",
    WAFER: "wafer",
    AXIS: "axis",
    WALL: "outer_wall",
}

#: Preset factors: h_min = tip·ℓ_tip (at the contact point), h_ridge = ridge·ℓ_tip, growth =
#: dimensionless size gradient, h_interface = interface·r_x, h_far = far·max(H, r_x). For the
#: reference case (SG186, r_x = 1 µm, H = 7 µm, λ_c = 84 nm) `default` gives h_min ≈ 2.5 nm,
#: growth 0.12, 12 nm on Γ_ls/Γ_al and 0.42 µm in the far field; `fine` halves those sizes and
#: refines the contact point itself to 1.5e-5 ℓ_tip, where the microscopic angles reach Neumann's
#: law within 1°. Their mesh convergence: docs/numerics.md and docs/reproduction.md.
PRESETS: dict[str, dict[str, float]] = {
    "coarse": {"tip": 0.25, "ridge": 0.25, "growth": 0.35, "interface": 0.06, "far": 0.25},
    "default": {"tip": 0.03, "ridge": 0.03, "growth": 0.12, "interface": 0.012, "far": 0.06},
    "fine": {"tip": 1.5e-5, "ridge": 0.015, "growth": 0.08, "interface": 0.006, "far": 0.04},
}

#: Size gradient g_tip inside the ridge zone, from h_ridge down to h_min (module docstring). The
#: angles at the contact point depend on h_min, not on this rate: 0.08, 0.16 and 0.3 give the
#: same angles within 0.03° at ≈ 70 elements per decade for 0.3 (docs/numerics.md).
TIP_GROWTH = 0.3

#: The outer radius of the domain when not given: L = max(DEFAULT_L_OVER_H·H, DEFAULT_L_OVER_RX·r_x).
#: The substrate's response to the droplet decays over the layer thickness beyond the contact
#: line, so the wall stands a few H away from the droplet and never inside it (docs/numerics.md).
DEFAULT_L_OVER_H = 3.0
DEFAULT_L_OVER_RX = 3.0
#: The far-field element size is at most this fraction of H: P2 elements across a thin layer.
FAR_FIELD_ELEMENTS_PER_H = 2.0

#: The smallest element a preset may ask for, relative to the domain's size max(H, r_x): meshing and
#: relaxation were measured to work down to 7e-10 (h_min = 5e-9 µm on H = 7 µm, docs/numerics.md).
MIN_RELATIVE_SIZE = 5e-10

#: Shapes of the reference liquid domain.
LIQUID_SHAPES = registry.INITIAL_SHAPES

#: Where G varies (softdrop.core.hypotheses), the element size is at most the variation's length
#: over SOFTENING_ELEMENTS: w within 3w of the contact point (local softening), the transition
#: width t within 3t of the depth δ and within 3δ of the contact point (skin layer: where the
#: ridge deforms it; under the droplet the indentation varies on the scale r_x ≫ δ), growing at
#: the preset's rate beyond.
SOFTENING_ELEMENTS = 4.0


@dataclass(frozen=True)
class Resolution:
    """Mesh sizes (lengths in µm).

    Attributes:
        h_min: element size at the contact point.
        growth: increase of the element size per unit distance (dimensionless).
        h_interface: element size along Γ_ls and Γ_al away from the contact point.
        h_far: largest element size, far from the droplet.
        name: preset the sizes came from (``custom`` once overridden).
        h_ridge: element size from which the grading around the ridge grows at ``growth``
            (module docstring); None: h_min.
    """

    h_min: float
    growth: float
    h_interface: float
    h_far: float
    name: str = "custom"
    h_ridge: float | None = None

    def __post_init__(self):
        if self.h_ridge is None:
            object.__setattr__(self, "h_ridge", self.h_min)
        for key in ("h_min", "h_ridge", "growth", "h_interface", "h_far"):
            require_positive(key, getattr(self, key))
        if not self.h_min <= self.h_ridge <= self.h_interface <= self.h_far:
            raise ValueError(
                f"mesh sizes must satisfy h_min <= h_ridge <= h_interface <= h_far, got h_min={self.h_min:g}, "
                f"h_ridge={self.h_ridge:g}, h_interface={self.h_interface:g}, h_far={self.h_far:g}"
            )

    @classmethod
    def preset(
        cls, name: str, *, rx: float, H: float, lambda_c: float, **overrides: float | None
    ) -> "Resolution":
        """Sizes of preset ``name`` for a droplet of base radius ``rx`` on a substrate of
        thickness ``H`` with elastocapillary length ``lambda_c``; ``overrides`` (h_min,
        growth, h_interface, h_far) replace single values when not None."""
        if name not in PRESETS:
            raise ValueError(f"resolution must be one of {sorted(PRESETS)}, got {name!r}")
        for key, value in (("rx", rx), ("H", H), ("lambda_c", lambda_c)):
            require_positive(key, value)
        f = PRESETS[name]
        sizes = {
            "h_min": f["tip"] * min(lambda_c, rx),
            "growth": f["growth"],
            "h_interface": f["interface"] * rx,
            "h_far": f["far"] * max(H, rx),
        }
        ridge = f["ridge"] * min(lambda_c, rx)
        # Small droplets: the interface size must not fall below the tip size.
        sizes["h_interface"] = max(sizes["h_interface"], sizes["h_min"], ridge)
        sizes["h_far"] = max(sizes["h_far"], sizes["h_interface"])
        # A layer thinner than the droplet keeps FAR_FIELD_ELEMENTS_PER_H elements across it.
        for key in ("h_min", "h_interface", "h_far"):
            sizes[key] = min(sizes[key], H / FAR_FIELD_ELEMENTS_PER_H)
        given = {k: v for k, v in overrides.items() if v is not None}
        sizes.update(given)
        # The ridge zone spans h_min..h_ridge; a given h_min above it (or an h_interface
        # below it) moves h_ridge with it.
        sizes["h_ridge"] = min(max(ridge, sizes["h_min"]), sizes["h_interface"])
        if sizes["h_min"] < MIN_RELATIVE_SIZE * max(H, rx):
            raise ValueError(
                f"resolution {name!r} needs h_min = {sizes['h_min']:.3g} µm at the contact point, below "
                f"{MIN_RELATIVE_SIZE:g} of the domain ({max(H, rx):g} µm): R/ℓ = rx/lambda_c = {rx / lambda_c:.3g} "
                "is beyond what this preset can resolve"
            )
        return cls(**sizes, name=name if not given else "custom")


@dataclass(frozen=True)
class Geometry:
    """The reference domain: droplet volume V (µm³), base radius r_x, substrate thickness
    H, outer radius L (µm) and the shape of the reference liquid (``cap`` or ``ellipse``)."""

    volume: float
    rx: float
    H: float
    L: float
    shape: str = "cap"

    def __post_init__(self):
        for key in ("volume", "rx", "H", "L"):
            require_positive(key, getattr(self, key))
        if self.L <= self.rx:
            raise ValueError(
                f"L (outer radius of the domain, {self.L:g} µm) must exceed the droplet's base radius rx "
                f"({self.rx:g} µm); leave it out for the default max(3 H, 3 rx)"
            )
        if self.shape not in LIQUID_SHAPES:
            raise ValueError(f"initial shape must be one of {LIQUID_SHAPES}, got {self.shape!r}")

    @property
    def rz(self) -> float:
        """Height r_z(V) of the paper's half-ellipse reference droplet."""
        return ellipsoid_rz(self.volume, self.rx)

    @property
    def height(self) -> float:
        """Apex height of the reference liquid above the substrate."""
        return self.rz if self.shape == "ellipse" else cap_height(self.volume, self.rx)

    @property
    def contact_point(self) -> tuple[float, float]:
        return (self.rx, self.H)

    @classmethod
    def create(
        cls, volume: float, rx: float, H: float, L: float | None = None, shape: str = "cap"
    ) -> "Geometry":
        return cls(volume, rx, H, default_outer_radius(rx, H) if L is None else L, shape)


def default_outer_radius(rx: float, H: float) -> float:
    """L (µm) when not given: max(DEFAULT_L_OVER_H·H, DEFAULT_L_OVER_RX·r_x)."""
    return max(DEFAULT_L_OVER_H * H, DEFAULT_L_OVER_RX * rx)


def softening_size(refinement, geometry: Geometry, resolution: Resolution, d_tip: str) -> str | None:
    """The size-field term (gmsh MathEval, in the contact-point distance ``d_tip``) that resolves
    a varying G (:data:`SOFTENING_ELEMENTS`), or None without one."""
    if refinement is None or not refinement.active:
        return None
    g = resolution.growth
    if refinement.profile == "local":
        w = refinement.w
        return f"{w / SOFTENING_ELEMENTS} + {g}*max(0, {d_tip} - {3 * w})"
    t, depth = refinement.transition, geometry.H - refinement.delta
    band = f"max(0, abs(y - {depth}) - {3 * t})"
    return f"{t / SOFTENING_ELEMENTS} + {g}*(max(0, {d_tip} - {3 * refinement.delta}) + {band})"


def build_gmsh_model(geometry: Geometry, resolution: Resolution, model_name: str = "droplet", refinement=None):
    """Create the meshed gmsh model (gmsh must be initialised by the caller); ``refinement``: a
    :class:`softdrop.core.hypotheses.Softening` whose variation of G the mesh resolves."""
    import gmsh

    g = geometry
    gmsh.model.add(model_name)
    geo = gmsh.model.geo
    p_origin = geo.addPoint(0, 0, 0)
    p_wafer_end = geo.addPoint(g.L, 0, 0)
    p_wall_top = geo.addPoint(g.L, g.H, 0)
    p_contact = geo.addPoint(g.rx, g.H, 0)
    p_centre = geo.addPoint(0, g.H, 0)
    p_apex = geo.addPoint(0, g.H + g.height, 0)

    wafer = geo.addLine(p_origin, p_wafer_end)
    wall = geo.addLine(p_wafer_end, p_wall_top)
    gamma_as = geo.addLine(p_wall_top, p_contact)
    gamma_ls = geo.addLine(p_contact, p_centre)
    axis_s = geo.addLine(p_centre, p_origin)
    if g.shape == "ellipse":
        major = p_contact if g.rx >= g.rz else p_apex
        gamma_al = geo.addEllipseArc(p_contact, p_centre, major, p_apex)
    else:
        h = g.height
        p_sphere_centre = geo.addPoint(0, g.H + h - (g.rx**2 + h**2) / (2 * h), 0)
        gamma_al = geo.addCircleArc(p_contact, p_sphere_centre, p_apex)
    axis_l = geo.addLine(p_apex, p_centre)

    substrate = geo.addPlaneSurface([geo.addCurveLoop([wafer, wall, gamma_as, gamma_ls, axis_s])])
    liquid = geo.addPlaneSurface([geo.addCurveLoop([gamma_al, axis_l, -gamma_ls])])
    geo.synchronize()

    for dim, tag, entities, name in (
        (2, SUBSTRATE, [substrate], "substrate"),
        (2, LIQUID, [liquid], "liquid"),
        (1, GAMMA_LS, [gamma_ls], FACET_NAMES[GAMMA_LS]),
        (1, GAMMA_AS, [gamma_as], FACET_NAMES[GAMMA_AS]),
        (1, GAMMA_AL, [gamma_al], FACET_NAMES[GAMMA_AL]),
        (1, WAFER, [wafer], FACET_NAMES[WAFER]),
        (1, AXIS, [axis_s, axis_l], FACET_NAMES[AXIS]),
        (1, WALL, [wall], FACET_NAMES[WALL]),
    ):
        gmsh.model.addPhysicalGroup(dim, entities, tag, name=name)

    # Size field, see the module docstring.
    r = resolution
    field = gmsh.model.mesh.field
    d_tip = field.add("Distance")
    field.setNumbers(d_tip, "PointsList", [p_contact])
    d_interface = field.add("Distance")
    field.setNumbers(d_interface, "CurvesList", [gamma_ls, gamma_al])
    interface_length = g.rx + 0.5 * np.pi * max(g.rx, g.height) * 1.5
    field.setNumber(d_interface, "Sampling", int(min(20000, 4 * interface_length / r.h_interface + 100)))
    size = field.add("MathEval")
    tip = f"min({r.h_min} + {max(TIP_GROWTH, r.growth)}*F{d_tip}, {r.h_ridge} + {r.growth}*F{d_tip})"
    sizes = f"min({tip}, {r.h_interface} + {r.growth}*F{d_interface})"
    soft = softening_size(refinement, g, r, f"F{d_tip}")
    if soft is not None:
        sizes = f"min({sizes}, {soft})"
    field.setString(size, "F", f"min({r.h_far}, {sizes})")
    field.setAsBackgroundMesh(size)
    gmsh.option.setNumber("Mesh.MeshSizeExtendFromBoundary", 0)
    gmsh.option.setNumber("Mesh.MeshSizeFromPoints", 0)
    gmsh.option.setNumber("Mesh.MeshSizeFromCurvature", 0)
    gmsh.option.setNumber("Mesh.Algorithm", 6)  # Frontal-Delaunay: smooth grading in 2D
    gmsh.model.mesh.generate(2)
    gmsh.model.mesh.optimize("Laplace2D")
    return gmsh.model


def write_msh(geometry: Geometry, resolution: Resolution, path: str | Path, refinement=None) -> Path:
    """Mesh the reference domain and write it as a gmsh ``.msh`` file (atomically); ``refinement``
    as in :func:`build_gmsh_model`."""
    import gmsh

    path = Path(path)
    gmsh.initialize(interruptible=False)
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        build_gmsh_model(geometry, resolution, refinement=refinement)
        # Parameters for provenance, checked against the case by `create_mesh`.
        gmsh.model.setAttribute("softdrop", [f"{k}={v}" for k, v in _provenance(geometry, resolution, refinement).items()])
        with atomic_write(path) as tmp:
            gmsh.write(str(tmp))
    finally:
        gmsh.finalize()
    return path


def _provenance(geometry: Geometry, resolution: Resolution, refinement=None) -> dict[str, object]:
    soft = refinement.provenance() if refinement is not None and refinement.active else {}
    return {**asdict(geometry), **{f"mesh_{k}": v for k, v in asdict(resolution).items()}, **soft}


def create_mesh(comm, geometry: Geometry, resolution: Resolution | None = None, msh: str | Path | None = None,
                refinement=None):
    """The DOLFINx mesh data (mesh, cell tags, facet tags) of the reference domain.

    Either meshes in memory with ``resolution`` or reads the gmsh file ``msh``
    (whose stored geometry, and refinement for a varying G, must equal ``geometry`` and
    ``refinement``, see :func:`build_gmsh_model`). The liquid nodes are then scaled
    vertically so that the polygonal liquid volume equals V exactly
    (:func:`correct_liquid_volume`).
    """
    import dolfinx_solver  # noqa: F401  (must precede dolfinx)
    import gmsh
    from dolfinx.io import gmsh as gmshio

    if msh is None and resolution is None:
        raise ValueError("create_mesh needs either a resolution or a mesh file")
    stored = None
    if comm.rank == 0:
        gmsh.initialize(interruptible=False)
        gmsh.option.setNumber("General.Terminal", 0)
        if msh is not None:
            gmsh.open(str(msh))
            stored = dict(item.split("=", 1) for item in gmsh.model.getAttribute("softdrop"))
        else:
            build_gmsh_model(geometry, resolution, refinement=refinement)
    try:
        stored = comm.bcast(stored, root=0)
        if msh is not None:
            _check_stored_geometry(msh, stored, geometry)
            _check_stored_refinement(msh, stored, refinement)
        data = gmshio.model_to_mesh(gmsh.model, comm, rank=0, gdim=2)
    finally:
        if comm.rank == 0:
            gmsh.finalize()
    correct_liquid_volume(data.mesh, data.cell_tags, geometry)
    return data


def _check_stored_geometry(msh, stored: dict[str, str], geometry: Geometry) -> None:
    for key in ("volume", "rx", "H", "L", "shape"):
        want = getattr(geometry, key)
        same = str(stored[key]) == str(want) or (
            key != "shape" and np.isclose(float(stored[key]), want, rtol=1e-12, atol=0)
        )
        if not same:
            raise ValueError(f"mesh file {msh} was made for {key}={stored[key]}, but this case has {key}={want}")


def _check_stored_refinement(msh, stored: dict[str, str], refinement) -> None:
    want = refinement.provenance() if refinement is not None and refinement.active else {"softening": "none"}
    have = stored.get("softening", "none")
    same = have == want["softening"] and all(
        np.isclose(float(stored[k]), v, rtol=1e-12, atol=0) for k, v in want.items() if k != "softening" and v is not None)
    if not same:
        raise ValueError(f"mesh file {msh} was refined for softening={have} "
                         f"(w={stored.get('softening_w')}, delta={stored.get('skin_depth')}), but this case has "
                         f"softening={want['softening']} (w={want.get('softening_w')}, delta={want.get('skin_depth')})")


def liquid_volume(mesh, cell_tags) -> float:
    """Axisymmetric volume 2π ∫ r dA of the (polygonal) liquid domain."""
    import dolfinx_solver  # noqa: F401
    import ufl
    from dolfinx import fem
    from mpi4py import MPI

    from softdrop.solver import jit

    dx = ufl.Measure("dx", domain=mesh, subdomain_data=cell_tags)
    r = ufl.SpatialCoordinate(mesh)[0]
    local = fem.assemble_scalar(jit.form(2 * np.pi * r * dx(LIQUID)))
    return mesh.comm.allreduce(local, op=MPI.SUM)


def correct_liquid_volume(mesh, cell_tags, geometry: Geometry) -> float:
    """Scale z − H of the liquid nodes so that the meshed liquid volume equals V.

    A straight-sided mesh of the half ellipse misses the circular segments between the
    ellipse and its chords (a relative error O(h²/r_x²)). Scaling z − H by c multiplies
    the area of every liquid triangle by c and leaves its centroid radius unchanged, so
    the axisymmetric volume becomes exactly c·V_h = V. Nodes on Γ_ls (z = H) and in the
    substrate (z ≤ H) do not move. Returns the applied factor c.
    """
    scale = geometry.volume / liquid_volume(mesh, cell_tags)
    x = mesh.geometry.x
    above = x[:, 1] > geometry.H + 1e-12 * geometry.H
    x[above, 1] = geometry.H + (x[above, 1] - geometry.H) * scale
    return scale
