"""The liquid's interior mesh is a parametrisation (softdrop.solver.liquid_mesh): replacing it by
the harmonic extension of the boundary changes neither the energy nor the volume, reproduces an
affine map, and unfolds the liquid cells that a droplet sinking into a soft substrate folds."""

import dolfinx_solver  # noqa: F401
import numpy as np
import pytest

from softdrop.solver.case import CaseSpec, run_case
from softdrop.solver.liquid_mesh import LiquidMesh
from softdrop.solver.mesh import LIQUID, create_mesh
from softdrop.solver.model import DropletModel, Parameters
from softdrop.solver.relax import Relaxation, Settings


def sinking_droplet():
    """A hybrid droplet on a liquid-like substrate (R/ℓ = 0.01, H/R = 5): it sinks by about its
    radius and closes its liquid wedge at the contact line from 108° to ≈ 170°. With the tip
    refined to 20 nm on coarse meshes the flow folds a liquid cell there (measured: min det F
    −0.03 during the flow; before softdrop.solver.liquid_mesh the relaxation refused every such
    step and ended `failed: time step below tau_min`)."""
    return CaseSpec.create("SG186", 0.85738, 0.62, G=0.188, H=5.0, resolution="coarse", h_min=0.02)


@pytest.fixture(scope="module")
def sunk():
    ds, model, result = run_case(sinking_droplet(), quiet=True)
    return ds, model, result


def free_local(mesh_map: LiquidMesh, model) -> np.ndarray:
    offset = model.V.dofmap.index_map.local_range[0] * model.V.dofmap.index_map_bs
    return mesh_map.free.getIndices() - offset


def test_a_droplet_that_folds_its_liquid_mesh_converges_and_is_untangled(sunk):
    ds, model, result = sunk
    assert result.converged, result.status
    assert result.liquid_untangled  # the flow folded the liquid: this test exercises the repair
    assert result.liquid_min_jacobian > 0
    assert float(ds.liquid_min_jacobian) == result.liquid_min_jacobian
    assert abs(float(ds.volume_error)) < 1e-12
    energies = [h.energy for h in result.accepted]
    assert all(b <= a + 1e-9 for a, b in zip(energies, energies[1:]))  # energy never increases
    # The sunk state: deeper than half the radius, the liquid wedge open beyond 150°.
    assert float(ds.indentation) > 0.5
    assert float(ds.liquid_angle) > 150


def test_untangling_changes_no_energy_and_is_unique(sunk):
    _, model, _ = sunk
    liquid_mesh = LiquidMesh(model)
    free = free_local(liquid_mesh, model)
    assert liquid_mesh.n_free > 0
    before = model.u.x.array.copy()
    parts = model.energy_parts()
    volume = model.liquid_volume()
    # Scramble the interior: displacements of the order of the droplet fold the liquid.
    rng = np.random.default_rng(7)
    model.u.x.array[free] += 0.3 * rng.standard_normal(free.size)
    model.u.x.scatter_forward()
    relaxation = Relaxation(model, Settings(quiet=True))
    assert relaxation.min_jacobian(LIQUID) < 0
    scrambled = model.energy_parts()
    for key in parts:  # the interior enters no energy ...
        assert scrambled[key] == pytest.approx(parts[key], rel=1e-12, abs=1e-9), key
    assert model.liquid_volume() == pytest.approx(volume, rel=1e-13)  # ... nor the volume
    liquid_mesh.untangle()
    after = model.u.x.array
    fixed = np.setdiff1d(np.arange(before.size), free)
    assert np.array_equal(after[fixed], before[fixed])  # the boundary and the substrate stay
    np.testing.assert_allclose(after[free], before[free], rtol=0, atol=1e-10)  # the unique harmonic map
    assert relaxation.min_jacobian(LIQUID) > 0
    for key, value in model.energy_parts().items():
        assert value == pytest.approx(parts[key], rel=1e-12, abs=1e-9), key


def test_untangling_reproduces_an_affine_map():
    """The harmonic extension of an affine boundary map (u_r = a r, u_z = c z + d, which keeps the
    axis) is that map: P2 contains it exactly."""
    from mpi4py import MPI

    spec = CaseSpec.create("SG186", 0.85, 1.0, resolution="coarse")
    model = DropletModel(create_mesh(MPI.COMM_WORLD, spec.geometry, spec.resolution), spec.geometry,
                         Parameters.create(spec.G, spec.tensions))
    model.u.interpolate(lambda x: np.vstack([0.2 * x[0], -0.3 * x[1] + 0.1]))
    exact = model.u.x.array.copy()
    liquid_mesh = LiquidMesh(model)
    free = free_local(liquid_mesh, model)
    model.u.x.array[free] = 0.0
    liquid_mesh.untangle()
    np.testing.assert_allclose(model.u.x.array, exact, rtol=0, atol=1e-12)


def test_a_cell_folded_in_its_plane_and_across_the_axis_is_inadmissible():
    """det F = (in-plane Jacobian) × (hoop stretch χ_r/r): the reflection χ = (−r, z) of the whole
    domain through the axis keeps det F = 1 everywhere, so a test of det F alone accepts it; the
    orientation test sees both factors at −1. A uniform compression keeps both positive."""
    from mpi4py import MPI

    from softdrop.solver.mesh import SUBSTRATE

    spec = CaseSpec.create("SG186", 0.85, 1.0, resolution="coarse")
    model = DropletModel(create_mesh(MPI.COMM_WORLD, spec.geometry, spec.resolution), spec.geometry,
                         Parameters.create(spec.G, spec.tensions))
    relaxation = Relaxation(model, Settings(quiet=True))
    model.u.interpolate(lambda x: np.vstack([-2.0 * x[0], 0.0 * x[1]]))
    for phase in (SUBSTRATE, LIQUID):
        assert relaxation.min_jacobian(phase) == pytest.approx(1.0, abs=1e-12)
        assert relaxation.min_orientation(phase) == pytest.approx(-1.0, abs=1e-12)
        assert relaxation.min_orientation(phase, between=True) == pytest.approx(-1.0, abs=1e-12)
    model.u.interpolate(lambda x: np.vstack([-0.2 * x[0], -0.5 * x[1]]))
    assert relaxation.min_orientation(SUBSTRATE) == pytest.approx(0.5 * 0.8, rel=1e-12)  # the plane: 0.8·0.5 < 0.8
    assert relaxation.min_orientation(SUBSTRATE, between=True) == pytest.approx(0.4, rel=1e-12)


def test_a_cell_folded_between_its_quadrature_points_shows_in_min_orientation_only():
    """Moving the midside node of one edge a fraction t of the way to the opposite vertex makes the
    cell's in-plane Jacobian 1 − 2t at that edge's midpoint but 1 − 5t/3 at the nearest point of the
    three-point rule (an affine cell, the quadratic map exact): at t = 0.55 the step test (quadrature
    points) accepts it, min_orientation (also centroids and edge midpoints) sees the fold."""
    from mpi4py import MPI

    from softdrop.solver.mesh import SUBSTRATE

    spec = CaseSpec.create("SG186", 0.85, 1.0, resolution="coarse")
    model = DropletModel(create_mesh(MPI.COMM_WORLD, spec.geometry, spec.resolution), spec.geometry,
                         Parameters.create(spec.G, spec.tensions))
    relaxation = Relaxation(model, Settings(quiet=True))
    X = model.V.tabulate_dof_coordinates()[:, :2]
    # a substrate cell away from the axis (the hoop stretch stays ≈ 1); basix P2 dofs: the vertices,
    # then the edge midpoints, edge i opposite vertex i
    cell = next(c for c in model.cell_tags.find(SUBSTRATE) if X[model.V.dofmap.cell_dofs(c), 0].min() > 0.5)
    dofs = model.V.dofmap.cell_dofs(cell)
    t = 0.55
    model.u.x.array[2 * dofs[3]:2 * dofs[3] + 2] = t * (X[dofs[0]] - X[dofs[3]])
    assert relaxation.min_orientation(SUBSTRATE) == pytest.approx(1 - 5 * t / 3, abs=1e-9)
    assert relaxation.min_orientation(SUBSTRATE, between=True) == pytest.approx(1 - 2 * t, abs=1e-9)
