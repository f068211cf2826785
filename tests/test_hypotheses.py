"""The paper's hypotheses as model options (issue 11): a spatially varying shear modulus and
strain-dependent surface energies W_ij(J_s) of the solid interfaces. Coarse meshes, seconds each."""

from __future__ import annotations

import dolfinx_solver  # noqa: F401  (must precede dolfinx and petsc4py)
import numpy as np
import pytest
import ufl
from dolfinx import fem
from dolfinx.fem import petsc as fem_petsc
from mpi4py import MPI

from lagrangian_fd import central_differences
from softdrop.core import registry
from softdrop.core.hypotheses import Softening, SurfaceElasticity
from softdrop.solver.case import CaseSpec, run_case
from softdrop.solver.mesh import GAMMA_AS, GAMMA_LS, create_mesh
from softdrop.solver.model import DropletModel, Parameters, smallest_cell_size
from softdrop.solver.observables import observables
from softdrop.solver.relax import Relaxation, Settings

#: observables compared between runs that must agree
COMPARED = ("energy", "energy_physical", "tpcl_r", "tpcl_elevation", "indentation", "contact_angle", "pressure",
            "surface_stretch_as", "surface_stretch_ls")


def relax_on(mesh_data, spec, softening=None, surface=None, G=None):
    """Relax the case ``spec`` on the given mesh with the given options; (values, model, result)."""
    params = Parameters.create(spec.G if G is None else G, spec.tensions, energy=spec.energy,
                               softening=softening, surface=surface)
    model = DropletModel(mesh_data, spec.geometry, params)
    model.set_initial_guess()
    result = Relaxation(model, Settings(quiet=True)).run()
    assert result.converged, result.status
    values, _ = observables(model)
    values.update(energy_physical=values["energy"] - values["energy_mesh"], pressure=result.pressure)
    return values, model, result


@pytest.fixture(scope="module")
def reference():
    spec = CaseSpec.create("SG186", 0.85, 1.0, resolution="coarse")
    local = Softening("local", 1.0, 0.05)
    return spec, create_mesh(MPI.COMM_WORLD, spec.geometry, spec.resolution, refinement=local)


def test_neutral_options_reproduce_the_paper_model_to_round_off(reference):
    """s = 1 (the local profile's expression path), Υ = γ and Λ = 0 (the W_ij(J_s) path) give the
    base model's energy and observables to round-off, on the same mesh."""
    spec, md = reference
    base, _, r0 = relax_on(md, spec)
    t = spec.tensions
    neutral = SurfaceElasticity.create(t, upsilon_as=t.gamma_as, upsilon_ls=t.gamma_ls, Lambda_as=0.0, Lambda_ls=0.0)
    same, model, r1 = relax_on(md, spec, softening=Softening("local", 1.0, 0.05), surface=neutral)
    assert model.modulus_factor is not None  # the expression path, not the constants
    assert r1.n_newton == r0.n_newton
    for name in COMPARED:
        assert same[name] == pytest.approx(base[name], rel=1e-12, abs=1e-14), name
    assert same["surface_stress_as"] == t.gamma_as and same["surface_stress_ls"] == t.gamma_ls


def test_softening_wider_than_the_domain_is_a_uniform_softer_substrate(reference):
    """w = 1e5 µm ≫ L = 21 µm: G(X)/G₀ = s within 2e-8 over the domain, and K/G is kept
    locally, so the state equals a run at uniform s·G₀ (whose default K = 1000 s·G₀)."""
    spec, md = reference
    s = 0.25
    wide, _, _ = relax_on(md, spec, softening=Softening("local", s, 1e5))
    uniform, _, _ = relax_on(md, spec, G=s * spec.G)
    for name in COMPARED:
        assert wide[name] == pytest.approx(uniform[name], rel=1e-6, abs=1e-9), name
    base, _, _ = relax_on(md, spec)
    assert wide["tpcl_elevation"] > 1.5 * base["tpcl_elevation"]  # and it is not the base state


def test_local_softening_is_resolved_by_the_mesh():
    """The size field puts elements of at most w/4 (plus the preset's growth) within 3w of X_c."""
    w = 0.02
    spec = CaseSpec.create("SG186", 0.85, 1.0, resolution="coarse", softening="local", softening_s=0.25, softening_w=w)
    md = create_mesh(MPI.COMM_WORLD, spec.geometry, spec.resolution, refinement=spec.softening)
    mesh = md.mesh
    cells = np.arange(mesh.topology.index_map(2).size_local, dtype=np.int32)
    h = mesh.h(2, cells)
    centroid = mesh.geometry.x[mesh.geometry.dofmaps[0][cells][:, :3]].mean(axis=1)[:, :2]
    near = np.hypot(centroid[:, 0] - 1.0, centroid[:, 1] - spec.geometry.H) < 3 * w
    assert near.sum() > 50
    # measured: largest near element 0.0069 µm (h = diameter ≈ 1.4 × the size field's edge length)
    assert h[near].max() < 2 * w / 4


@pytest.mark.parametrize("profile", ["local", "skin"])
def test_new_energy_terms_match_finite_differences(profile):
    """Gradient and Newton matrix of the energy with G(X) and W_ij(J_s) (Υ ≠ γ, Λ ≠ 0 on both
    solid interfaces) against central differences of the energy and of the gradient."""
    spec = CaseSpec.create("SG186", 0.85, 1.0, resolution="coarse")
    soft = Softening(profile, 0.25, 0.05 if profile == "local" else None, 0.05 if profile == "skin" else None)
    surface = SurfaceElasticity.create(spec.tensions, upsilon_as=20.0, upsilon_ls=2.0, Lambda_as=100.0, Lambda_ls=300.0)
    md = create_mesh(MPI.COMM_WORLD, spec.geometry, spec.resolution, refinement=soft)
    model = DropletModel(md, spec.geometry, Parameters.create(spec.G, spec.tensions, softening=soft, surface=surface))
    relaxation = Relaxation(model, Settings(quiet=True))
    # a random state, a tenth of the smallest element (the skin mesh's are 3 nm) without folding, and
    # perturbations ε d of relative size ε
    amplitude = min(2e-3, 0.1 * smallest_cell_size(md.mesh))
    fd = central_differences(model, relaxation, state=amplitude, direction=amplitude, eps=1e-5, seed=2, pressure=30.0)
    assert fd.matrix_error <= 1e-6
    assert fd.energy_difference == pytest.approx(fd.energy_derivative, rel=1e-6)
    x, d = fd.x, fd.d
    # each new term alone (W_as, W_ls, the elastic energy with G(X)): the central difference of
    # its energy converges to its UFL derivative as eps²
    v = ufl.TestFunction(model.V)
    for key in ("as", "ls", "elastic"):
        term = model.energy_forms_ufl[key]
        exact = fem_petsc.assemble_vector(fem.form(ufl.derivative(term, model.u, v))).dot(d)
        form, errors = fem.form(term), []
        for eps in (1e-4, 1e-5):
            values = []
            for sign in (1, -1):
                x.axpy(sign * eps, d)
                model.u.x.scatter_forward()
                values.append(model._assemble(form))
                x.axpy(-sign * eps, d)
                model.u.x.scatter_forward()
            errors.append(abs((values[0] - values[1]) / (2 * eps) / exact - 1))
        assert errors[1] < 1e-6, key
        # second order, or both at round-off (the paper's elastic energy is quadratic in F)
        assert errors[1] < 0.05 * errors[0] or max(errors) < 1e-6, key


def test_surface_elasticity_reduces_the_stretch_at_the_ridge(reference):
    """Λ > 0 adds ½Λ ∫ (J_s − 1)² dA⁰ to the energy. For minimisers u₀ (Λ = 0) and u_Λ:
    E₀(u_Λ) + ΛQ(u_Λ) ≤ E₀(u₀) + ΛQ(u₀) and E₀(u₀) ≤ E₀(u_Λ), so Q(u_Λ) ≤ Q(u₀): the surfaces
    stretch less. Checked for Q and for J_s − 1 at the contact line (the ridge) on both solid interfaces."""
    spec, md = reference
    t = spec.tensions

    def stretch_integral(model):
        r = ufl.SpatialCoordinate(model.mesh)[0]
        ds = ufl.Measure("ds", domain=model.mesh, subdomain_data=model.facet_tags)
        dS = ufl.Measure("dS", domain=model.mesh, subdomain_data=model.facet_tags)
        q = (model.solid_stretch["as"] ** 2 * r * ds(GAMMA_AS)
             + model.solid_stretch["ls"] ** 2 * r("+") * dS(GAMMA_LS))
        return model._assemble(fem.form(2 * np.pi * q))

    base, m0, _ = relax_on(md, spec)
    stiff, m1, _ = relax_on(md, spec, surface=SurfaceElasticity.create(t, Lambda_as=100.0, Lambda_ls=100.0))
    assert stretch_integral(m1) < stretch_integral(m0)
    for key in ("as", "ls"):
        assert base[f"surface_stretch_{key}"] > 1  # the ridge stretches both solid surfaces
        assert 0 < stiff[f"surface_stretch_{key}"] - 1 < base[f"surface_stretch_{key}"] - 1, key
        assert stiff[f"surface_stress_{key}"] > getattr(t, f"gamma_{key}")  # stiffened: the stress rises


def test_surface_energy_that_turns_negative_fails_the_relaxation():
    """Υ_as = 40 ≫ γ_as = 15 mN/m with Λ_as = 10: compression pays, W_as falls below 0 at the
    stretches the state reaches, and the case is reported as failed with the reason."""
    spec = CaseSpec.create("SG186", 0.85, 1.0, resolution="coarse", upsilon_as=40.0, Lambda_as=10.0)
    ds, _, result = run_case(spec, quiet=True)
    assert not result.converged
    assert result.status.startswith("failed: surface energy W_as") and "<= 0" in result.status
    assert float(ds.surface_energy_min) <= 0


def test_an_interface_that_crossed_the_axis_is_no_physical_state():
    """Γ_ls's nodes near the axis pushed to r < 0 (seen on a 13 nm lens at default resolution): J_s = |dx/dS| r/R
    turns negative there, and the state is refused as an inverted interface, also in the paper's model."""
    from softdrop.core import materials
    from softdrop.solver.surface_stress import surface_stretch

    R = np.linspace(0.0, 0.1, 11)  # five P2 edges from the axis to the contact point
    r = R - 0.03 * np.exp(-R / 0.02)  # the axis node moved to r = −0.03 µm, the far nodes unchanged
    J = surface_stretch(R, r, np.zeros_like(R), contact_at_start=False)
    assert J.low < 0 < J.high
    law = SurfaceElasticity.create(materials.case_tensions(materials.get_substrate("SG186"), 0.0))
    reason = law.check_positive({"as": (0.9, 1.1), "ls": (J.low, J.high)})
    assert reason is not None and reason.startswith("Gamma_ls crossed the symmetry axis")
    assert law.check_positive({"as": (0.9, 1.1), "ls": (0.5, 1.5)}) is None


@pytest.mark.parametrize("name, value, match", [
    ("softening", "gaussian", "softening must be one of"),
    ("softening_s", 0.0, "softening_s must lie in"),
    ("softening_s", 1.5, "softening_s must lie in"),
    ("softening_w", -0.1, "softening_w must be positive"),
    ("skin_depth", 0.0, "skin_depth must be positive"),
    ("Lambda_as", float("nan"), "Lambda_as must be a finite"),
    ("upsilon_ls", float("inf"), "upsilon_ls must be a finite"),
])
def test_bad_hypothesis_parameters_are_named(name, value, match):
    with pytest.raises(ValueError, match=match):
        registry.validate({name: value})
    with pytest.raises(ValueError, match=match):
        CaseSpec.create("SG186", 0.85, 1.0, resolution="coarse", **{name: value})


def test_profiles_need_their_width():
    with pytest.raises(ValueError, match="softening_w .* is required with softening local"):
        CaseSpec.create("SG186", 0.85, 1.0, resolution="coarse", softening="local", softening_s=0.5)
    with pytest.raises(ValueError, match="skin_depth .* is required with softening skin"):
        CaseSpec.create("SG186", 0.85, 1.0, resolution="coarse", softening="skin")


def test_a_mesh_refined_for_another_softening_is_refused(tmp_path):
    from softdrop.solver.mesh import write_msh

    spec = CaseSpec.create("SG186", 0.85, 1.0, resolution="coarse", softening="local", softening_s=0.25, softening_w=0.05)
    path = write_msh(spec.geometry, spec.resolution, tmp_path / "m.msh", refinement=spec.softening)
    create_mesh(MPI.COMM_WORLD, spec.geometry, msh=path, refinement=spec.softening)  # its own: fine
    with pytest.raises(ValueError, match="refined for softening=local"):
        create_mesh(MPI.COMM_WORLD, spec.geometry, msh=path, refinement=Softening("local", 0.25, 0.2))
    with pytest.raises(ValueError, match="refined for softening=local"):
        create_mesh(MPI.COMM_WORLD, spec.geometry, msh=path)


def test_derivative_search_refuses_the_hypotheses(tmp_path, capsys):
    """The configurational force of `optimum: search` is not dE/dr_x with W_ij(J_s) or a softening
    attached to the contact point: refused before any relaxation (the energy search and the grid work)."""
    from softdrop.cli import main

    common = ["optimise", "--substrate", "SG186", "--volume", "0.85", "--resolution", "coarse",
              "--records", str(tmp_path / "rec"), "--result", str(tmp_path / "r.json"), "--out", str(tmp_path / "o.nc")]
    for extra, why in ((["--Lambda-as", "100"], "surface energies"),
                       (["--softening", "local", "--softening-s", "0.25", "--softening-w", "0.05"], "softening")):
        assert main([*common, *extra]) == 2
        err = capsys.readouterr().err
        assert "--search derivative needs the configurational force" in err and why in err
    assert not (tmp_path / "rec").exists()
