"""Physics checks of the relaxation solver on coarse meshes (seconds each)."""

from __future__ import annotations

import math

import dolfinx_solver  # noqa: F401  (must precede dolfinx and petsc4py)
import numpy as np
import pytest
from mpi4py import MPI

from lagrangian_fd import central_differences
from softdrop.solver.case import CaseSpec, run_case
from softdrop.core.geometry import cap_angle
from softdrop.solver.mesh import Geometry, Resolution, create_mesh, liquid_volume
from softdrop.solver.model import DropletModel, Parameters


@pytest.fixture(scope="module")
def soft_reference():
    """The reference droplet (SG186, V = 0.85 µm³, r_x = 1 µm) on the coarse mesh."""
    return run_case(CaseSpec.create("SG186", 0.85, 1.0, resolution="coarse"), quiet=True)


def test_rigid_substrate_gives_spherical_cap_at_analytic_angle():
    """G → ∞ (1e6 kPa): starting from the paper's half ellipse, the stationary Γ_al is the
    spherical cap of volume V on the pinned base radius r_x."""
    V, rx = 0.85, 1.0
    # The half ellipse must flow into the cap (47 Newton iterations, measured).
    spec = CaseSpec.create("SG186", V, rx, G=1e6, resolution="coarse", initial_shape="ellipse", max_steps=1000)
    ds, _, result = run_case(spec, quiet=True)
    assert result.converged
    # measured (coarse): arc RMS 1.1e-8 R, angle −0.0028° (the substrate's residual deformation
    # and the coarse contact line), elevation 2.6e-5 µm, indentation 7.5e-6 µm
    assert float(ds.arc_fit_rms) / float(ds.arc_radius) < 5e-8
    assert float(ds.contact_angle) == pytest.approx(cap_angle(V, rx), abs=0.01)
    # Deformations of order γ_al/(2G) ≈ 1e-5 µm only.
    assert abs(float(ds.tpcl_elevation)) < 5e-5 and abs(float(ds.indentation)) < 2.5e-5


def test_energy_descends_and_volume_is_conserved(soft_reference):
    """Every accepted state lies on the constraint manifold V = V⁰ and the energy decreases
    along them (an increase beyond the round-off of the energy on the manifold rejects a step)."""
    from softdrop.solver.relax import VOLUME_TOLERANCE

    ds, _, result = soft_reference
    assert result.converged
    energy = ds.history_energy.values
    # measured: never increasing (largest step change 0.0); the bound is the acceptance
    # rule's round-off allowance, 100 × 1e-14 × (|E − E(u₀)| + γ_al r_x²) ≈ 2e-11 fJ
    assert np.all(np.diff(energy) <= 2e-11)
    # measured 3.0e-15
    assert abs(float(ds.volume_error)) <= 10 * VOLUME_TOLERANCE
    # no substrate cell folded, not even between its quadrature points (measured: 0.97)
    assert 0 < float(ds.min_orientation) == result.min_orientation
    # the orientation barrier (softdrop.solver.model) is on by default, but no barrier point of
    # this state is below its threshold: it is no term of the state
    assert ds.attrs["orientation_barrier"] == 1 and float(ds.energy_barrier) == 0.0
    assert float(ds.energy_physical) == float(ds.energy) - float(ds.energy_mesh)


def test_soft_substrate_ridge_and_indentation(soft_reference):
    """The contact line is pulled up and the liquid pushes the substrate down, both of the
    small-deformation order γ_al sin θ / (2G) (≈ 34 nm here)."""
    ds, model, _ = soft_reference
    t = model.params.tensions
    scale = t.gamma_al * np.sin(np.radians(t.young_angle)) / (2 * model.params.G)
    # In units of the scale: default mesh 0.840 and 0.930 (`make bench`), coarse 0.805 and 0.927;
    # windows of three times the coarse-to-default change around the default values.
    for name, converged, coarse_error in (("tpcl_elevation", 0.840, 0.035), ("indentation", 0.930, 0.003)):
        assert float(ds[name]) / scale == pytest.approx(converged, abs=3 * coarse_error), name
    # Pinned contact line: the apparent angle is below the rigid cap angle for this r_x.
    assert float(ds.contact_angle) < cap_angle(0.85, 1.0)
    # The hybrid construction (ϑ_s = 0) sharpens the ridge well below a flat 180°.
    assert float(ds.solid_angle) < 150


def test_cap_and_ellipse_reference_shapes_reach_the_same_state(soft_reference):
    """The liquid's reference shape enters only through det F, so both start shapes with the
    same (V, r_x) must relax to the same stationary state."""
    cap, _, _ = soft_reference
    ellipse, _, result = run_case(
        CaseSpec.create("SG186", 0.85, 1.0, resolution="coarse", initial_shape="ellipse", max_steps=1000), quiet=True
    )
    assert result.converged
    # measured (coarse): 3.6e-11 and 3.9e-11 µm, 6.8e-7°, 1.9e-8 fJ: with the exact volume
    # constraint and no energy on the liquid's interior the reference shape enters only through
    # the boundary, and the two runs differ by the stopping rule's noise
    assert float(ellipse.tpcl_elevation) == pytest.approx(float(cap.tpcl_elevation), abs=2e-10)
    assert float(ellipse.indentation) == pytest.approx(float(cap.indentation), abs=2e-10)
    assert float(ellipse.contact_angle) == pytest.approx(float(cap.contact_angle), abs=5e-6)
    assert float(ellipse.energy) == pytest.approx(float(cap.energy), abs=1e-7)


def test_linearised_and_minimising_schemes_reach_the_same_state(soft_reference):
    """One Newton iteration per Kelvin–Voigt step (default) versus full minimisation of each
    incremental problem: the same stationary state."""
    linear, _, fast = soft_reference
    full, _, slow = run_case(CaseSpec.create("SG186", 0.85, 1.0, resolution="coarse", scheme="minimising"), quiet=True)
    assert fast.converged and slow.converged
    # measured (coarse): energy equal to the last digit, lengths 5e-14 µm, angle 9e-12°. The bounds
    # are those of the stopping noise: the energy tolerance (1e-10 γ_al r_x² ≈ 2e-9 fJ, 1e-13
    # relative) and the largest serial-vs-MPI differences of tests/test_parallel.py (1e-10 µm,
    # 5.5e-8°), times ten.
    assert float(full.energy) == pytest.approx(float(linear.energy), rel=1e-12)
    assert float(full.tpcl_elevation) == pytest.approx(float(linear.tpcl_elevation), abs=1e-9)
    assert float(full.indentation) == pytest.approx(float(linear.indentation), abs=1e-9)
    assert float(full.contact_angle) == pytest.approx(float(linear.contact_angle), abs=1e-6)


def test_paper_energy_precompresses_stress_free_does_not():
    """W = G/2 tr(FᵀF − I) is not stress free: the far-field substrate contracts by
    H G/(K + G); the stress-free energy leaves it at z = H. Shapes relative to the far field
    agree to a few hundredths of a nanometre."""
    paper, model, _ = run_case(CaseSpec.create("SG186", 0.85, 1.0, resolution="coarse"), quiet=True)
    free, _, _ = run_case(CaseSpec.create("SG186", 0.85, 1.0, resolution="coarse", energy="stress-free"), quiet=True)
    G, K, H = model.params.G, model.params.K, model.geometry.H
    # measured (coarse): both far-field heights 1.8e-6 µm off (the droplet's field at r = L),
    # indentation 1.6e-5 µm and elevation 5.4e-6 µm apart
    assert float(paper.far_field_z) == pytest.approx(H * K / (K + G), abs=1e-5)
    assert float(free.far_field_z) == pytest.approx(H, abs=1e-5)
    assert float(free.indentation) == pytest.approx(float(paper.indentation), abs=5e-5)
    assert float(free.tpcl_elevation) == pytest.approx(float(paper.tpcl_elevation), abs=2e-5)


@pytest.mark.parametrize("energy", ["paper", "stress-free"])
def test_newton_matrix_and_gradients_match_finite_differences(energy):
    """For the forms actually used: the Hessian of the Lagrangian Φ_τ − p(V − V⁰) is the
    derivative of its gradient, that gradient plus p·g is the derivative of Φ_τ, and g is the
    derivative of the liquid volume V (central differences at a random state)."""
    from softdrop.solver.relax import Relaxation, Settings

    spec = CaseSpec.create("SG186", 0.85, 1.0, resolution="coarse")
    md = create_mesh(MPI.COMM_WORLD, spec.geometry, spec.resolution)
    model = DropletModel(md, spec.geometry, Parameters.create(spec.G, spec.tensions, energy=energy))
    relaxation = Relaxation(model, Settings(quiet=True))
    # p = 30 kPa, of the order of the reference droplet's Laplace pressure
    fd = central_differences(model, relaxation, state=2e-3, direction=1.0, eps=1e-6, seed=1, pressure=30.0)
    assert fd.matrix_error <= 1e-6
    assert fd.energy_difference == pytest.approx(fd.energy_derivative, rel=1e-6)
    assert fd.volume_difference == pytest.approx(fd.volume_derivative, rel=1e-6)


def squeezed_layer_differences():
    """(model, relaxation, central differences) at the coarse reference case with the substrate
    compressed to 0.06 of its thickness (in-plane Jacobian 0.06 < ε at every point, so the
    orientation barrier acts in every substrate cell), the liquid moved down with it, plus a random
    displacement; the barrier on (the default)."""
    from softdrop.solver.relax import Relaxation, Settings

    spec = CaseSpec.create("SG186", 0.85, 1.0, resolution="coarse")
    md = create_mesh(MPI.COMM_WORLD, spec.geometry, spec.resolution)
    model = DropletModel(md, spec.geometry, Parameters.create(spec.G, spec.tensions))
    relaxation = Relaxation(model, Settings(quiet=True, orientation_barrier=True))
    H = spec.geometry.H

    def squeezed(points):
        return np.column_stack([np.zeros(len(points)), -0.94 * np.minimum(points[:, 1], H)])

    fd = central_differences(model, relaxation, state=1e-5, direction=1.0, eps=1e-7, seed=1, pressure=30.0,
                             base=squeezed)
    return model, relaxation, fd


def test_orientation_barrier_derivatives_match_finite_differences():
    """The same at a state where the orientation barrier (softdrop.solver.model) acts in every
    substrate cell: the substrate compressed to 0.06 of its thickness (in-plane Jacobian 0.06 < 0.1
    at every point), the liquid moved down with it, plus a random displacement."""
    from softdrop.solver.model import ORIENTATION_BARRIER_THRESHOLD

    model, relaxation, fd = squeezed_layer_differences()
    barrier = model._assemble(model.barrier_energy)
    assert 0.06 < ORIENTATION_BARRIER_THRESHOLD and barrier > 1e3  # fJ: active everywhere (measured 2.3e5 fJ)
    assert relaxation.barrier_engaged()  # so its force and Hessian are assembled (the matrix error above)
    assert fd.matrix_error <= 1e-6
    assert fd.energy_difference == pytest.approx(fd.energy_derivative, rel=1e-6)


def test_the_newton_matrix_is_symmetric_and_its_ldlt_direction_is_the_lu_one():
    """MUMPS factorises the Newton matrix as LDLᵀ from its upper triangle (softdrop.solver.linalg):
    exact only for a symmetric matrix. At the state of the barrier's finite-difference test, where
    every term of the Hessian acts (elastic, surface, −p ∂²V, the mesh functional, the barrier,
    the dissipation metric at τ = 0.3), the matrix is symmetric to round-off, and the bordered
    Newton direction from LDLᵀ is the one from LU (SuperLU_DIST)."""
    from softdrop.solver.linalg import LINEAR_SOLVERS, direct_solver

    assert LINEAR_SOLVERS["mumps"]["pc_type"] == "cholesky"
    _, relaxation, _ = squeezed_layer_differences()
    assert relaxation.barrier_engaged()
    rhs = relaxation.assemble_gradient().copy()
    rhs.scale(-1.0)
    A = relaxation.assemble_hessian()
    asymmetry = A.copy()
    asymmetry.axpy(-1.0, A.transpose())
    assert asymmetry.norm() <= 1e-13 * A.norm()  # measured 9.6e-17
    directions = []
    for name in ("mumps", "superlu_dist"):
        relaxation.ksp.destroy()
        relaxation.ksp = direct_solver(MPI.COMM_WORLD, A, name)
        du = rhs.duplicate()
        relaxation.solve_bordered(rhs, du)
        directions.append(du)
    difference = directions[0] - directions[1]
    assert difference.norm() <= 1e-8 * directions[1].norm()  # measured 4.2e-12


def test_the_barrier_is_skipped_only_where_its_force_and_hessian_vanish():
    """Relaxation.barrier_engaged lets the relaxation skip the barrier's force and Hessian. That is
    exact only if both vanish identically at a state whose barrier points all have q ≥ ε: here a
    smooth deformation of a few per cent (every q near 1), with the barrier on (the default)."""
    from dolfinx.fem import petsc as fem_petsc
    from softdrop.solver.relax import Relaxation, Settings

    spec = CaseSpec.create("SG186", 0.85, 1.0, resolution="coarse")
    md = create_mesh(MPI.COMM_WORLD, spec.geometry, spec.resolution)
    model = DropletModel(md, spec.geometry, Parameters.create(spec.G, spec.tensions))
    relaxation = Relaxation(model, Settings(quiet=True))
    model.u.interpolate(lambda x: np.vstack([0.02 * np.sin(x[0]), -0.03 * np.cos(x[1])]))
    model.u.x.scatter_forward()
    assert model.barrier_active and not relaxation.barrier_engaged()
    assert 0.5 < relaxation.barrier_orientation()
    assert model.barrier_value() == 0.0
    gradient = fem_petsc.assemble_vector(model.barrier_gradient)
    hessian = fem_petsc.assemble_matrix(model.barrier_hessian)
    hessian.assemble()
    assert gradient.norm() == 0.0 and hessian.norm() == 0.0


def test_meshed_liquid_volume_equals_V_and_presets_scale():
    geometry = Geometry.create(0.85, 1.0, 7.0, shape="ellipse")
    res = Resolution.preset("coarse", rx=1.0, H=7.0, lambda_c=0.084)
    md = create_mesh(MPI.COMM_WORLD, geometry, res)
    assert liquid_volume(md.mesh, md.cell_tags) == pytest.approx(0.85, rel=1e-12)
    # Presets are relative to the problem's length scales: scaling every length by s scales
    # every size by s.
    s = 1e-3
    small = Resolution.preset("default", rx=s * 1.0, H=s * 7.0, lambda_c=s * 0.084)
    big = Resolution.preset("default", rx=1.0, H=7.0, lambda_c=0.084)
    assert small.h_min == pytest.approx(s * big.h_min) and small.h_far == pytest.approx(s * big.h_far)
    assert small.growth == big.growth


def test_any_consistent_unit_system(soft_reference):
    """Lengths in nm instead of µm (γ in kPa·nm, G in kPa): the same state, with every length
    ×1000 and every energy ×1e9 — nothing in the solver assumes µm."""
    ds, model, _ = soft_reference
    t = model.params.tensions
    s = 1e3
    scaled, _, result = run_case(
        CaseSpec.create(
            "SG186", 0.85 * s**3, 1.0 * s, H=7.0 * s, gamma_as=t.gamma_as * s, gamma_al=t.gamma_al * s,
            gamma_ls=t.gamma_ls * s, lambda_c=s * t.gamma_al / model.params.G, resolution="coarse",
        ),
        quiet=True,
    )
    assert result.converged
    for name in ("tpcl_elevation", "indentation", "tpcl_r"):
        assert float(scaled[name]) == pytest.approx(s * float(ds[name]), rel=1e-6), name
    assert float(scaled.energy) == pytest.approx(s**3 * float(ds.energy), rel=1e-9)
    assert float(scaled.contact_angle) == pytest.approx(float(ds.contact_angle), abs=1e-6)


def test_a_poor_linearised_step_sets_the_ceiling_like_a_rejection():
    """softdrop.solver.relax.next_time_step: a step accepted after backtracking (ratio −1) or with
    ratio ≤ 0.1 quarters τ and caps the regrowth at half its τ, so the creep of a soft layer does not
    come back to the failing τ at once (docs/numerics.md, "The ceiling after a poor step"); a good
    step without a ceiling grows τ by 4, a mediocre one keeps it, and ``minimising`` ignores the ratio."""
    from softdrop.solver.relax import next_time_step

    def step(tau, ceiling, ratio, scheme="linearised", newton_its=1):
        return next_time_step(tau, ceiling, scheme=scheme, ratio=ratio, newton_its=newton_its, tau_max=1e4)

    assert step(16.0, math.inf, 1.0) == (64.0, math.inf)
    assert step(16.0, math.inf, 0.3) == (16.0, math.inf)
    assert step(1e4, math.inf, 1.0) == (1e4, math.inf)  # tau_max
    for poor in (-1.0, 0.1, 0.01):
        tau, ceiling = step(16.0, math.inf, poor)
        assert (tau, ceiling) == (4.0, 8.0)
        tau, ceiling = step(tau, ceiling, 1.0)  # good again: up to the ceiling, not to 16
        assert (tau, ceiling) == (8.0, 16.0)
        tau, ceiling = step(tau, ceiling, 0.3)  # a step that keeps τ lets the ceiling get ahead
        assert (tau, ceiling) == (8.0, 32.0)
        assert step(tau, ceiling, 1.0) == (32.0, 64.0)
    assert step(16.0, math.inf, -1.0, scheme="minimising", newton_its=3) == (128.0, math.inf)


def test_a_capped_run_that_still_descends_says_so_and_a_stationary_one_does_not(soft_reference):
    """A relaxation cut off by max_steps while its energy still falls names the decrease over its
    last accepted steps (Relaxation._diagnosis): the reference case capped at 12 of its 22 steps.
    The same model relaxed again from its stationary state, capped before τ reaches
    tau_stationary, releases no energy and says nothing of the kind."""
    from softdrop.solver.relax import Relaxation, Settings

    ds, model, result = soft_reference
    capped = run_case(CaseSpec.create("SG186", 0.85, 1.0, resolution="coarse", max_steps=12), quiet=True)[2]
    assert capped.status.startswith("max_steps") and "still descending: its last 10 accepted steps" in capped.status
    decrease = -sum(h.energy_change for h in capped.accepted[-10:])
    assert f"lowered the energy by {decrease:.3g} fJ" in capped.status and decrease > 0
    again = Relaxation(model, Settings(quiet=True, max_steps=10)).run()
    assert again.status.startswith("max_steps") and "still descending" not in again.status, again.status


def test_cases_of_a_sweep_share_one_compiled_form():
    """G, K, γ_ij and the contact point are Constants of the forms, not literals: two cases that
    differ in all of them (and in the tension set) use the same compiled FFCx module, so a sweep
    compiles once (docs/numerics.md, "One compiled form for every case")."""
    models = []
    for rx, G, theta_s in ((1.0, 18.8, 0.0), (0.8, 1.88, 40.0)):
        spec = CaseSpec.create("SG186", 0.85, rx, G=G, theta_s=theta_s, resolution="coarse")
        md = create_mesh(MPI.COMM_WORLD, spec.geometry, spec.resolution)
        models.append(DropletModel(md, spec.geometry, Parameters.create(spec.G, spec.tensions)))
    a, b = models
    for name in ("residual", "jacobian", "incremental"):
        assert getattr(a, name).module is getattr(b, name).module, name
    for key in a.energy_forms:
        assert a.energy_forms[key].module is b.energy_forms[key].module, key
