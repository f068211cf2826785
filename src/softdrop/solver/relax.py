"""Relaxation to the stationary state: Kelvin–Voigt incremental minimisation with Newton,
on the manifold of exact liquid volume.

Each pseudo-time step works on the incremental functional Φ_τ(u) = F(u) + s(u − u_n)/(2τ)
(see :class:`softdrop.solver.model.DropletModel`) subject to V(u) = V⁰, through the Lagrangian
L(u, p) = Φ_τ(u) − p (V(u) − V⁰) whose multiplier p is the liquid's pressure. Two schemes
(:data:`SCHEMES`): ``minimising`` minimises Φ_τ at every step with the damped Newton method
below; ``linearised`` (default) takes its first Newton iteration only, with the same line
search, and adapts τ like a trust region. The damped Newton method:

* Newton direction from the bordered (KKT) system

      [ ∇²L  −g ] [δu]   [ −∇L ]
      [ −gᵀ   0 ] [δp] = [ V − V⁰ ],     g = ∂V/∂u,

  solved with one factorisation of the sparse part of ∇²L (MUMPS or SuperLU_DIST through a
  PETSc KSP of type ``preonly``) and a few triangular solves (:meth:`Relaxation.solve_bordered`);
* backtracking line search (Armijo) on Φ_τ restricted to the manifold: every trial point
  u + αδu is moved back to V = V⁰ along y = (∇²L)⁻¹g, the response to a pressure change, by
  a scalar secant iteration (:meth:`Relaxation.restore_volume`). So *every accepted state has
  the exact volume* (|V/V⁰ − 1| ≤ VOLUME_TOLERANCE), *and the free energy decreases
  monotonically along the accepted states* — the energy on the constraint manifold; a step
  that would raise it beyond round-off is rejected;
* an *energy-aware* Newton stopping rule: stop when half the squared Newton decrement,
  λ²/2 = −∇Lᵀδu/2 (the predicted remaining decrease of Φ_τ on the manifold), is below
  ``energy_tol``·E₀ with E₀ = γ_al r_x² the droplet's own energy scale. Residual norms are no
  use: the total energy is dominated by γ_as π L², and the energy line search reaches the
  round-off of the objective while ‖∇L‖ is still far from it.

Step control: the trial step of ``minimising`` extrapolates the last two accepted states linearly
in pseudo-time; τ grows by a factor that depends on how easily Newton converged (``minimising``)
or on the ratio of the actual to the predicted energy decrease (``linearised``), and shrinks by 4
on failure (Newton not converged, line search stalled, a MUMPS failure — which makes the
preconditioner be rebuilt — or a folded substrate element; the liquid's interior is a
parametrisation, and liquid cells folded during the flow are untangled at the end by
:mod:`softdrop.solver.liquid_mesh`). A rejected step sets a ceiling of half its τ on the next
growth, which doubles with every later success; in ``linearised`` so does an accepted step that
needed backtracking or whose ratio is ≤ 0.1 (τ × 0.25 as well): without that memory the creep of
a soft substrate cycles τ through the same failing value every few steps (:func:`next_time_step`).
The state is *stationary* when two consecutive accepted steps with τ ≥ ``tau_stationary`` (the
dissipation then no longer constrains the state: a step relaxes every mode slower than 1e-3
capillary times) each change the energy by at most ``energy_tol``·E₀. A displacement criterion is
no use: the interior liquid nodes carry no energy.
A step or wall-time cap ends the run with an honest "not converged" status. The measurements
behind these choices are in docs/numerics.md.
"""

from __future__ import annotations

import math
import sys
import time
from dataclasses import dataclass, field

import dolfinx_solver  # noqa: F401  (must precede dolfinx and petsc4py)
import numpy as np
import ufl
from dolfinx import fem
from dolfinx.fem import petsc as fem_petsc
from petsc4py import PETSc

from softdrop.core import registry
from softdrop.solver import jit
from softdrop.solver.linalg import LINEAR_SOLVERS, direct_solver
from softdrop.solver.liquid_mesh import LiquidMesh
from softdrop.solver.mesh import LIQUID, SUBSTRATE
from softdrop.solver.model import (
    CELL_QUADRATURE_DEGREE,
    ORIENTATION_BARRIER_MODULUS,
    ORIENTATION_BARRIER_POINTS,
    ORIENTATION_BARRIER_RELAXED,
    ORIENTATION_BARRIER_THRESHOLD,
    DropletModel,
)

#: Relative tolerance |V/V⁰ − 1| to which every accepted state satisfies the volume constraint:
#: a few tens of ulps, far below any physical effect and above the assembly's round-off. The
#: energy on the manifold is then known to p·VOLUME_TOLERANCE·V⁰, part of the line search's slack.
VOLUME_TOLERANCE = 1e-14

#: ``minimising``: every step minimises Φ_τ by Newton to the energy tolerance (the paper's
#: incremental minimisation). ``linearised``: every step is the first Newton iteration of that
#: problem, from u_n (a linearly implicit Kelvin–Voigt step, i.e. a Levenberg–Marquardt step
#: with the dissipation metric), followed by the same Armijo line search on Φ_τ; τ adapts to the
#: ratio of the actual to the predicted energy decrease. Both lower the energy at every accepted
#: step and share the stopping rule; they reach the same stationary state (tested).
SCHEMES = registry.SCHEMES

#: Stiff start. K/2 (J − 1)² resists a pressure by at most K, and the droplet's initial Laplace
#: pressure p₀ (the rigid cap on r_x) exceeds the default K = 1000 G for R/ℓ ≲ 3e-3: on such a
#: liquid-like substrate the first steps crush the cells at the contact line (det F → 0) before the
#: substrate can flow away from under the droplet by shear, although the sunk stationary state
#: has p < K (pR/γ_al ≈ 0.7). If p₀ > STIFF_START_PRESSURE·K, the flow therefore starts with the
#: volumetric stiffening ΔK/2 (J − λ)² of :class:`DropletModel` (ΔK = STIFF_START_FACTOR·p₀ − K,
#: zero with its stress in the far-field state), and drops it at the first accepted state with
#: p < K or, failing that, once that flow is stationary; the relaxation then
#: continues on the physical energy, to which alone the stopping rule applies. Dropping a
#: non-negative term never raises the energy. A run that ends before the stiff start does reports
#: the physical energy of its state, and says so in its status. Measured in docs/numerics.md, "The
#: liquid's interior mesh and the stiff start".
STIFF_START_PRESSURE = 0.5
STIFF_START_FACTOR = 10.0


@dataclass
class Settings:
    """Numerical settings of the relaxation (pseudo-time in capillary times μ₀ r_x/γ_al)."""

    tau_initial: float = 1e-2
    tau_min: float = 1e-9
    tau_max: float = 1e4
    tau_stationary: float = 1e3
    max_steps: int = 200
    max_wall: float = math.inf
    newton_max_iterations: int = 15
    energy_tol: float = 1e-10
    armijo: float = 1e-4
    max_backtracks: int = 12
    linear_solver: str = "mumps"
    scheme: str = "linearised"
    quiet: bool = False
    #: the stiff start (STIFF_START_PRESSURE) for a flow from the far-field state, whose
    #: initial pressure is the cap's; off for a warm start (softdrop.solver.case.run_case).
    stiff_start: bool = True
    #: the orientation barrier of softdrop.solver.model: on by default (``softdrop relax
    #: --no-orientation-barrier`` turns it off); with it the soft thin-layer corner converges and no
    #: substrate cell folds between its quadrature points (docs/numerics.md, "The orientation
    #: barrier" and "The orientation barrier by default")
    orientation_barrier: bool = True

    def __post_init__(self):
        if self.scheme not in SCHEMES:
            raise ValueError(f"scheme must be one of {SCHEMES}, got {self.scheme!r}")


@dataclass
class StepRecord:
    step: int
    tau: float
    energy: float  # full free energy (fJ)
    energy_change: float
    newton: int
    accepted: bool
    reason: str


@dataclass
class RelaxationResult:
    converged: bool
    status: str
    n_steps: int
    n_rejected: int
    n_newton: int
    wall_time: float
    history: list[StepRecord] = field(default_factory=list)
    time_assembly: float = 0.0
    time_linear_solve: float = 0.0
    time_line_search: float = 0.0
    pressure: float = math.nan  # the volume constraint's multiplier at the end (kPa)
    liquid_min_jacobian: float = math.nan  # smallest det F in the liquid at the end
    min_orientation: float = math.nan  # Relaxation.min_orientation(SUBSTRATE, between=True) at the end
    liquid_untangled: bool = False  # the liquid interior folded and was replaced (liquid_mesh)
    stiff_start_steps: int = 0  # accepted steps with the stiff start's ΔK > 0 (STIFF_START_PRESSURE)
    barrier_deferred_steps: int = 0  # accepted steps without the barrier after a folded start (barrier_deferred_at_start)

    @property
    def accepted(self) -> list[StepRecord]:
        return [h for h in self.history if h.accepted]


class NewtonFailure(Exception):
    pass


class Relaxation:
    """Drives a :class:`DropletModel` from its current state to a stationary state on the
    constraint manifold V(u) = V⁰; ``pressure`` is the constraint's Lagrange multiplier (kPa)."""

    def __init__(self, model: DropletModel, settings: Settings | None = None):
        self.model = model
        self.settings = settings or Settings()
        if self.settings.linear_solver not in LINEAR_SOLVERS:
            raise ValueError(f"linear_solver must be one of {sorted(LINEAR_SOLVERS)}")
        tens = model.params.tensions
        self.energy_scale = tens.gamma_al * model.geometry.rx**2
        # the orientation barrier's modulus (softdrop.solver.model; 0: off, nothing assembled)
        model.barrier_modulus.value = ORIENTATION_BARRIER_MODULUS * model.params.G if self.settings.orientation_barrier else 0.0
        self.pressure = model.initial_pressure()
        self.A = fem_petsc.create_matrix(model.jacobian)
        self.M = fem_petsc.assemble_matrix(model.metric, bcs=model.bcs, diag=0.0)
        self.M.assemble()
        self.H_volume = fem_petsc.create_matrix(model.volume_hessian)
        self.g_volume = fem_petsc.create_vector(model.V)  # g = ∂V/∂u
        # The mesh functional's integrals S_i: Hessians, gradients ∇S_i = the columns of U, and
        # A⁻¹U; the Hessian's dense part is U C Uᵀ with C = ∂²E_mesh/∂S_i∂S_j.
        self.H_mesh = [fem_petsc.create_matrix(f) for f in model.mesh_hessians]
        if model.barrier_active:  # the orientation barrier's Hessian and gradient, only when on
            self.H_barrier = fem_petsc.create_matrix(model.barrier_hessian)
            self.g_barrier = fem_petsc.create_vector(model.V)
        self.U = [fem_petsc.create_vector(model.V) for _ in model.mesh_gradients]
        self.Z = [fem_petsc.create_vector(model.V) for _ in model.mesh_gradients]
        self.dense = np.zeros((len(self.U), len(self.U)))  # C
        self.y = fem_petsc.create_vector(model.V)  # Â⁻¹ g: the response to a unit pressure
        self.b = fem_petsc.create_vector(model.V)
        self.du = fem_petsc.create_vector(model.V)
        self.work = fem_petsc.create_vector(model.V)
        self.ksp = self.create_linear_solver(self.A)
        quadrature = _quadrature_points(model.mesh, CELL_QUADRATURE_DEGREE)
        self._jacobian_expression = jit.expression(model.J, quadrature)
        # Orientation (model.plane_jacobian, model.hoop_stretch): a step is admissible when both are
        # positive at the quadrature points, where the energy sees the deformation. The diagnostic
        # ``min_orientation`` of the result also tests each cell's centroid and edge midpoints
        # (ORIENTATION_POINTS; the hoop stretch, with its 1/r, not on the axis), between which the
        # three-point rule does not see a P2 cell fold (docs/numerics.md, "Folds between the
        # quadrature points").
        orientation = ufl.min_value(model.plane_jacobian, model.hoop_stretch)
        self._orientation_expressions = {
            False: (jit.expression(orientation, quadrature),),
            True: (jit.expression(orientation, np.vstack([quadrature, ORIENTATION_POINTS[-1:]])),
                   jit.expression(model.plane_jacobian, ORIENTATION_POINTS[:-1])),
        }
        # the smaller of the barrier's two factors at its points (barrier_orientation), only when it is on
        self._barrier_orientation = jit.expression(model.barrier_orientation, ORIENTATION_BARRIER_POINTS) \
            if model.barrier_active else None
        owned = _num_owned_cells(model.mesh)
        self._phase_cells = {phase: cells[cells < owned].astype(np.int32)
                             for phase in (SUBSTRATE, LIQUID) for cells in [model.cell_tags.find(phase)]}
        self._barrier_engaged = False  # at the state of the last assemble_gradient (barrier_engaged)
        self.result = RelaxationResult(False, "not started", 0, 0, 0, 0.0)

    # -- linear algebra ---------------------------------------------------------------------
    def create_linear_solver(self, A) -> PETSc.KSP:
        """A KSP on ``A`` with the options of ``LINEAR_SOLVERS[settings.linear_solver]``."""
        return direct_solver(self.model.mesh.comm, A, self.settings.linear_solver)

    def _reset_linear_solver(self):
        """Rebuild the KSP: a failed MUMPS factorisation otherwise sticks to the PC."""
        self.ksp.destroy()
        self.ksp = self.create_linear_solver(self.A)

    def _assemble_vector(self, vec, form):
        with vec.localForm() as loc:
            loc.set(0.0)
        fem_petsc.assemble_vector(vec, form)
        vec.ghostUpdate(addv=PETSc.InsertMode.ADD, mode=PETSc.ScatterMode.REVERSE)
        fem_petsc.set_bc(vec, self.model.bcs)  # homogeneous: the increment vanishes there
        return vec

    def assemble_gradient(self) -> PETSc.Vec:
        """∇_u of the Lagrangian Φ_τ(u) + E_mesh(u) + E_barrier(u) − p (V(u) − V⁰) at the current u and
        multiplier p. Also assembles g = ∂V/∂u into ``g_volume`` and the mesh functional's
        ∇S_i into ``U``. Returns the vector (owned by self)."""
        model = self.model
        b = self._assemble_vector(self.b, model.residual)
        _, dE, self.dense = model.mesh_energy()
        for coefficient, vec, form in zip(dE, self.U, model.mesh_gradients):
            b.axpy(coefficient, self._assemble_vector(vec, form))
        b.axpy(-self.pressure, self._assemble_vector(self.g_volume, model.volume_gradient))
        self._barrier_engaged = self.barrier_engaged()
        if self._barrier_engaged:
            b.axpy(1.0, self._assemble_vector(self.g_barrier, model.barrier_gradient))
        return b

    def assemble_hessian(self, shift: float = 0.0) -> PETSc.Mat:
        """The sparse part of ∇²_u of the Lagrangian, ∇²Φ_τ + Σ ∂_iE_mesh ∇²S_i + ∇²E_barrier − p ∂²V, plus
        ``shift``·M (the dissipation metric), into the returned matrix (owned by self). The
        dense part U C Uᵀ (``U``, ``dense``, from :meth:`assemble_gradient`) is applied in
        :meth:`solve_bordered`; the barrier's Hessian only where :meth:`assemble_gradient` found it
        engaged at this state."""
        structure = PETSc.Mat.Structure.SUBSET_NONZERO_PATTERN
        model = self.model
        _, dE, _ = model.mesh_energy()
        self.A.zeroEntries()
        fem_petsc.assemble_matrix(self.A, model.jacobian, bcs=model.bcs, diag=1.0)
        self.A.assemble()
        terms = [(self.H_volume, model.volume_hessian, -self.pressure)]
        terms += list(zip(self.H_mesh, model.mesh_hessians, dE))
        if self._barrier_engaged:
            terms.append((self.H_barrier, model.barrier_hessian, 1.0))
        for matrix, form, coefficient in terms:
            matrix.zeroEntries()
            fem_petsc.assemble_matrix(matrix, form, bcs=model.bcs, diag=0.0)
            matrix.assemble()
            self.A.axpy(coefficient, matrix, structure=structure)
        if shift > 0:
            self.A.axpy(shift, self.M, structure=structure)
        return self.A

    def solve_bordered(self, rhs, out) -> float:
        """Solve the Newton (KKT) system of the volume-constrained problem,

            [ Â   −g ] [δu]   [ rhs ]
            [ −gᵀ  0 ] [δp] = [ −c  ],   c = V(u) − V⁰,   Â = A + U C Uᵀ,

        with the one factorisation of the sparse part A: Â⁻¹ by the Woodbury formula
        Â⁻¹b = A⁻¹b − Z (I + C UᵀZ)⁻¹ C Uᵀ A⁻¹b with Z = A⁻¹U, then w = Â⁻¹ rhs, y = Â⁻¹ g,
        δp = −(c + gᵀw)/(gᵀy), δu = w + δp y (four triangular solves). Writes δu into ``out``
        and y into ``self.y`` (the direction used to restore the volume); returns δp (kPa)."""
        g, y, U, Z, C = self.g_volume, self.y, self.U, self.Z, self.dense
        c = self.model.volume_violation()
        for u_i, z_i in zip(U, Z):
            self.ksp.solve(u_i, z_i)
        capacitance = np.eye(len(U)) + C @ np.array([[u_i.dot(z_j) for z_j in Z] for u_i in U])
        if not np.all(np.isfinite(capacitance)) or abs(np.linalg.det(capacitance)) < 1e-14:
            raise NewtonFailure("singular Newton matrix (dense part of the mesh functional)")

        def apply_inverse(b, x):
            self.ksp.solve(b, x)
            weights = np.linalg.solve(capacitance, C @ np.array([u_i.dot(x) for u_i in U]))
            for weight, z_i in zip(weights, Z):
                x.axpy(-weight, z_i)

        apply_inverse(rhs, out)
        apply_inverse(g, y)
        gy = g.dot(y)
        if not (math.isfinite(gy) and gy != 0.0):
            raise NewtonFailure("volume constraint: degenerate bordered system (gᵀÂ⁻¹g = 0)")
        dp = -(c + g.dot(out)) / gy
        out.axpy(dp, y)
        return dp

    def restore_volume(self, tol: float = VOLUME_TOLERANCE, max_iterations: int = 12):
        """Move u along y = A⁻¹g (the response to a pressure change) until |V/V⁰ − 1| ≤ ``tol``,
        by the secant method on the scalar polynomial V(u + s y). Returns s, the pressure
        increment the move corresponds to in the linear model (A y = g)."""
        model = self.model
        x = model.u.x.petsc_vec
        s_prev, c_prev = 0.0, model.volume_violation()
        if abs(c_prev) <= tol * model.reference_volume:
            return 0.0
        slope = self.g_volume.dot(self.y)  # dV/ds at the linearisation point
        s = -c_prev / slope
        for _ in range(max_iterations):
            x.axpy(s - s_prev, self.y)
            model.u.x.scatter_forward()
            c = model.volume_violation()
            if abs(c) <= tol * model.reference_volume:
                return s
            if c == c_prev:
                break
            s_prev, s, c_prev = s, s - c * (s - s_prev) / (c - c_prev), c
        raise NewtonFailure("volume constraint not restored")

    # -- one incremental step -----------------------------------------------------------------
    def _objective(self) -> float:
        return self.model.incremental_value()

    def _newton_direction(self, shift: float = 0.0) -> tuple[float, float]:
        """Solve the bordered Newton system at the current u into ``self.du``; returns
        (slope of Φ_τ along δ on the constraint manifold, δp).

        The Hessian is that of the Lagrangian (sparse forms − p ∂²V), plus σ·M, σ ≥ 0 an extra
        viscosity for indefinite systems. With gᵀδ = −c ≈ 0 the slope is −δᵀAδ: negative when
        A is positive on the constraint's tangent space.
        """
        res = self.result
        t0 = time.perf_counter()
        b = self.assemble_gradient()
        self.assemble_hessian(shift)
        t1 = time.perf_counter()
        b.scale(-1.0)
        try:
            dp = self.solve_bordered(b, self.du)
        except PETSc.Error as err:
            self._reset_linear_solver()
            raise NewtonFailure(f"linear solver failed ({str(err).splitlines()[0]})") from None
        b.scale(-1.0)
        res.time_assembly += t1 - t0
        res.time_linear_solve += time.perf_counter() - t1
        res.n_newton += 1
        # The slope of Φ_τ along the constraint manifold: ∇Φ_τᵀδ = (∇Φ_τ − p g)ᵀδ + p gᵀδ with
        # gᵀδ = −c, the constraint's round-off (|c| ≤ VOLUME_TOLERANCE·V⁰), which is dropped: p·c
        # would otherwise decide the sign of the slope at the stationary state.
        return b.dot(self.du), dp

    def _line_search(self, phi: float, slope: float, dp: float, max_backtracks: int | None = None,
                     keep_on_failure: bool = True) -> tuple[float, float]:
        """Backtracking (Armijo) along ``self.du`` on Φ_τ restricted to the constraint manifold
        (every trial point is moved back to V = V⁰ by :meth:`restore_volume`) from
        Φ_τ(u) = ``phi``; updates u and the multiplier and returns (α, Φ_τ). A slack of the
        energy's round-off (:meth:`_round_off`) keeps the test meaningful when the decrease
        reaches it. On failure raises NewtonFailure, or with ``keep_on_failure=False`` returns
        (0, phi) with u unchanged."""
        s, model = self.settings, self.model
        max_backtracks = s.max_backtracks if max_backtracks is None else max_backtracks
        x = model.u.x.petsc_vec
        start = self.work
        x.copy(start)
        t0 = time.perf_counter()
        alpha, slack = 1.0, self._round_off(phi)
        for _ in range(max_backtracks):
            x.axpy(alpha, self.du)
            model.u.x.scatter_forward()
            try:
                shift = self.restore_volume()
            except NewtonFailure:
                phi_new = math.nan
            else:
                phi_new = self._objective()
            if math.isfinite(phi_new) and phi_new <= phi + s.armijo * alpha * slope + slack:
                self.pressure += alpha * dp + shift
                self.result.time_line_search += time.perf_counter() - t0
                return alpha, phi_new
            start.copy(x)
            model.u.x.scatter_forward()
            alpha *= 0.5
        self.result.time_line_search += time.perf_counter() - t0
        if not keep_on_failure:
            return 0.0, phi
        raise NewtonFailure("line search failed")

    def _newton(self) -> int:
        """Minimise Φ_τ on the constraint manifold from the current u (scheme ``minimising``).
        Returns the iterations."""
        s = self.settings
        phi = self._objective()
        if not math.isfinite(phi):
            raise NewtonFailure("non-finite energy at the initial guess")
        tol = self._energy_tolerance(phi)
        tau = float(self.model.tau.value)
        shift = 0.0
        for it in range(1, s.newton_max_iterations + 1):
            slope, dp = self._newton_direction(shift)  # slope = −λ²
            if not math.isfinite(slope) or slope >= 0:
                # Indefinite Hessian of Φ_τ (surface tension and the shear-free liquid make F
                # non-convex): add σ·M, the dissipation metric, i.e. take this one direction
                # with a larger viscosity. The minimiser of Φ_τ is unchanged.
                shift = max(4 * shift, 1 / tau)
                if shift > 1e6 / tau:
                    raise NewtonFailure("Newton direction is not a descent direction")
                continue
            shift = shift / 4 if shift > 1e-2 / tau else 0.0
            alpha, phi = self._line_search(phi, slope, dp)
            if -slope / 2 <= tol and alpha == 1.0:
                return it
        raise NewtonFailure(f"no convergence in {s.newton_max_iterations} Newton iterations")

    def _linearised_step(self) -> float:
        """One Newton iteration of Φ_τ from u_n with line search (scheme ``linearised``).
        Returns the ratio of the actual energy decrease to the one predicted by the quadratic
        model of the Lagrangian on the tangent space, −∇Fᵀδ − ½δᵀ(A − M/τ)δ = −½∇Fᵀδ + ½δᵀMδ/τ
        (using Aδ = −∇F + p⁺g and gᵀδ = 0)."""
        model = self.model
        energy = model.relative_energy()  # = Φ_τ(u_n)
        slope, dp = self._newton_direction()
        if not math.isfinite(slope) or slope >= 0:
            raise NewtonFailure("Newton direction is not a descent direction")
        self.M.mult(self.du, self.work)
        predicted = 0.5 * (self.du.dot(self.work) / float(model.tau.value) - slope)
        if predicted <= self._energy_tolerance(energy):
            # The quadratic model promises less than the stopping tolerance: nothing is left to
            # gain at this τ and the Armijo test would only compare round-off. Take the full step
            # if it does not raise Φ_τ beyond round-off, else stay; τ may grow either way.
            self._line_search(energy, 0.0, dp, max_backtracks=1, keep_on_failure=False)
            return 1.0
        alpha, _ = self._line_search(energy, slope, dp)
        if alpha < 1.0:
            return -1.0
        return (energy - model.relative_energy()) / predicted

    def _round_off(self, energy: float) -> float:
        """What an energy of size |energy| on the constraint manifold is known to (fJ): a few ulps
        of it and of the droplet's scale, and the energy p·ΔV of the volume tolerance."""
        volume_noise = abs(self.pressure) * VOLUME_TOLERANCE * self.model.reference_volume
        return 1e-14 * (abs(energy) + self.energy_scale) + volume_noise

    def _energy_tolerance(self, energy: float) -> float:
        """``energy_tol``·E₀, but never below the round-off of an energy of size |energy|
        (the literal energy's uniform pre-compression of a stiff substrate alone is ~G²/K·|Ω_s|)."""
        return self.settings.energy_tol * self.energy_scale + 1e-13 * abs(energy)

    def min_jacobian(self, phase: int = SUBSTRATE) -> float:
        """Smallest det F over the cell quadrature points of ``phase`` (SUBSTRATE or LIQUID;
        ≤ 0: a folded element). Only a folded substrate cell is inadmissible: the liquid's
        interior is a parametrisation (:mod:`softdrop.solver.liquid_mesh`)."""
        from mpi4py import MPI

        values = self._jacobian_expression.eval(self.model.mesh, self._phase_cells[phase])
        local = float(values.min()) if values.size else math.inf
        return self.model.mesh.comm.allreduce(local, op=MPI.MIN)

    def min_orientation(self, phase: int = SUBSTRATE, between: bool = False) -> float:
        """Smallest of the in-plane Jacobian and the hoop stretch χ_r/r over ``phase``'s cells at
        their quadrature points (≤ 0: a cell folded in its plane or across the axis, also where
        det F, their product, stays positive; :attr:`DropletModel.plane_jacobian`); ``between``:
        also at the centroids and (the in-plane Jacobian) the edge midpoints."""
        return self._smallest(self._orientation_expressions[between], phase)

    def barrier_orientation(self) -> float:
        """Smallest of the orientation barrier's two factors (in-plane Jacobian, hoop stretch) at its
        points (ORIENTATION_BARRIER_POINTS) over the substrate's cells; only with the barrier on."""
        return self._smallest((self._barrier_orientation,), SUBSTRATE)

    def barrier_engaged(self) -> bool:
        """Whether the orientation barrier acts on the current state: it is on and some barrier point
        has q < ε (ORIENTATION_BARRIER_THRESHOLD). Elsewhere its force and Hessian vanish
        identically, and :meth:`assemble_gradient` and :meth:`assemble_hessian` skip their assembly,
        which costs more than this check (docs/numerics.md, "The orientation barrier by default")."""
        return self.model.barrier_active and self.barrier_orientation() < ORIENTATION_BARRIER_THRESHOLD

    def _smallest(self, expressions, phase: int) -> float:
        """Smallest value of ``expressions`` over ``phase``'s owned cells, on every rank."""
        from mpi4py import MPI

        cells = self._phase_cells[phase]
        local = min(float(e.eval(self.model.mesh, cells).min()) for e in expressions) if cells.size else math.inf
        return self.model.mesh.comm.allreduce(local, op=MPI.MIN)

    def barrier_deferred_at_start(self) -> bool:
        """With the orientation barrier on: whether the start has a barrier point folded, or within
        the barrier's quadratic continuation (q < ORIENTATION_BARRIER_RELAXED·ε). A state carried
        onto another mesh or r_x (softdrop.solver.warmstart) can fold cells near its old ridge, and
        from there the barrier's energy would dominate the flow (measured: a fallback start at
        barrier 4.2e4 fJ, docs/numerics.md, "The orientation barrier"). Such a start flows without
        the barrier until every barrier point is at q ≥ ε, where the barrier and its force vanish,
        so that switching it on changes neither the energy nor the flow's descent (:meth:`run`)."""
        floor = ORIENTATION_BARRIER_RELAXED * ORIENTATION_BARRIER_THRESHOLD
        q_start = self.barrier_orientation()
        if q_start >= floor:
            return False
        self._log(f"start folded at the orientation barrier's points (smallest factor {q_start:.3g}): the barrier "
                  f"is off until every point is at q >= {ORIENTATION_BARRIER_THRESHOLD:g}")
        return True

    def untangle_liquid(self) -> None:
        """Replace a folded liquid interior by the harmonic one (:mod:`softdrop.solver.liquid_mesh`);
        the energy, the volume and the boundary do not change. Records the smallest liquid det F
        before and after in the result."""
        res = self.result
        res.liquid_min_jacobian = self.min_jacobian(LIQUID)
        if res.liquid_min_jacobian <= 0:
            LiquidMesh(self.model).untangle()
            res.liquid_untangled = True
            after = self.min_jacobian(LIQUID)
            self._log(f"liquid interior folded during the flow (min det F {res.liquid_min_jacobian:.3g}): "
                      f"replaced by its harmonic extension (min det F {after:.3g})")
            res.liquid_min_jacobian = after

    # -- the pseudo-time loop ---------------------------------------------------------------
    def run(self) -> RelaxationResult:
        s = self.settings
        model = self.model
        res = self.result
        t_start = time.perf_counter()
        x = model.u.x.petsc_vec
        previous = x.copy()  # u_{n-1} for the extrapolated guess
        have_previous = False
        tau, tau_last = s.tau_initial, None
        tau_ceiling = math.inf
        barrier_modulus = float(model.barrier_modulus.value)
        deferred = model.barrier_active and self.barrier_deferred_at_start()
        if deferred:
            model.barrier_modulus.value = 0.0
        energy = model.relative_energy()
        E_ref = model.reference_energy()
        res.history.append(StepRecord(0, 0.0, energy + E_ref, 0.0, 0, True, "initial"))
        # The step table: elapsed wall time; τ against tau_stationary and |ΔE| against the energy
        # tolerance, the two conditions of the stopping rule (stationary after two steps that meet
        # both: the last column counts them).
        self._log(f"{'step':>5} {'time/s':>8} {'tau':>10} {'tau/tau_s':>9} {'energy/fJ':>17} {'|dE|/fJ':>10} "
                  f"{'tol/fJ':>9} {'newton':>6}  status (stationary after 2 steps with tau/tau_s >= 1, |dE| <= tol)")
        res.status = "max_steps"
        step = quiet_steps = 0
        K = model.params.K
        stiff = s.stiff_start and self.pressure > STIFF_START_PRESSURE * K
        if stiff:
            model.bulk_stiffening.value = STIFF_START_FACTOR * self.pressure - K
            self._log(f"stiff start: initial pressure {self.pressure:.3g} kPa > {STIFF_START_PRESSURE:g} K = "
                      f"{STIFF_START_PRESSURE * K:.3g} kPa; volumetric stiffening ΔK = {float(model.bulk_stiffening.value):.3g} kPa "
                      f"until the pressure falls below K = {K:.3g} kPa")
        while step < s.max_steps:
            if time.perf_counter() - t_start > s.max_wall:
                res.status = "max_wall"
                break
            step += 1
            model.u_old.x.array[:] = model.u.x.array
            current = x.copy()
            model.tau.value = tau
            energy = model.relative_energy()
            pressure = self.pressure
            reason, newton_its, ratio = "accepted", 0, 1.0
            n_before = res.n_newton
            try:
                if have_previous and tau_last is not None and s.scheme == "minimising":
                    # Linear extrapolation in pseudo-time of the last two accepted states, moved
                    # back onto the constraint manifold along the last y.
                    x.axpy(tau / tau_last, current - previous)
                    model.u.x.scatter_forward()
                    try:
                        self.pressure += self.restore_volume()
                    except NewtonFailure:
                        current.copy(x)
                        model.u.x.scatter_forward()
                        self.pressure = pressure
                if s.scheme == "minimising":
                    self._newton()
                else:
                    ratio = self._linearised_step()
                if self.min_orientation(SUBSTRATE) <= 0:
                    raise NewtonFailure("folded substrate element (det F <= 0, in its plane or across the axis)")
                energy_new = model.relative_energy()
                if energy_new > energy + 100 * self._round_off(energy):
                    raise NewtonFailure("energy increased")
            except NewtonFailure as failure:
                reason = str(failure)
            newton_its = res.n_newton - n_before
            if reason != "accepted":
                res.n_rejected += 1
                res.history.append(StepRecord(step, tau, math.nan, math.nan, newton_its, False, reason))
                self._log(f"{step:5d} {time.perf_counter() - t_start:8.1f} {tau:10.3e} {tau / s.tau_stationary:9.2e} "
                          f"{'':>17} {'':>10} {'':>9} {newton_its:6d}  rejected: {reason}")
                current.copy(x)
                model.u.x.scatter_forward()
                self.pressure = pressure
                tau_ceiling = tau / 2  # do not retry this τ soon
                tau /= 4
                if tau < s.tau_min:
                    res.status = f"failed: time step below tau_min (last rejection: {reason})"
                    break
                continue
            dE = energy_new - energy
            energy = energy_new
            res.history.append(StepRecord(step, tau, energy + E_ref, dE, newton_its, True, reason))
            res.n_steps += 1
            tol = self._energy_tolerance(energy)
            quiet_steps = quiet_steps + 1 if tau >= s.tau_stationary and abs(dE) <= tol else 0
            self._log(f"{step:5d} {time.perf_counter() - t_start:8.1f} {tau:10.3e} {tau / s.tau_stationary:9.2e} "
                      f"{energy + E_ref:17.9f} {abs(dE):10.3e} {tol:9.2e} {newton_its:6d}  stationary {quiet_steps}/2")
            previous = current
            have_previous = True
            tau_last = tau
            if deferred:
                res.barrier_deferred_steps += 1
                if self.barrier_orientation() >= ORIENTATION_BARRIER_THRESHOLD:
                    deferred, quiet_steps = False, 0
                    model.barrier_modulus.value = barrier_modulus
                    self._log(f"orientation barrier on after {res.barrier_deferred_steps} steps (every point at q >= "
                              f"{ORIENTATION_BARRIER_THRESHOLD:g}: it adds no energy)")
            if stiff:
                res.stiff_start_steps += 1
                if self.pressure < K or quiet_steps >= 2:
                    stiff, quiet_steps = False, 0
                    model.bulk_stiffening.value = 0.0
                    self._log(f"stiff start ended after {res.stiff_start_steps} steps (pressure {self.pressure:.3g} kPa): "
                              "the physical energy from here on")
            if quiet_steps >= 2:
                res.converged, res.status = True, "converged"
                break
            tau, tau_ceiling = next_time_step(tau, tau_ceiling, scheme=s.scheme, ratio=ratio,
                                              newton_its=newton_its, tau_max=s.tau_max)
        if stiff:  # the run ended before the stiff start did: report the physical energy of its state
            model.bulk_stiffening.value = 0.0
            res.status += f" (during the stiff start, {res.stiff_start_steps} steps)"
        if not res.converged:
            res.status += self._diagnosis()
        self.untangle_liquid()
        res.min_orientation = self.min_orientation(SUBSTRATE, between=True)
        if res.liquid_min_jacobian <= 0:
            # The harmonic map of a simple boundary onto a convex section does not fold: the
            # interfaces themselves cross (each other or the axis), which no stationary state does.
            cause = (f"the liquid's boundary folds or crosses the axis (its harmonic extension keeps "
                     f"det F = {res.liquid_min_jacobian:.3g} < 0)")
            res.status = f"failed: {cause}" if res.converged else f"{res.status}; {cause}"
            res.converged = False
        res.wall_time = time.perf_counter() - t_start
        res.pressure = self.pressure
        self._log(
            f"{res.status}: {res.n_steps} steps ({res.n_rejected} rejected), {res.n_newton} Newton iterations, "
            f"{res.wall_time:.1f} s"
        )
        return res

    def _diagnosis(self) -> str:
        """What a failed relaxation's status adds: when the liquid pressure exceeds the
        substrate's bulk modulus, K/2 (J − 1)² cannot carry it (its largest restoring pressure
        is K, at J = 0), and a substrate that cannot flow away from under the droplet (a thin
        layer on the soft side of the map) must carry the rest by shear of a squeezed film
        (measurements: docs/numerics.md, "The soft thin-layer corner" and "The orientation
        barrier"). Without the orientation barrier, a substrate cell folded between its
        quadrature points (the cause found in the soft thin-layer corner) is named with the
        option that refuses such folds. A run cut off by ``max_steps`` or ``max_wall`` that was
        still lowering its energy says so, with the decrease over its last accepted steps: the
        flow creeps, and a larger cap may let it converge (the soft thin-layer corner's failures
        converge at five times the study's cap: docs/numerics.md, "The corner's `max_steps`
        failures creep to convergence")."""
        K = self.model.params.K
        causes = ""
        if self.result.status.startswith(("max_steps", "max_wall")) and (creep := self._creep()) is not None:
            steps, decrease, tolerance = creep
            causes += (f"; still descending: its last {steps} accepted steps lowered the energy by {decrease:.3g} fJ, "
                       f"{decrease / (steps * tolerance):.3g} times the stopping tolerance {tolerance:.3g} fJ per step "
                       "(a larger --max-steps / solver.max_steps may let it converge)")
        if self.pressure > K:
            causes += (f"; the liquid pressure {self.pressure:.3g} kPa exceeds the substrate's bulk modulus K = {K:.3g} kPa, "
                       "which K/2 (J - 1)^2 alone cannot carry: a confined layer must carry the rest by shear "
                       "(a larger --K removes this cause)")
        if not self.settings.orientation_barrier and (folded := self.min_orientation(SUBSTRATE, between=True)) <= 0:
            causes += (f"; a substrate cell is folded between its quadrature points (min_orientation {folded:.3g}): "
                       "the orientation barrier, on unless --no-orientation-barrier, refuses such folds")
        return causes

    def _creep(self) -> tuple[int, float, float] | None:
        """(n, the energy decrease in fJ over the last n accepted steps, the energy tolerance per
        step) with n a tenth of the accepted steps and at least 10, when that decrease exceeds n
        tolerances; else None (too few steps, or the energy no longer falls)."""
        accepted = self.result.accepted[1:]  # without the initial state
        steps = max(10, len(accepted) // 10)
        if len(accepted) < steps:
            return None
        decrease = -sum(h.energy_change for h in accepted[-steps:])
        tolerance = self._energy_tolerance(self.model.relative_energy())
        return (steps, decrease, tolerance) if decrease > steps * tolerance else None

    def _log(self, message: str):
        if not self.settings.quiet and self.model.mesh.comm.rank == 0:
            print(message, file=sys.stderr, flush=True)


def next_time_step(tau: float, ceiling: float, *, scheme: str, ratio: float, newton_its: int,
                   tau_max: float) -> tuple[float, float]:
    """(τ, ceiling) for the step after an accepted step at ``tau`` (capillary times).

    Growth: ``minimising`` by how easily Newton converged; ``linearised`` by the ratio of actual to
    predicted decrease (−1: the line search backtracked), × 4 in (0.5, 2), × 1 above 0.1, and a
    *poor* step (ratio ≤ 0.1) shrinks τ by 4 and, like a rejection, sets the ceiling to half its τ.
    Growth never passes the ceiling, which doubles with every step that is not poor: after a
    rejection or a poor step τ grows by 2 per step instead of 4 until a step that keeps τ lets the
    ceiling get ahead. The poor-step ceiling keeps the creep of a soft layer from returning to the
    failing τ every few steps (docs/numerics.md, "The ceiling after a poor step")."""
    poor = scheme == "linearised" and ratio <= 0.1
    if scheme == "minimising":
        growth = 8.0 if newton_its <= 3 else 4.0 if newton_its <= 5 else 2.0 if newton_its <= 8 else 1.0
    else:
        growth = 0.25 if poor else 4.0 if 0.5 < ratio < 2.0 else 1.0
    tau_next = min(tau * growth, tau_max, max(tau, ceiling) if growth > 1 else tau * growth)
    return tau_next, tau / 2 if poor else 2 * ceiling


def _num_owned_cells(mesh) -> int:
    return mesh.topology.index_map(mesh.topology.dim).size_local


#: Points of the reference triangle where the orientation is tested besides the quadrature
#: points: the three edge midpoints, then the centroid.
ORIENTATION_POINTS = np.array([[0.5, 0.0], [0.5, 0.5], [0.0, 0.5], [1.0 / 3.0, 1.0 / 3.0]])


def _quadrature_points(mesh, degree: int):
    import basix

    points, _ = basix.make_quadrature(basix.CellType.triangle, degree)
    return points

