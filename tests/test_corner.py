"""The soft thin-layer corner of the regime map (R/ℓ ≤ 1e-2, H/R ≤ 0.3): what the solver says
there. At R/ℓ = 1e-3 on a layer H = 0.3 R the droplet's Laplace pressure exceeds the substrate's
K = 1000 G, which K/2 (J − 1)² cannot carry (its largest restoring pressure is K, at J = 0): the
confined layer must carry the rest by shear. Without the orientation barrier
(``--no-orientation-barrier``) the relaxation does not converge there and must say so honestly —
not converged, the cause named, the volume still exact — and the pressure cause must go away when
K is raised (docs/numerics.md, "The soft thin-layer corner"). With the orientation barrier (the
default, softdrop.solver.model), which refuses the folds between the quadrature points that the
squeezed film's cells make on these meshes, the corner converges to fold-free states
(docs/numerics.md, "The orientation barrier")."""

from __future__ import annotations

import dataclasses
import math

import dolfinx_solver  # noqa: F401  (must precede dolfinx and petsc4py)
import pytest
from mpi4py import MPI

from softdrop.core import materials
from softdrop.core.geometry import cap_volume
from softdrop.solver.case import CaseSpec, run_case


def corner_case(**kw) -> CaseSpec:
    """R = 1 µm rigid cap at Young's angle (SG186, hybrid), R/ℓ = 1e-3, H = 0.3 R, coarse."""
    t = materials.case_tensions("SG186", 0.0)
    volume = cap_volume(1.0, math.tan(math.radians(t.young_angle) / 2))
    return CaseSpec.create("SG186", volume, 1.0, G=1e-3 * t.gamma_al, H=0.3, resolution="coarse", **kw)


def test_without_the_barrier_the_crushed_thin_layer_is_reported_not_converged_with_its_cause():
    """Without the orientation barrier: the stiff start (softdrop.solver.relax) carries the droplet past the cap's pressure
    (30 kPa > K = 18.8 kPa) until p < K, but the squeezed layer then folds (measured, coarse:
    p = 15.2 kPa, 67 stiff steps, 117 Newton iterations): the status names the fold, and the
    liquid's boundary crossing itself exactly when it did (it did before the step-control ceiling
    after a poor step, docs/numerics.md; now its harmonic interior keeps det F = 0.16)."""
    spec = corner_case(orientation_barrier=False)
    ds, model, result = run_case(spec, comm=MPI.COMM_SELF, quiet=True)
    assert not result.converged
    assert model.initial_pressure() > model.params.K and result.stiff_start_steps > 0
    assert "folded substrate element" in result.status
    assert ("liquid's boundary folds or crosses the axis" in result.status) == (result.liquid_min_jacobian < 0)
    assert ds.attrs["status"] == result.status
    assert abs(float(ds.volume_error)) <= 1e-12  # every accepted state keeps the exact volume


def test_the_pressure_cause_goes_away_with_a_stiffer_substrate():
    """K = 100·(2γ_al/R): the pressure is far below K. The run is short-capped (the corner does
    not converge either way, docs/numerics.md); its status must not blame K."""
    spec = corner_case(max_steps=20, orientation_barrier=False)
    spec = dataclasses.replace(spec, K=200 * spec.tensions.gamma_al)
    _, model, result = run_case(spec, comm=MPI.COMM_SELF, quiet=True)
    assert result.pressure < 0.1 * model.params.K
    assert "bulk modulus" not in result.status



def test_without_the_stiff_start_the_pressure_is_named_as_the_cause():
    """Without the barrier: the flow from the cap without the stiff start crushes the layer while p > K (measured,
    coarse: p = 19.7 kPa against K = 18.8 kPa after 64 Newton iterations); the status says so."""
    spec = corner_case(stiff_start=False, orientation_barrier=False)
    _, model, result = run_case(spec, comm=MPI.COMM_SELF, quiet=True)
    assert not result.converged and result.stiff_start_steps == 0
    assert result.pressure > model.params.K
    assert "exceeds the substrate's bulk modulus" in result.status and "--K" in result.status


def test_with_the_orientation_barrier_the_crushed_layer_converges_fold_free():
    """The same case with the orientation barrier (the default): the stiff start carries the droplet until that
    flow is stationary, and the relaxation converges to a fold-free state (measured: 182 Newton
    iterations, 149 stiff steps, min_orientation 0.021) in which the droplet has squeezed the layer
    on the axis from 0.3 µm to 7 nm (indentation 0.293 µm) at p = 18.82 kPa ≈ K: the confined film
    carries the rest by shear (smallest det F at the quadrature points 0.43)."""
    spec = corner_case()
    ds, model, result = run_case(spec, comm=MPI.COMM_SELF, quiet=True)
    assert result.converged, result.status
    assert model.initial_pressure() > model.params.K and result.stiff_start_steps > 0
    assert float(ds.indentation) < spec.geometry.H  # a film stays between the droplet and the wafer
    assert float(ds.min_orientation) > 0  # not even folded between the quadrature points
    assert abs(float(ds.volume_error)) <= 1e-12
    barrier = float(ds.energy_barrier)
    assert 0 <= barrier < 1e-4 * abs(float(ds.energy_physical))
    assert float(ds.energy_physical) == pytest.approx(float(ds.energy) - float(ds.energy_mesh) - barrier, abs=1e-9)


def test_with_the_orientation_barrier_the_squeezed_layer_converges_fold_free():
    """R/ℓ = 1e-2, H = 0.3 R (coarse, hybrid): p < K throughout, but the layer under the droplet
    is squeezed into a film. Measured without the barrier: `max_steps` (400) with a cell folded
    between its quadrature points (min_orientation −15.3, and the status names the option); with it: converged, 107 Newton
    iterations, min_orientation 0.049, energy_barrier 0.0078 fJ. On the axis the film is 0.010 H thick
    and stretched equibiaxially by 8.4 = 0.82 (p/G)^½: an incompressible neo-Hookean film that carries
    p with no radial stress has σ_zz = G (λ⁻⁴ − λ²) = −p, λ ≈ (p/G)^½ (at `default` 0.023 H and 0.82;
    docs/numerics.md, "The film on the axis")."""
    t = materials.case_tensions("SG186", 0.0)
    volume = cap_volume(1.0, math.tan(math.radians(t.young_angle) / 2))
    case = dict(G=1e-2 * t.gamma_al, H=0.3, resolution="coarse", max_steps=400)
    without_ds, _, without = run_case(CaseSpec.create("SG186", volume, 1.0, **case, orientation_barrier=False),
                                      comm=MPI.COMM_SELF, quiet=True)
    assert not (without.converged and float(without_ds.min_orientation) > 0)
    if not without.converged and float(without_ds.min_orientation) <= 0:  # the status names the option
        assert "folded between its quadrature points" in without.status and "orientation barrier" in without.status
    ds, _, result = run_case(CaseSpec.create("SG186", volume, 1.0, **case), comm=MPI.COMM_SELF, quiet=True)  # the default
    assert result.converged, result.status
    assert float(ds.min_orientation) > 0
    assert abs(float(ds.volume_error)) <= 1e-12
    assert 0 <= float(ds.energy_barrier) < 0.1  # fJ, against a stationary energy of 447 fJ
    film = float(ds.far_field_z - ds.indentation)  # the liquid–substrate interface on the axis above the wafer
    assert 0 < film < 0.05 * float(ds.H)  # a film between the droplet and the wafer
    axis = int(abs(ds.ls_R0.values).argmin())
    stretch = math.sqrt(float(ds.ls_stretch[axis]))  # that interface's radial = hoop stretch on the axis
    assert 0.6 < stretch / math.sqrt(float(ds.pressure) / float(ds.G)) < 1.2
    # the energy with the barrier never increases along the accepted states (the acceptance rule's round-off)
    assert (ds.history_energy.diff("step") <= 2e-11).all()
    assert ds.attrs["orientation_barrier"] == 1 and without_ds.attrs["orientation_barrier"] == 0  # provenance
