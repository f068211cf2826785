"""dE/dr_x of a stationary state: the configurational (Eshelby) force on the pinned contact line.

The stationary energy E*(r_x) = min_u E(u; Ω⁰(r_x)) depends on r_x through the reference domain
only. Move the reference domain by X ↦ X + εV(X), with V a smooth field that moves the contact
point radially at unit speed (V = e_r there), is purely radial (V_z = 0: the substrate surface
stays at z = H) and vanishes before it reaches the axis, the wafer and the outer wall. Among the
states on the moved domain take the one with the *same deformed configuration*, χ̃(X + εV) =
χ(X), i.e. displacement ũ = (u − εV) carried along with the nodes. It satisfies the boundary
conditions and the volume constraint, so by stationarity (the envelope theorem)

    dE*/dr_x = d/dε E(ũ_ε; Ω⁰_ε) at ε = 0,

with no term from the state's own change. The deformed interfaces and the deformed liquid are
unchanged (in the discrete setting too: the deformed mesh is the same), so every surface term
and the volume drop out; what remains is the substrate's stored energy,

    dE*/dr_x = ∫_{Ω⁰_s} (W I − Fᵀ ∂W/∂F) : ∇V dX   (2πr dr dz, 3×3 axisymmetric gradients),

the domain form of the Eshelby (J-) integral around the contact line. It is assembled here by
UFL's coordinate derivative of the model's substrate forms (``ufl.derivative`` with respect to
``SpatialCoordinate``, the nodes carrying u along) minus their derivative along u in the
direction V. The liquid's mesh-quality functional depends on the reference areas and is left
out: it is not part of the physical energy the fit minimises; the minima of the energy with and
without it differ by ~3e-5 r_x* (docs/numerics.md "Optimum search", where the checks of this
derivative are: the coordinate derivative against a moved-mesh difference quotient, its root
against the quartic's r_x*).

Units: fJ/µm (µm, kPa).
"""

from __future__ import annotations

import math

import dolfinx_solver  # noqa: F401  (must precede dolfinx)
import numpy as np
import ufl
from dolfinx import fem
from mpi4py import MPI

from softdrop.solver import jit

#: the substrate terms of the model whose reference-domain derivative is the force
SUBSTRATE_FORMS = ("elastic", "volumetric")
#: V = 1 within SUPPORT_INNER·ρ₂ of the contact point, smoothly (C¹) down to 0 at ρ₂, with
#: ρ₂ = SUPPORT_OUTER·min(r_x, H, L − r_x): a domain integral away from the singular tip
SUPPORT_INNER = 0.25
SUPPORT_OUTER = 0.5


def velocity_profile(rho, rho1: float, rho2: float):
    """1 for ρ ≤ ρ₁, (1 + cos(π (ρ − ρ₁)/(ρ₂ − ρ₁)))/2 between, 0 beyond ρ₂."""
    t = np.clip((np.asarray(rho) - rho1) / (rho2 - rho1), 0.0, 1.0)
    return 0.5 * (1 + np.cos(np.pi * t))


def unsupported(softening, surface) -> str | None:
    """Why the force above is not dE/dr_x of a case with the paper's hypotheses
    (:mod:`softdrop.core.hypotheses`), or None: a strain-dependent W_ij(J_s) per reference area
    does not drop out when the reference domain moves under a fixed deformed state (only γ J_s
    does), and a local softening is attached to the contact point X_c = (r_x, H), which the
    domain velocity moves only where V = e_r."""
    if surface is not None and not surface.constant_tension:
        return "the surface energies W_ij(J_s) (upsilon != gamma or Lambda != 0) enter dE/dr_x through the reference areas"
    if softening is not None and not softening.uniform:
        return "the softening profile G(X) moves with the contact point"
    return None


class ContactLineForce:
    """Assembles dE/dr_x of a :class:`softdrop.solver.model.DropletModel`'s current state."""

    def __init__(self, model, support: float | None = None):
        self.model = model
        mesh = model.mesh
        g = model.geometry
        r_tip, z_tip = g.contact_point
        rho2 = support if support is not None else SUPPORT_OUTER * min(g.rx, g.H, g.L - g.rx)
        rho1 = SUPPORT_INNER * rho2
        self.support = rho2
        coords = fem.functionspace(mesh, mesh.ufl_domain().ufl_coordinate_element())
        self.velocity = fem.Function(coords, name="domain_velocity")

        def field(x):
            rho = np.hypot(x[0] - r_tip, x[1] - z_tip)
            return np.vstack([velocity_profile(rho, rho1, rho2), np.zeros_like(x[0])])

        self.velocity.interpolate(field)
        # the same V in the displacement space (the coordinate space is contained in it, so the
        # interpolation is exact and the deformed mesh stays exactly the same)
        self.velocity_u = fem.Function(model.V)
        self.velocity_u.interpolate(self.velocity)
        X = ufl.SpatialCoordinate(mesh)
        energy = sum(model.energy_forms_ufl[k] for k in SUBSTRATE_FORMS)
        self.form = jit.form(ufl.derivative(energy, X, self.velocity)
                             - ufl.derivative(energy, model.u, self.velocity_u))

    def __call__(self) -> float:
        """dE/dr_x (fJ/µm) of the model's current state (meaningful at a stationary state)."""
        value = self.model.mesh.comm.allreduce(fem.assemble_scalar(self.form), op=MPI.SUM)
        return float(value) if math.isfinite(value) else math.nan


def contact_line_force(model, support: float | None = None) -> float:
    """dE/dr_x (fJ/µm) of the model's current (stationary) state: :class:`ContactLineForce`;
    NaN for a model with the paper's hypotheses (:func:`unsupported`)."""
    if unsupported(model.params.softening, model.params.surface) is not None:
        return math.nan
    return ContactLineForce(model, support)()
