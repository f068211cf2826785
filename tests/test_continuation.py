"""Continuation in G (``softdrop relax --save-state`` / ``--warm-start``, softdrop.solver.warmstart).

A relaxation's state is written as a serial P2 field (nodes, displacement, cells) and read onto
another mesh of the same reference geometry: the transfer must reproduce every P2 field of the
old mesh exactly (a quadratic field, also at new boundary nodes outside the old polygon), and a
relaxation started from its stiffer neighbour's stationary state must reach the stationary state
of the relaxation from the far-field start. Coarse meshes; the MPI gather is tested in
tests/test_parallel.py.
"""

from __future__ import annotations

import re
from types import SimpleNamespace

import numpy as np
import pytest
import xarray as xr

#: a droplet that sinks by about its radius (hybrid, R/ℓ ≈ 0.01–0.006, H = 5 R): from the flat
#: start it creeps (docs/numerics.md, "Continuation in G")
CASE = dict(substrate="SG186", volume=0.85738, rx=0.5, H=5.0, theta_s=0.0, resolution="coarse", max_steps=400)
G_STIFF, G_SOFT = 0.188, 0.10572


def quadratic(points):
    r, z = points[:, 0], points[:, 1]
    return np.column_stack([0.3 * r * r - 0.2 * r * z + 0.1 * z + 0.05, -0.4 * z * z + 0.7 * r * z - 0.25 * r])


def test_state_transfer_reproduces_a_p2_field_on_another_mesh():
    import dolfinx_solver  # noqa: F401
    from dolfinx import fem
    from mpi4py import MPI

    from softdrop.solver.case import CaseSpec
    from softdrop.solver.mesh import create_mesh
    from softdrop.solver.warmstart import gather_state

    spaces = []
    for h_min in (None, 0.02):  # the neighbour in G meshes for its own ℓ: another mesh of the same domain
        spec = CaseSpec.create(**{**CASE, "G": G_STIFF}, h_min=h_min)
        mesh = create_mesh(MPI.COMM_SELF, spec.geometry, spec.resolution).mesh
        V = fem.functionspace(mesh, ("Lagrange", 2, (2,)))
        spaces.append(SimpleNamespace(mesh=mesh, V=V, u=fem.Function(V)))
    old, new = spaces
    old.u.interpolate(lambda x: quadratic(x[:2].T).T)
    state = gather_state(old, pressure=12.5)
    assert state.pressure == 12.5 and state.cells.shape[1] == 6
    points = new.V.tabulate_dof_coordinates()[:, :2]
    assert len(points) != len(state.nodes)  # the meshes differ
    scale = np.abs(quadratic(points)).max()  # ≈ 26 µm on this 15 µm domain: round-off 1e-13 of it
    np.testing.assert_allclose(state.evaluate(points), quadratic(points), rtol=0, atol=1e-13 * scale)
    # and on the old mesh itself the nodal values come back
    np.testing.assert_allclose(state.evaluate(state.nodes), state.displacement, rtol=0, atol=1e-13 * scale)


@pytest.fixture(scope="module")
def neighbour(tmp_path_factory):
    """The stiffer neighbour, relaxed from the far-field state, written with its state."""
    from softdrop.solver.case import CaseSpec, run_case
    from softdrop.solver.fields import write_outputs
    from softdrop.solver.warmstart import saved_state

    spec = CaseSpec.create(**{**CASE, "G": G_STIFF})
    ds, model, result = run_case(spec, quiet=True)
    assert result.converged, result.status
    path = tmp_path_factory.mktemp("continuation") / "stiff.nc"
    write_outputs(ds, path, model, state=saved_state(spec, model, result))
    return path


def test_warm_start_from_the_stiffer_neighbour_reaches_the_cold_state(neighbour):
    from softdrop.solver.case import CaseSpec, run_case
    from softdrop.solver.warmstart import STATE_GROUP, relax_from_state

    with xr.open_dataset(neighbour, group=STATE_GROUP) as state:
        assert state.attrs["converged"] == 1 and float(state.attrs["G"]) == G_STIFF
    with xr.open_dataset(neighbour) as root:  # the root group is the ordinary relaxation file
        assert "u_r" not in root and int(root["converged"]) == 1
    spec = CaseSpec.create(**{**CASE, "G": G_SOFT})
    cold_ds, _, cold = run_case(spec, quiet=True)
    warm_ds, _, warm = relax_from_state(spec, neighbour, quiet=True)
    assert cold.converged and warm.converged, (cold.status, warm.status)
    assert int(warm_ds["warm_start"]) == 1 and int(cold_ds["warm_start"]) == 0
    assert int(warm_ds["n_newton_wasted"]) == 0
    # the cap's pressure on r_x = 0.5 µm (≈ 61 kPa) exceeds K/2 = 500 G here: the far-field start stiffens,
    # the warm start (from a state near its own pressure) does not (Settings.stiff_start)
    assert cold.stiff_start_steps > 0 and warm.stiff_start_steps == 0
    # the same stationary state to far below the discretisation error. On this coarse mesh the two starts end
    # 4.9e-4 fJ apart (warm lower; indentation 1.12020 vs 1.11967 µm; a 1000× tighter energy_tol moves neither):
    # two neighbouring discrete stationary states; at `default` the chains agree to 1e-6 fJ
    # (benchmarks/continuation.py, docs/numerics.md "Continuation in G")
    assert float(warm_ds.energy) == pytest.approx(float(cold_ds.energy), abs=2e-3)
    assert float(warm_ds.indentation) == pytest.approx(float(cold_ds.indentation), abs=2e-3)
    assert float(warm_ds.tpcl_elevation) == pytest.approx(float(cold_ds.tpcl_elevation), abs=2e-3)
    assert abs(float(warm_ds.volume_error)) < 1e-12
    # the warm start starts at the neighbour's state, below the far-field energy, and needs fewer iterations
    assert warm.history[0].energy < cold.history[0].energy
    assert warm.n_newton < cold.n_newton


def test_warm_start_falls_back_and_refuses_clearly(neighbour, tmp_path):
    from softdrop.solver.case import CaseSpec, run_case
    from softdrop.solver.fields import write_outputs
    from softdrop.solver.warmstart import relax_from_state, saved_state

    # another reference geometry: refused before any relaxation, naming the option and the parameter
    with pytest.raises(ValueError, match=r"--warm-start: .* rx = 0.5, this case has rx = 0.55"):
        relax_from_state(CaseSpec.create(**{**CASE, "G": G_SOFT, "rx": 0.55}), neighbour, quiet=True)
    # a relaxation file without a state
    spec = CaseSpec.create(**{**CASE, "G": G_STIFF, "max_steps": 3})
    ds, model, result = run_case(spec, quiet=True)
    assert not result.converged
    plain = tmp_path / "plain.nc"
    write_outputs(ds.assign(converged=ds["converged"].copy(data=np.int32(1))), plain, model)
    with pytest.raises(ValueError, match="holds no relaxation state"):
        relax_from_state(CaseSpec.create(**{**CASE, "G": G_SOFT}), plain, quiet=True)
    # a neighbour that did not converge: the far-field start, flagged as such
    unconverged = tmp_path / "unconverged.nc"
    write_outputs(ds, unconverged, model, state=saved_state(spec, model, result))
    soft = CaseSpec.create(**{**CASE, "G": G_SOFT, "max_steps": 5})
    fallback_ds, _, fallback = relax_from_state(soft, unconverged, quiet=True)
    cold_ds, _, cold = run_case(soft, quiet=True)
    assert int(fallback_ds["warm_start"]) == 0
    assert fallback.n_newton == cold.n_newton and float(fallback_ds.energy) == float(cold_ds.energy)
    # a warm start that does not converge is replaced by the far-field start; its iterations are reported
    capped = CaseSpec.create(**{**CASE, "G": G_SOFT, "max_steps": 2})
    replaced_ds, _, replaced = relax_from_state(capped, neighbour, quiet=True)
    assert int(replaced_ds["warm_start"]) == 0 and int(replaced_ds["n_newton_wasted"]) >= 2
    assert replaced.n_newton == run_case(capped, quiet=True)[2].n_newton


def test_a_deferred_barrier_comes_back_on_once_the_flow_has_unfolded_the_start(neighbour):
    """Carried from r_x = 0.5 to 0.56 µm at the same reference points of the new mesh (the transfer
    the optimum's fallback uses where its neighbour's moved mesh cannot serve), the start is folded
    at the barrier's points and flows without the barrier (Relaxation.barrier_deferred_at_start);
    once every barrier point is at q ≥ ε the barrier comes back on, adding no energy, and the
    relaxation ends with it on in the far-field start's stationary state. Measured: on after 13 of
    35 steps, converged in 35 Newton iterations; the far-field start takes 87."""
    from softdrop.solver.case import CaseSpec, run_case
    from softdrop.solver.warmstart import read_state, relax_warm, set_displacement

    spec = CaseSpec.create(**{**CASE, "G": G_STIFF, "rx": 0.56})
    state, _ = read_state(neighbour)
    ds, model, result = relax_warm(spec, lambda m: set_displacement(m, state), quiet=True)
    assert result.converged and int(ds["n_newton_wasted"]) == 0, result.status
    assert 0 < result.barrier_deferred_steps < len(result.accepted)  # deferred, then on again
    assert model.barrier_active and float(ds.min_orientation) > 0
    assert (ds.history_energy.diff("step") <= 2e-11).all()  # switching it on is no jump in the energy
    cold_ds, _, cold = run_case(spec, quiet=True)
    assert cold.converged and cold.barrier_deferred_steps == 0, cold.status
    assert float(ds.energy_physical) == pytest.approx(float(cold_ds.energy_physical), abs=2e-3)
    assert abs(float(ds.volume_error)) < 1e-12


def test_the_neighbours_moved_mesh_carries_its_deformed_configuration_exactly(neighbour, tmp_path):
    """The optimum's fallback mesh (warmstart.transported_mesh): the neighbour's mesh at r_x = 0.5 µm
    with its contact point moved to 0.56 µm. Started from the neighbour's state (set_transported),
    the deformed mesh is the neighbour's: every interface energy γ_ij |Γ_ij| and the liquid volume
    are the neighbour's to round-off, no cell is folded (the transfer interpolates nothing), the
    substrate keeps its wafer, axis and wall, and the new contact point is at r_x = 0.56 µm in the
    reference. A move that would distort cells by more than TRANSPORT_MAX_AREA_CHANGE is refused."""
    from softdrop.solver.case import CaseSpec
    from softdrop.solver.model import DropletModel, Parameters
    from softdrop.solver.relax import Relaxation, Settings
    from softdrop.solver.mesh import GAMMA_AL, GAMMA_LS
    from softdrop.solver.warmstart import read_state, set_transported, transported_mesh

    spec = CaseSpec.create(**{**CASE, "G": G_STIFF, "rx": 0.56})
    state, _ = read_state(neighbour)
    messages = []
    mesh_data, points, description = transported_mesh(spec, neighbour, state, messages.append)
    assert "contact point moved to r_x = 0.56" in description and "moved by +0.06" in messages[-1]
    model = DropletModel(mesh_data, spec.geometry, Parameters.create(spec.G, spec.tensions))
    set_transported(model, state, points)
    with xr.open_dataset(neighbour) as old:
        parts = model.energy_parts()
        for key in ("as", "al", "ls"):  # the same deformed interfaces
            assert parts[key] == pytest.approx(float(old[f"energy_{key}"]), rel=1e-12, abs=1e-9)
    assert abs(model.liquid_strain()) < 1e-12  # the same deformed liquid, the reference volume exact
    assert Relaxation(model, Settings(quiet=True)).min_orientation(between=True) > 0
    # the reference contact point: where Γ_al meets Γ_ls
    facets = model.facet_tags
    x = model.mesh.geometry.x
    from dolfinx.mesh import entities_to_geometry
    tip = [set(map(tuple, np.round(x[entities_to_geometry(model.mesh, 1, facets.find(m))].reshape(-1, 3)[:, :2], 12)))
           for m in (GAMMA_AL, GAMMA_LS)]
    (r_tip, z_tip), = tip[0] & tip[1]
    assert r_tip == pytest.approx(0.56, abs=1e-12) and z_tip == pytest.approx(CASE["H"], abs=1e-12)
    # too far for the support (0.8 min(r_x, H, L − r_x) = 0.4 µm): refused, with the reason
    far = CaseSpec.create(**{**CASE, "G": G_STIFF, "rx": 0.9})
    assert transported_mesh(far, neighbour, state, messages.append) is None
    assert re.search(r"would (invert a cell|change a cell's area by a factor) .*at most a factor 4", messages[-1])
    # a softening profile is attached to the contact point: the mesh is not moved
    soft = CaseSpec.create(**{**CASE, "G": G_STIFF, "rx": 0.53}, softening="local", softening_s=0.5, softening_w=0.05)
    assert transported_mesh(soft, neighbour, state, messages.append) is None and "softened" in messages[-1]
    # a neighbour whose stored mesh sizes no longer make its mesh (here h_min halved): the regenerated
    # mesh does not hold the state's nodes, and the fallback says so instead of moving a wrong mesh
    import shutil

    import netCDF4

    with xr.open_dataset(neighbour) as old:
        assert old.attrs["mesh_file"] == "none"  # run_case meshed it in memory: transported_mesh meshes again
        h_min = float(old.attrs["mesh_h_min"])
    stale = tmp_path / "stale.nc"
    shutil.copy(neighbour, stale)
    with netCDF4.Dataset(stale, "a") as nc:
        nc.setncattr("mesh_h_min", h_min / 2)
    assert transported_mesh(spec, stale, state, messages.append) is None
    assert "does not hold its state's nodes" in messages[-1]


def test_an_optimum_that_does_not_converge_falls_back_on_its_neighbours_moved_mesh(neighbour, tmp_path):
    """``softdrop relax --fallback-start``: a relaxation at r_x* whose first attempt does not converge
    relaxes again from the grid relaxation nearest to it (softdrop.study.config.Case.optimum_fallback),
    on that relaxation's mesh with its contact point moved to r_x*, and reaches the far-field start's
    stationary state, with the first attempt's iterations reported; a state of another V, H or L is
    refused before any relaxation, and a converged first attempt is returned as it is.

    The start is the neighbour's deformed configuration, fold-free (before, the state taken at the
    same reference points of the r_x* mesh folded the cells of its old ridge, smallest barrier factor
    −1.71, and took 35 Newton iterations with the barrier deferred). Measured: 22 Newton iterations
    against 86 from the far field, to 5.9e-4 fJ below its energy (the neighbour's mesh is another
    mesh of the domain: its sizes are those of r_x = 0.5 µm)."""
    from softdrop.solver.case import CaseSpec, run_case
    from softdrop.solver.fields import write_outputs
    from softdrop.solver.warmstart import relax_with_fallback

    spec = CaseSpec.create(**{**CASE, "G": G_STIFF, "rx": 0.53})
    cold_ds, cold_model, cold = run_case(spec, quiet=True)
    assert cold.converged and cold.barrier_deferred_steps == 0, cold.status  # the far-field start is not folded
    capped = CaseSpec.create(**{**CASE, "G": G_STIFF, "rx": 0.53, "max_steps": 3})

    def first():
        return run_case(capped, quiet=True)  # a far-field start stopped before it converges

    fallback_ds, _, fallback = relax_with_fallback(spec, neighbour, first, quiet=True)  # the state at r_x = 0.5 µm
    assert fallback.converged and int(fallback_ds["warm_start"]) == 1
    assert int(fallback_ds["n_newton_wasted"]) == first()[2].n_newton > 0
    assert "contact point moved to r_x = 0.53" in fallback_ds.attrs["mesh_file"]
    assert fallback.n_newton < cold.n_newton
    assert fallback.barrier_deferred_steps == 0  # the carried start is not folded
    assert float(fallback_ds.min_orientation) > 0
    assert (fallback_ds.history_energy.diff("step") <= 2e-11).all()  # one functional along the flow: no jump
    # the same stationary state up to the difference of two meshes of the same domain (coarse)
    assert float(fallback_ds.energy) == pytest.approx(float(cold_ds.energy), abs=2e-3)
    assert float(fallback_ds.indentation) == pytest.approx(float(cold_ds.indentation), abs=2e-3)
    assert float(fallback_ds.tpcl_r) == pytest.approx(float(cold_ds.tpcl_r), abs=1e-3)  # the contact line of r_x*
    assert abs(float(fallback_ds.volume_error)) < 1e-12
    # a converged first attempt is the result
    same_ds, _, same = relax_with_fallback(spec, neighbour, lambda: (cold_ds, None, cold), quiet=True)
    assert same is cold and same_ds is cold_ds
    # a file without a state loses the fallback, not the relaxation (a study's files from before it stored states)
    plain = tmp_path / "plain.nc"
    write_outputs(cold_ds, plain, cold_model)
    plain_ds, _, plain_result = relax_with_fallback(spec, plain, lambda: (cold_ds, None, cold), quiet=True)
    assert plain_result is cold
    # another volume: refused before the first attempt runs
    with pytest.raises(ValueError, match=r"--fallback-start: .* volume = 0.85738, this case has volume = 0.9"):
        relax_with_fallback(CaseSpec.create(**{**CASE, "G": G_STIFF, "volume": 0.9}), neighbour,
                            lambda: pytest.fail("relaxed before the check"), quiet=True)
