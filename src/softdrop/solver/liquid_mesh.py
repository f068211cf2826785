"""The liquid's interior mesh: a reparametrisation that costs no energy.

The liquid carries no shear energy and its volume ∫ det F dx is a null Lagrangian
(:mod:`softdrop.solver.model`): the free energy and the volume constraint depend only on the
displacement of the liquid's boundary Γ_al ∪ Γ_ls. Its interior nodes are a parametrisation,
moved during the flow by the harmonic extension of the boundary's motion in the dissipation
metric (increment by increment). Where the droplet deforms by its own size — a droplet that sinks
into a soft substrate and closes its liquid wedge at the contact line towards 180° — those
increments fold the liquid cells next to the contact point. A folded liquid cell is no physical
defect (nothing is evaluated there but det F, whose integral stays the enclosed volume), so the
relaxation only refuses folded *substrate* cells (:meth:`softdrop.solver.relax.Relaxation.run`),
and a folded liquid mesh is replaced at the end by :meth:`LiquidMesh.untangle`:

    u_f = argmin ½ ∫_{Ω⁰_ℓ} |∇u|² dx   over the interior DOFs f, the boundary DOFs fixed,

the planar harmonic map of the reference liquid domain onto the deformed one (Laplacian in the
reference (r, z) coordinates, natural condition for u_z on the axis, u_r = 0 there). For a convex
deformed meridian section — a sessile or sunk droplet whose contact-line wedge is below 180° —
the continuous map is a diffeomorphism (Radó–Kneser–Choquet); the energy and the volume do not
change (tests/test_liquid_mesh.py).
"""

from __future__ import annotations

import dolfinx_solver  # noqa: F401  (must precede dolfinx and petsc4py)
import numpy as np
import ufl
from dolfinx import fem
from dolfinx.fem import petsc as fem_petsc
from petsc4py import PETSc

from softdrop.solver import jit
from softdrop.solver.linalg import direct_solver
from softdrop.solver.mesh import AXIS, GAMMA_AL, GAMMA_LS, LIQUID


class LiquidMesh:
    """The harmonic reparametrisation of the liquid interior of a :class:`DropletModel`."""

    def __init__(self, model):
        self.model = model
        V, mesh = model.V, model.mesh
        tdim, fdim = mesh.topology.dim, mesh.topology.dim - 1
        dx = ufl.Measure("dx", domain=mesh, subdomain_data=model.cell_tags)
        w, v = ufl.TrialFunction(V), ufl.TestFunction(V)
        # P2 gradients are P1: the degree-2 rule integrates the Laplacian exactly.
        self.laplacian = jit.form(ufl.inner(ufl.grad(w), ufl.grad(v)) * dx(LIQUID, metadata={"quadrature_degree": 2}))

        tags = model.facet_tags
        liquid_blocks = fem.locate_dofs_topological(V, tdim, model.cell_tags.find(LIQUID))
        boundary = np.concatenate([tags.find(GAMMA_AL), tags.find(GAMMA_LS)])
        boundary_blocks = fem.locate_dofs_topological(V, fdim, boundary)
        axis_blocks = fem.locate_dofs_topological(V, fdim, tags.find(AXIS))
        interior = np.setdiff1d(liquid_blocks, boundary_blocks)
        owned = V.dofmap.index_map.size_local
        interior = interior[interior < owned]
        bs = V.dofmap.index_map_bs
        free = [bs * interior + 1]  # u_z everywhere inside; u_r = 0 stays on the axis
        free.append(bs * np.setdiff1d(interior, axis_blocks))
        offset = V.dofmap.index_map.local_range[0] * bs
        self.free = PETSc.IS().createGeneral(np.sort(np.concatenate(free)).astype(PETSc.IntType) + offset,
                                             comm=mesh.comm)
        self.n_free = mesh.comm.allreduce(self.free.getLocalSize())

    def untangle(self) -> None:
        """Replace the interior liquid DOFs of ``model.u`` by the harmonic extension of its
        boundary values (one linear solve; the energy and the volume are unchanged)."""
        if self.n_free == 0:
            return
        A = fem_petsc.assemble_matrix(self.laplacian)
        A.assemble()
        x = self.model.u.x.petsc_vec
        residual = A.createVecLeft()
        A.mult(x, residual)  # (A u)_f = A_ff u_f + A_fc u_c
        A_ff = A.createSubMatrix(self.free, self.free)
        r_f = residual.getSubVector(self.free)
        ksp = direct_solver(self.model.mesh.comm, A_ff)  # one LDLᵀ factorisation (MUMPS)
        delta = r_f.duplicate()
        ksp.solve(r_f, delta)
        residual.restoreSubVector(self.free, r_f)
        x_f = x.getSubVector(self.free)
        x_f.axpy(-1.0, delta)  # u_f − A_ff⁻¹ (A u)_f  =  −A_ff⁻¹ A_fc u_c
        x.restoreSubVector(self.free, x_f)
        self.model.u.x.scatter_forward()
        for obj in (ksp, A_ff, A, residual, delta):
            obj.destroy()
