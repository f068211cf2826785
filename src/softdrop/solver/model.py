"""The free energy of the axisymmetric sharp-interface model, written once in UFL.

Paper, eq. (sharp_lagrange_energy): for the deformation χ = X + u of the reference
domain Ω⁰ = Ω⁰_s ∪ Ω⁰_ℓ,

    F(χ) = ∫_{Ω⁰_s} W_el(F) dx + ∫_{Ω⁰_s} K/2 (det F − 1)² dx + Σ_ij ∫_{Γ⁰_ij} γ_ij |cof(F) N| da,
    subject to  V(χ) = ∫_{Ω⁰_ℓ} det F dx = V⁰,

with dx = 2π r dr dz, da = 2π r ds and the axisymmetric 3×3 deformation gradient

    F = [[∂_r χ_r, 0, ∂_z χ_r], [0, χ_r / r, 0], [∂_r χ_z, 0, ∂_z χ_z]].

Substrate. Two elastic energies are available; K (``--K``, default 1000 G) is the substrate's
bulk modulus only:

* ``paper``:       W_el = G/2 tr(FᵀF − I), the paper's literal neo-Hookean energy. It is not
  stress free at F = I (first Piola stress G·I), so together with K/2 (J − 1)² the substrate
  contracts uniformly by a relative amount G/(K + G) before any droplet acts. Shapes are
  therefore measured against the deformed far-field surface, never against z = H.
* ``stress-free``: W_el = G/2 (tr(FᵀF) − 3 − 2 ln J), the compressible neo-Hookean energy with
  zero stress in the reference state. The two differ exactly by G ln J.

The paper's hypotheses (:mod:`softdrop.core.hypotheses`, issue 11), both off by default: a
shear modulus G(X) = G₀ g(X) of the reference coordinates (local softening around the contact
point or a soft skin layer) with K(X) = K₀ g(X), and on Γ_as, Γ_ls the strain-dependent surface
energy W_ij(J_s) = γ_ij + Υ_ij (J_s − 1) + ½ Λ_ij (J_s − 1)² per reference area, J_s = |cof F N|,
in place of γ_ij J_s (Γ_al keeps γ_al J_s).

Liquid. The paper's liquid term ∫_{Ω⁰_ℓ} K/2 (det F − 1)² with K ≫ G is replaced by its
incompressible limit: the liquid has no shear energy, so for a given deformed volume V the
pointwise term is minimal at uniform J = V/V⁰ (Jensen), K V⁰/2 (V/V⁰ − 1)², and K → ∞ turns it
into the constraint V = V⁰. It is imposed exactly by a Lagrange multiplier p, the liquid's
pressure over the air's (kPa), in :class:`softdrop.solver.relax.Relaxation`; so the volume no
longer depends on the substrate's G (a finite K tied to G crushes a small droplet on a soft
substrate: its Laplace pressure 2γ_al/R exceeds K). V is integrated exactly (degree 4 is exact
for det F · r of a P2 map on straight triangles); a pointwise form on quadrature points either
locks the liquid or leaks volume between them.

Mesh quality. The liquid's interior nodes carry no energy: det F is a null Lagrangian, so V
depends only on the liquid's boundary, and a reparametrisation of the liquid costs the paper's
energy nothing. The Newton system therefore moves them as the harmonic extension (in the
dissipation metric) of the boundary's motion. Only the tangential positions of the Γ_al nodes
need a rule; against their collapse at the contact line a mesh-quality functional acts on Γ_al,

    E_mesh = k ā ∫_Γ⁰ (s − 1 − ln s) dA⁰,   s = a/ā,

with a = 1 + σ = |cof F N| the local and ā = |Γ_al|/|Γ⁰_al| the mean area stretch (an exact
functional of u; its Hessian has a rank-two dense part, :meth:`DropletModel.mesh_energy`). It
vanishes, with its forces, for a uniform stretch, so it does not change what the flow converges
to in the continuum; its normal force is a surface-tension perturbation k(1 − 1/s + Q/A⁰),
bounded whatever the overall compression of Γ_al. On a mesh it acts like a mesh dependence and
is reported as ``energy_mesh`` (its size against the mesh error: docs/numerics.md).

A second numerical term, on by default (``softdrop relax --no-orientation-barrier`` and
``Settings.orientation_barrier`` turn it off), keeps the substrate's P2 cells from folding *between* the quadrature
points, where the three-point rule does not see det F (docs/numerics.md, "Folds between the
quadrature points"): a logarithmic barrier on the in-plane Jacobian j and the hoop stretch h of
each substrate cell at its vertices, edge midpoints and centroid,

    E_barrier = μ_b 2π r_x Σ_cells |T| Σ_p (1/7) β(q_p),   β(q) = −ln(q/ε) + q/ε − 1 for q < ε, else 0 (relaxed below q = 0.01 ε),

for q = j and q = h, ε = :data:`ORIENTATION_BARRIER_THRESHOLD`, μ_b = :data:`ORIENTATION_BARRIER_MODULUS`·G
(μ_b = 0 when off: its forms are then not assembled; on, its force and Hessian are assembled
only at states where some point has q < ε, ``Relaxation.barrier_engaged``).
It is zero with its force and Hessian wherever every such point has j, h ≥ ε, and continued below
q = 0.01 ε by its quadratic Taylor polynomial (:data:`ORIENTATION_BARRIER_RELAXED`): a folded state
(a warm start carried onto another mesh can be one) has a large but finite energy, and such a start
flows without the barrier until it is unfolded (``Relaxation.barrier_deferred_at_start``). It is
reported as ``energy_barrier`` and, like ``energy_mesh``, left out of ``energy_physical``. It is the
default since its cost and its effect on the studies were measured (docs/numerics.md, "The
orientation barrier by default").

Energies are assembled *relative to the far-field state* u₀ (undeformed interfaces, substrate
uniformly compressed as by the literal energy alone): each surface integrand is
γ(|cof F N| − 1) and each substrate density W(F) − W(F₀), so that the objective seen by Newton's
line search is O(droplet energy) instead of being dominated by γ_as π L² or by the
pre-compression; the full energy adds the constants Σ γ_ij |Γ⁰_ij| + W(F₀)|Ω⁰_s|.

Units: µm, kPa, mN/m → fJ (any consistent units work).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import dolfinx_solver  # noqa: F401  (loads MPI/PETSc; must precede dolfinx and petsc4py)
import numpy as np
import ufl
from dolfinx import fem
from mpi4py import MPI

from softdrop.core.hypotheses import Softening, SurfaceElasticity
from softdrop.core.materials import Tensions, require_positive
from softdrop.core.registry import ENERGY_VARIANTS
from softdrop.solver import jit
from softdrop.solver.mesh import AXIS, GAMMA_AL, GAMMA_AS, GAMMA_LS, LIQUID, SUBSTRATE, WAFER, WALL, Geometry

#: The substrate's bulk modulus K = K_OVER_G · G unless given (Poisson ratio 0.4995: nearly
#: incompressible, as the paper's K ≫ G). The liquid is exactly incompressible (module docstring).
K_OVER_G = 1000.0

#: Quadrature. Cell integrals use a degree-2 (3-point) rule in both phases: with P2
#: displacements it is the full rule for the shear energy (no spurious zero-energy modes), while
#: it imposes only 3 volumetric constraints per triangle against ≈4 displacement DOFs, so the
#: nearly incompressible substrate does not lock. All cell integrals of one form share the degree:
#: FFCx 0.11 assembles a wrong Jacobian when one form mixes cell integrals of different degrees
#: with the polynomial volumetric term (docs/numerics.md).
CELL_QUADRATURE_DEGREE = 2
#: k_s of the liquid–air mesh-quality functional, in units of γ_al (module docstring): the
#: logarithmic barrier keeps Γ_al segments from collapsing where a strongly deforming droplet
#: compresses its surface, and is ≈ k_s (s − 1)²/2, i.e. weak, for moderate non-uniformity of the
#: stretch (docs/numerics.md).
LIQUID_SURFACE_MESH_MODULUS = 0.1
#: The deformed liquid volume ∫ det F 2πr dx: det F · r is a polynomial of degree 4 for a P2
#: map on straight triangles, integrated exactly by a degree-4 rule (forms of its own, see above).
VOLUME_QUADRATURE_DEGREE = 4
#: Facet integrals of |cof F N| r (a square root of a quadratic along each edge): degree 4 is
#: converged against degree 8 far below the stopping tolerance (docs/numerics.md).
FACET_QUADRATURE_DEGREE = 4
#: The orientation barrier (module docstring): active where the in-plane Jacobian or the hoop
#: stretch of a substrate cell falls below ORIENTATION_BARRIER_THRESHOLD at one of its
#: ORIENTATION_BARRIER_POINTS; its modulus is ORIENTATION_BARRIER_MODULUS·G. Measured
#: (docs/numerics.md, "The orientation barrier"): the twelve points of benchmarks/regimes.py keep
#: every printed observable, eight of them every Newton count; lens13 takes 119 instead of 194 and
#: ends fold-free, lens, lens-thick and engulfed take 95, 53 and 55 (79, 33 and 44 without); the soft
#: thin-layer corner converges wherever p < K. With the unrelaxed logarithm, thresholds 0.05–0.1 and
#: moduli 1–10 G gave lens 73–84, and thresholds 0.001–0.1 lens-thick 49–54 and engulfed 55.
ORIENTATION_BARRIER_THRESHOLD = 0.1
ORIENTATION_BARRIER_MODULUS = 10.0
#: Below ORIENTATION_BARRIER_RELAXED·ε the logarithm is continued by its quadratic Taylor polynomial
#: (a relaxed barrier): a folded state has a large but finite energy.
ORIENTATION_BARRIER_RELAXED = 0.01
#: Reference-triangle points of the barrier, equally weighted: the vertices, the edge midpoints
#: and the centroid (a P2 cell's j is quadratic: these see it fold where the three quadrature
#: points do not).
ORIENTATION_BARRIER_POINTS = np.array(
    [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [0.5, 0.0], [0.5, 0.5], [0.0, 0.5], [1.0 / 3.0, 1.0 / 3.0]])


@dataclass(frozen=True)
class Parameters:
    """Physical parameters of one case.

    Attributes:
        G: substrate shear modulus (kPa).
        K: substrate bulk modulus in K/2 (J − 1)² (kPa); the liquid is incompressible.
        tensions: γ_as, γ_al, γ_ls (mN/m).
        energy: ``paper`` or ``stress-free`` substrate energy (module docstring).
        softening: the profile G(X)/G₀ (:class:`softdrop.core.hypotheses.Softening`); G and K
            are then the bulk values G₀, K₀, and K(X) = K₀ G(X)/G₀.
        surface: W_ij(J_s) of Γ_as and Γ_ls (:class:`softdrop.core.hypotheses.SurfaceElasticity`);
            None: γ_ij J_s.
    """

    G: float
    K: float
    tensions: Tensions
    energy: str = "paper"
    softening: Softening = Softening()
    surface: SurfaceElasticity | None = None

    def __post_init__(self):
        require_positive("G", self.G)
        require_positive("K", self.K)
        if self.energy not in ENERGY_VARIANTS:
            raise ValueError(f"energy must be one of {ENERGY_VARIANTS}, got {self.energy!r}")

    @classmethod
    def create(cls, G: float, tensions: Tensions, K: float | None = None, energy: str = "paper",
               softening: Softening | None = None, surface: SurfaceElasticity | None = None):
        return cls(G=G, K=K_OVER_G * G if K is None else K, tensions=tensions, energy=energy,
                   softening=softening or Softening(), surface=surface)


def axisymmetric_gradient(u, r):
    """3×3 gradient of an axisymmetric vector field (u_r, u_z) in (r, θ, z) components."""
    return ufl.as_matrix(
        [
            [u[0].dx(0), 0, u[0].dx(1)],
            [0, u[0] / r, 0],
            [u[1].dx(0), 0, u[1].dx(1)],
        ]
    )


# The kinematic quantities below are written in the displacement gradient D = F − I without
# cancellation: J − 1, tr(FᵀF) − 3 and |cof(F) N| − 1 are all O(D), while forming them from F
# loses ~1e-16 of O(1) per quadrature point; times G or K and |Ω_s| that energy noise would be
# above what the stationarity test of a 13 nm droplet must resolve.


def dilatation(D):
    """J − 1 = det(I + D) − 1 = tr D + ½(tr² D − tr D²) + det D for the displacement gradient D."""
    return ufl.tr(D) + (ufl.tr(D) ** 2 - ufl.tr(D * D)) / 2 + ufl.det(D)


def area_stretch_minus_one(D, N):
    """|cof(F) N| − 1 for F = I + D and a surface with unit normal N (deformed over reference
    area, minus one), using cof(I + D) = (1 + tr D) I − Dᵀ + cof D."""
    d = ufl.tr(D) * N - D.T * N + ufl.cofac(D) * N
    return (2 * ufl.dot(N, d) + ufl.dot(d, d)) / (ufl.sqrt(ufl.dot(N + d, N + d)) + 1)


def smallest_cell_size(mesh) -> float:
    """Smallest cell diameter of the mesh (all ranks)."""
    cells = np.arange(mesh.topology.index_map(mesh.topology.dim).size_local, dtype=np.int32)
    local = float(mesh.h(mesh.topology.dim, cells).min()) if cells.size else np.inf
    return mesh.comm.allreduce(local, op=MPI.MIN)


def stretch_measure(F):
    """The paper's local stretch sqrt(tr(FᵀF)/3) (1 in the reference state)."""
    return ufl.sqrt(ufl.tr(F.T * F) / 3)


class DropletModel:
    """Function space, energy, volume constraint, Kelvin–Voigt incremental functional and
    boundary conditions.

    The incremental minimisation step from u_n with pseudo-time step τ minimises

        Φ_τ(u) = F(u) + 1/(2τ) s(u − u_n, u − u_n),   s(v, v) = ∫_Ω μ(ρ) ∇v : ∇v dx,

    on the constraint manifold V(u) = V⁰ (the Kelvin–Voigt dissipation of the paper's gradient
    flow), so every accepted step satisfies F(u_{n+1}) ≤ Φ_τ(u_{n+1}) ≤ F(u_n) (discrete energy
    descent). The viscosity is graded towards the contact point, μ(ρ) = μ₀ (1 + ℓ_μ/ρ) with ρ the
    reference distance to the contact point: with a uniform μ the corner liquid element folds
    early in the flow, while the grading only changes the path to the stationary state.
    μ₀ = γ_al / r_x makes τ a multiple of the capillary time μ₀ r_x / γ_al.
    """

    def __init__(self, mesh_data, geometry: Geometry, params: Parameters, viscosity_length: float | None = None):
        self.mesh = mesh = mesh_data.mesh
        self.cell_tags = mesh_data.cell_tags
        self.facet_tags = mesh_data.facet_tags
        self.geometry = geometry
        self.params = params
        mesh.topology.create_connectivity(mesh.topology.dim - 1, mesh.topology.dim)

        self.V = fem.functionspace(mesh, ("Lagrange", 2, (2,)))
        self.u = fem.Function(self.V, name="displacement")
        self.u_old = fem.Function(self.V, name="displacement_previous")
        self.pressure_guess: float | None = None  # a warm start's pressure (kPa): initial_pressure
        self.tau = fem.Constant(mesh, 1.0)

        x = ufl.SpatialCoordinate(mesh)
        r = x[0]
        two_pi_r = 2 * np.pi * r
        dx = ufl.Measure(
            "dx", domain=mesh, subdomain_data=self.cell_tags, metadata={"quadrature_degree": CELL_QUADRATURE_DEGREE}
        )
        ds = ufl.Measure(
            "ds", domain=mesh, subdomain_data=self.facet_tags, metadata={"quadrature_degree": FACET_QUADRATURE_DEGREE}
        )
        dS = ufl.Measure(
            "dS", domain=mesh, subdomain_data=self.facet_tags, metadata={"quadrature_degree": FACET_QUADRATURE_DEGREE}
        )
        n2 = ufl.FacetNormal(mesh)
        N = ufl.as_vector([n2[0], 0, n2[1]])

        u = self.u
        D = axisymmetric_gradient(u, r)  # displacement gradient F − I
        F = ufl.Identity(3) + D
        dJ = dilatation(D)
        self.F, self.J = F, 1 + dJ
        # J = det F is the in-plane Jacobian det ∂(χ_r, χ_z)/∂(r, z) times the hoop stretch χ_r/r:
        # J > 0 alone admits a cell folded in its plane and across the axis at once, the signs
        # cancelling. An orientation-preserving deformation keeps both factors positive
        # (Relaxation.min_orientation tests them).
        self.plane_jacobian = (1 + D[0, 0]) * (1 + D[2, 2]) - D[0, 2] * D[2, 0]
        self.hoop_stretch = 1 + D[1, 1]
        # The case's numbers enter the forms as Constants, not as literals: FFCx compiles a form
        # per signature, and a literal G, γ or contact point makes every case of a sweep a new
        # signature (a cold compile took 20 s of a 26 s coarse relaxation; docs/numerics.md).
        G, K = self.constant(params.G), self.constant(params.K)
        gam = params.tensions
        gamma = {key: self.constant(getattr(gam, f"gamma_{key}")) for key in ("as", "al", "ls")}
        # The paper's hypotheses (softdrop.core.hypotheses). Softening: G(X) = G₀ g(X) of the
        # reference coordinates and K(X) = K₀ g(X) (K/G kept locally: the literal energy's
        # far-field state stays the uniform compression λ = K/(K + G), see that module), so the
        # far-field constants scale with ∫ g dx. Without a profile the constants G₀, K₀ stay.
        softening = params.softening
        self.modulus_factor = None if not softening.active else softening.factor(x[0], x[1], geometry.contact_point, ufl)
        if self.modulus_factor is not None:
            G, K = G * self.modulus_factor, K * self.modulus_factor

        # Substrate densities relative to the far-field state F₀ = I + D₀, D₀ = (λ − 1) e_z⊗e_z
        # (:meth:`uniform_compression`), subtracted exactly inside the integrand, so that the
        # assembled energy carries no large constant (the literal energy's pre-compression of a
        # stiff substrate alone is ~G²/K |Ω_s|). With D' = D − D₀:
        #   tr(FᵀF) − tr(F₀ᵀF₀) = 2 tr D' + D' : (D' + 2 D₀),
        #   (J − 1)² − (λ − 1)² = (dJ − (λ − 1)) (dJ + (λ − 1)).
        lam_value = self.uniform_compression()
        lam = self.constant(lam_value)
        D0 = ufl.as_matrix([[0, 0, 0], [0, 0, 0], [0, 0, lam - 1]])
        Dp = D - D0
        I1_change = 2 * ufl.tr(Dp) + ufl.inner(Dp, Dp + 2 * D0)
        if params.energy == "paper":
            W_el = G / 2 * I1_change
        else:  # λ = 1, D₀ = 0
            W_el = G / 2 * (I1_change - 2 * ufl.ln(1 + dJ))
        W_vol = K / 2 * (dJ - (lam - 1)) * (dJ + (lam - 1))
        # A volumetric stiffening ΔK/2 (J − λ)² for the start of a relaxation whose droplet pressure
        # exceeds K (softdrop.solver.relax, "stiff start"): it and its stress vanish in the far-field
        # state, and ΔK = 0 in the physical energy (every reported energy and stationary state).
        self.bulk_stiffening = fem.Constant(mesh, 0.0)  # ΔK (kPa)
        W_vol = W_vol + self.bulk_stiffening / 2 * (dJ - (lam - 1)) ** 2
        self.far_field_density = {  # of the bulk moduli G₀, K₀ (times ∫ G/G₀ dx: modulus_volume)
            "elastic": params.G / 2 * (lam_value**2 - 1) if params.energy == "paper" else 0.0,
            "volumetric": params.K / 2 * (lam_value - 1) ** 2,
        }
        self.mesh_modulus = LIQUID_SURFACE_MESH_MODULUS * gam.gamma_al
        sigma_al = area_stretch_minus_one(D, N)
        # Solid interfaces: W_ij(J_s) − γ_ij = Υ σ + ½ Λ σ², σ = J_s − 1, per reference area
        # (softdrop.core.hypotheses); Υ = γ, Λ = 0 is the paper's γ_ij σ.
        self.solid_stretch = {"as": area_stretch_minus_one(D, N), "ls": area_stretch_minus_one(D("+"), N("+"))}
        surface = params.surface

        def solid_density(key):
            sigma = self.solid_stretch[key]
            if surface is None:
                return gamma[key] * sigma
            law = surface[key]
            if law.Lambda == 0.0:
                return law.upsilon * sigma
            return law.upsilon * sigma + 0.5 * law.Lambda * sigma**2

        # Γ_ls is an interior facet. u is continuous across it and cof(F) N = (F t) × (F e_θ)
        # involves only derivatives along the interface, so both sides give the same value.
        self.energy_forms_ufl = {
            "elastic": W_el * two_pi_r * dx(SUBSTRATE),
            "volumetric": W_vol * two_pi_r * dx(SUBSTRATE),
            "as": solid_density("as") * two_pi_r * ds(GAMMA_AS),
            "al": gamma["al"] * sigma_al * two_pi_r * ds(GAMMA_AL),
            "ls": solid_density("ls") * two_pi_r("+") * dS(GAMMA_LS),
        }
        energy = sum(self.energy_forms_ufl.values())

        # Kelvin–Voigt dissipation with graded viscosity.
        r_tip, z_tip = (self.constant(c) for c in geometry.contact_point)
        ell = self.constant(0.1 * geometry.rx if viscosity_length is None else viscosity_length)
        rho = ufl.sqrt((x[0] - r_tip) ** 2 + (x[1] - z_tip) ** 2)
        mu = self.constant(gam.gamma_al / geometry.rx) * (1 + ell / rho)  # μ₀ = γ_al/r_x
        grad_w = axisymmetric_gradient(u - self.u_old, r)
        dissipation_density = mu / 2 * ufl.inner(grad_w, grad_w) * two_pi_r
        self.incremental_ufl = energy + dissipation_density / self.tau * dx
        # Hessian of s/2 (independent of u): the dissipation metric M used to make an
        # indefinite Newton system definite (see Relaxation).
        v, du = ufl.TestFunction(self.V), ufl.TrialFunction(self.V)
        self.metric_ufl = ufl.derivative(ufl.derivative(dissipation_density * dx, u, v), u, du)
        self.residual_ufl = ufl.derivative(self.incremental_ufl, u, v)
        self.jacobian_ufl = ufl.derivative(self.residual_ufl, u, du)

        self.energy_forms = {k: jit.form(f) for k, f in self.energy_forms_ufl.items()}
        self.incremental = jit.form(self.incremental_ufl)
        self.residual = jit.form(self.residual_ufl)
        self.jacobian = jit.form(self.jacobian_ufl)
        self.metric = jit.form(self.metric_ufl)
        self.bcs = self._boundary_conditions()

        # Liquid volume V(u) (the constraint), its gradient g = ∂V/∂u and Hessian ∂²V/∂u²
        # (exact quadrature, own forms).
        dx_exact = ufl.Measure(
            "dx", domain=mesh, subdomain_data=self.cell_tags, metadata={"quadrature_degree": VOLUME_QUADRATURE_DEGREE}
        )
        volume_change_ufl = dJ * two_pi_r * dx_exact(LIQUID)  # V − V⁰
        self.volume_change = jit.form(volume_change_ufl)
        self.volume_gradient = jit.form(ufl.derivative(volume_change_ufl, u, v))
        self.volume_hessian = jit.form(ufl.derivative(ufl.derivative(volume_change_ufl, u, v), u, du))
        self.reference_volume = self._assemble(jit.form(two_pi_r * dx_exact(LIQUID)))  # V⁰ (= V after the mesh correction)

        # The two integrals the mesh-quality functional of Γ_al is built from (:meth:`mesh_energy`),
        # S₁ = A − A⁰ = ∫ σ dA⁰ and S₂ = ∫ ln(1 + σ) dA⁰, with their gradients and Hessians.
        mesh_integrals = (sigma_al * two_pi_r * ds(GAMMA_AL), ufl.ln(1 + sigma_al) * two_pi_r * ds(GAMMA_AL))
        self.mesh_integrals = [jit.form(f) for f in mesh_integrals]
        self.mesh_gradients = [jit.form(ufl.derivative(f, u, v)) for f in mesh_integrals]
        self.mesh_hessians = [jit.form(ufl.derivative(ufl.derivative(f, u, v), u, du)) for f in mesh_integrals]

        # The orientation barrier (module docstring), in forms of its own (its custom rule). On the
        # axis the hoop stretch χ_r/r is its limit 1 + ∂u_r/∂r.
        barrier_points = ORIENTATION_BARRIER_POINTS
        dx_barrier = ufl.Measure("dx", domain=mesh, subdomain_data=self.cell_tags, metadata={
            "quadrature_rule": "custom", "quadrature_points": barrier_points,
            "quadrature_weights": np.full(len(barrier_points), 0.5 / len(barrier_points))})
        # μ_b: ORIENTATION_BARRIER_MODULUS·G (on, the default) or 0 (off), set by the relaxation
        # (Settings.orientation_barrier); off, the barrier is not assembled (barrier_active).
        self.barrier_modulus = fem.Constant(mesh, 0.0)
        eps, mu_b = ORIENTATION_BARRIER_THRESHOLD, self.barrier_modulus

        def barrier_density(q):
            # β(s) = −ln s + s − 1 (s = q/ε < 1), continued below s₀ = ORIENTATION_BARRIER_RELAXED by
            # its second-order Taylor polynomial: finite (and C²) for a folded state.
            s_q, s0 = q / eps, ORIENTATION_BARRIER_RELAXED
            logarithmic = -ufl.ln(ufl.max_value(s_q, s0)) + s_q - 1
            d = s_q - s0
            quadratic = (-math.log(s0) + s0 - 1) + (1 - 1 / s0) * d + d**2 / (2 * s0**2)
            inner = ufl.conditional(ufl.lt(s_q, s0), quadratic, logarithmic)
            return ufl.conditional(ufl.lt(s_q, 1.0), mu_b * inner, 0.0)

        r_axis = 1e-9 * geometry.rx
        hoop = ufl.conditional(ufl.gt(r, r_axis), 1 + u[0] / ufl.max_value(r, r_axis), 1 + u[0].dx(0))
        self.barrier_orientation = ufl.min_value(self.plane_jacobian, hoop)  # the smaller q (Relaxation.barrier_orientation)
        barrier_ufl = (barrier_density(self.plane_jacobian) + barrier_density(hoop)) * (2 * np.pi * geometry.rx) \
            * dx_barrier(SUBSTRATE)  # kPa·µm³ = fJ
        self.barrier_energy = jit.form(barrier_ufl)
        self.barrier_gradient = jit.form(ufl.derivative(barrier_ufl, u, v))
        self.barrier_hessian = jit.form(ufl.derivative(ufl.derivative(barrier_ufl, u, v), u, du))

        # Reference interface areas |Γ⁰_ij| (µm²) for the full energies.
        self.reference_areas = {
            "as": self._assemble(jit.form(two_pi_r * ds(GAMMA_AS))),
            "al": self._assemble(jit.form(two_pi_r * ds(GAMMA_AL))),
            "ls": self._assemble(jit.form(two_pi_r("+") * dS(GAMMA_LS))),
        }
        self.substrate_volume = self._assemble(jit.form(two_pi_r * dx(SUBSTRATE)))
        # ∫ G/G₀ dx over the substrate (µm³): what the far-field densities (∝ G) multiply.
        self.modulus_volume = self.substrate_volume if self.modulus_factor is None else self._assemble(
            jit.form(self.modulus_factor * two_pi_r * dx(SUBSTRATE)))

    # -- helpers ---------------------------------------------------------------------------
    def constant(self, value: float) -> fem.Constant:
        """A case parameter as a :class:`dolfinx.fem.Constant` of the forms (see ``__init__``)."""
        return fem.Constant(self.mesh, float(value))

    def _assemble(self, form) -> float:
        return self.mesh.comm.allreduce(fem.assemble_scalar(form), op=MPI.SUM)

    def _boundary_conditions(self):
        fdim = self.mesh.topology.dim - 1
        tags = self.facet_tags
        V = self.V
        Vr, _ = V.sub(0).collapse()
        bcs = []
        wafer_dofs = fem.locate_dofs_topological(V, fdim, tags.find(WAFER))
        bcs.append(fem.dirichletbc(np.zeros(2, dtype=float), wafer_dofs, V))
        for marker in (AXIS, WALL):  # no radial motion on the symmetry axis and the outer wall
            dofs = fem.locate_dofs_topological((V.sub(0), Vr), fdim, tags.find(marker))
            zero = fem.Function(Vr)
            bcs.append(fem.dirichletbc(zero, dofs, V.sub(0)))
        return bcs

    # -- energies --------------------------------------------------------------------------
    def uniform_compression(self) -> float:
        """Stretch λ_z of the laterally confined substrate under its own energy alone.

        The literal energy G/2 (tr C − 3) is not stress free: with u_r = 0 and u_z = (λ − 1) z,
        W(λ) = G/2 (λ² − 1) + K/2 (λ − 1)² is minimal at λ = K/(K + G). The stress-free
        energy gives λ = 1.
        """
        G, K = self.params.G, self.params.K
        return K / (K + G) if self.params.energy == "paper" else 1.0

    def set_initial_guess(self):
        """u = far-field solution: the substrate compressed by λ_z (:meth:`uniform_compression`),
        the liquid translated with the substrate surface (its volume unchanged)."""
        lam, H = self.uniform_compression(), self.geometry.H
        self.u.interpolate(lambda x: np.vstack([np.zeros_like(x[0]), (lam - 1) * np.minimum(x[1], H)]))

    def initial_pressure(self) -> float:
        """Laplace pressure 2γ_al/R (kPa) of the rigid spherical cap of volume V on the base
        radius r_x: the first estimate of the volume constraint's multiplier (a warm start's
        ``pressure_guess`` instead, when set: softdrop.solver.warmstart)."""
        from softdrop.core.geometry import cap_curvature_radius

        if self.pressure_guess is not None:
            return self.pressure_guess

        return 2 * self.params.tensions.gamma_al / cap_curvature_radius(self.geometry.volume, self.geometry.rx)

    def liquid_volume(self) -> float:
        """Deformed liquid volume V (µm³)."""
        return self.reference_volume + self._assemble(self.volume_change)

    def volume_violation(self) -> float:
        """V − V⁰ (µm³), the volume constraint's residual, assembled without cancellation."""
        return self._assemble(self.volume_change)

    def liquid_strain(self) -> float:
        """V/V⁰ − 1 (the constraint's violation, relative), assembled without cancellation."""
        return self._assemble(self.volume_change) / self.reference_volume

    def mesh_energy(self) -> tuple[float, np.ndarray, np.ndarray]:
        """The mesh-quality functional of Γ_al (fJ) and its derivatives in (S₁, S₂):

            E_mesh = k ā Q,   Q = ∫_Γ⁰ (s − 1 − ln s) dA⁰ = A⁰ ln ā − S₂,   s = a/ā,

        with a = 1 + σ the local and ā = A/A⁰ = 1 + S₁/A⁰ the mean area stretch of Γ_al.
        Returns (E, ∂E/∂S_i, ∂²E/∂S_i∂S_j); the chain rule through S_i(u) gives the gradient
        Σ ∂_i E ∇S_i and the Hessian Σ ∂_i E ∇²S_i + Σ ∂_ij E ∇S_i ∇S_jᵀ (a rank-two dense part)."""
        A0, k = self.reference_areas["al"], self.mesh_modulus
        S1, S2 = (self._assemble(f) for f in self.mesh_integrals)
        mean = 1 + S1 / A0
        Q = A0 * math.log1p(S1 / A0) - S2
        gradient = np.array([k * (Q / A0 + 1), -k * mean])
        hessian = np.array([[k / (A0 * mean), -k / A0], [-k / A0, 0.0]])
        return k * mean * Q, gradient, hessian

    def energy_parts(self) -> dict[str, float]:
        """Energy components of the current state (fJ, full 2π): elastic and volumetric
        (substrate), the three interface energies γ_ij |Γ_ij| (including the reference areas)
        and the liquid's mesh-quality terms."""
        parts = {k: self._assemble(f) for k, f in self.energy_forms.items()}
        parts["mesh"] = self.mesh_energy()[0]
        parts["barrier"] = self.barrier_value()
        for key, density in self.far_field_density.items():
            parts[key] += density * self.modulus_volume
        for key, area in self.reference_areas.items():
            parts[key] += getattr(self.params.tensions, f"gamma_{key}") * area
        return parts

    def relative_energy(self) -> float:
        """F(u) − F(u₀) (fJ), with u₀ the far-field state (undeformed interfaces, uniformly
        compressed substrate), assembled without the constants Σ γ_ij |Γ⁰_ij| + W(F₀)|Ω⁰_s|."""
        return sum(self._assemble(f) for f in self.energy_forms.values()) + self.numerical_energy()

    def reference_energy(self) -> float:
        """F(u₀) = Σ γ_ij |Γ⁰_ij| + W(F₀)|Ω⁰_s| (fJ)."""
        surfaces = sum(getattr(self.params.tensions, f"gamma_{k}") * a for k, a in self.reference_areas.items())
        return surfaces + sum(self.far_field_density.values()) * self.modulus_volume

    def incremental_value(self) -> float:
        """Φ_τ(u) − F(u₀) (fJ)."""
        return self._assemble(self.incremental) + self.numerical_energy()

    @property
    def barrier_active(self) -> bool:
        """Whether the orientation barrier is on (its modulus non-zero; Settings.orientation_barrier)."""
        return float(self.barrier_modulus.value) != 0.0

    def barrier_value(self) -> float:
        """E_barrier (fJ; 0 when off)."""
        return self._assemble(self.barrier_energy) if self.barrier_active else 0.0

    def numerical_energy(self) -> float:
        """E_mesh + E_barrier (fJ): the numerical terms of the energy (module docstring)."""
        return self.mesh_energy()[0] + self.barrier_value()
