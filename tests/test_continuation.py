"""Continuation in G (``softdrop relax --save-state`` / ``--warm-start``, softdrop.solver.warmstart).

A relaxation's state is written as a serial P2 field (nodes, displacement, cells) and read onto
another mesh of the same reference geometry: the transfer must reproduce every P2 field of the
old mesh exactly (a quadratic field, also at new boundary nodes outside the old polygon), and a
relaxation started from its stiffer neighbour's stationary state must reach the stationary state
of the relaxation from the far-field start. Coarse meshes; the MPI gather is tested in
tests/test_parallel.py.
"""

from __future__ import annotations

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
    """Carried from r_x = 0.5 to 0.56 µm, the fallback's start is folded at the barrier's points and
    flows without the barrier (Relaxation.barrier_deferred_at_start); once every barrier point is at
    q ≥ ε the barrier comes back on, adding no energy, and the relaxation ends with it on in the
    far-field start's stationary state. Measured: on after 13 of 35 steps, converged in 35 Newton
    iterations; the far-field start takes 87."""
    from softdrop.solver.case import CaseSpec, run_case
    from softdrop.solver.warmstart import relax_with_fallback

    spec = CaseSpec.create(**{**CASE, "G": G_STIFF, "rx": 0.56})
    capped = CaseSpec.create(**{**CASE, "G": G_STIFF, "rx": 0.56, "max_steps": 1})
    ds, model, result = relax_with_fallback(spec, neighbour, lambda: run_case(capped, quiet=True), quiet=True)
    assert result.converged, result.status
    assert 0 < result.barrier_deferred_steps < len(result.accepted)  # deferred, then on again
    assert model.barrier_active and float(ds.min_orientation) > 0
    assert (ds.history_energy.diff("step") <= 2e-11).all()  # switching it on is no jump in the energy
    cold_ds, _, cold = run_case(spec, quiet=True)
    assert cold.converged and cold.barrier_deferred_steps == 0, cold.status
    assert float(ds.energy_physical) == pytest.approx(float(cold_ds.energy_physical), abs=2e-3)
    assert abs(float(ds.volume_error)) < 1e-12


def test_an_optimum_that_does_not_converge_falls_back_on_the_grid_point_below(neighbour, tmp_path):
    """``softdrop relax --fallback-start``: a relaxation at r_x* whose first attempt does not converge
    relaxes again from the grid relaxation at the largest r_x below it (the old ridge then lies under
    the new liquid, softdrop.study.config.Case.optimum_fallback) and reaches the far-field start's
    stationary state, with the first attempt's iterations reported; a state of another V, H or L is
    refused before any relaxation, and a converged first attempt is returned as it is.

    The carried state folds cells near its old ridge (measured: smallest barrier factor −1.71). With
    the orientation barrier (the default) such a start flows without the barrier until every barrier
    point is at q ≥ ε, where switching it on adds no energy (Relaxation.barrier_deferred_at_start);
    before, the barrier's quadratic continuation took that start to a pressure of 9.75e4 kPa and
    failed. Measured: converged in 34 Newton iterations, the barrier deferred to the end (the
    stationary state has a point at q = 0.0997), 3.5e-5 fJ from the far-field start's state (86)."""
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
    assert fallback.n_newton < cold.n_newton  # measured: 34 against 86 from the far field
    assert fallback.barrier_deferred_steps > 0  # the carried start was folded at the barrier's points
    assert float(fallback_ds.min_orientation) > 0  # the flow unfolded it
    assert (fallback_ds.history_energy.diff("step") <= 2e-11).all()  # one functional along the flow: no jump
    # the same stationary state (measured: to 3.5e-5 fJ; the tolerance admits a neighbouring discrete state,
    # 4.9e-4 fJ apart in the continuation test above)
    assert float(fallback_ds.energy) == pytest.approx(float(cold_ds.energy), abs=2e-3)
    assert float(fallback_ds.indentation) == pytest.approx(float(cold_ds.indentation), abs=2e-3)
    # the contact line of r_x*, not of the carried 0.5 µm (measured: 8.6e-5 µm apart, since the far-field
    # state ends with the barrier on and this one with it still deferred)
    assert float(fallback_ds.tpcl_r) == pytest.approx(float(cold_ds.tpcl_r), abs=1e-3)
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
