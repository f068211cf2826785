"""Known limits across the elastocapillary regime map (coarse meshes, seconds each).

R/ℓ (ℓ = γ_al/G) runs from the rigid limit (R/ℓ → ∞: a spherical cap at Young's angle, pressure
2γ_al/R) to the liquid-like substrate (R/ℓ → 0: the substrate behaves as a liquid bath with
tension γ_as, and the droplet becomes a floating Neumann lens). The lens angles are derived here
from the tensions alone: on a flat bath the contact line balances γ_as against the liquid's two
interfaces, which leave the bath plane at α (air–liquid, above) and β (liquid–substrate, below):

    γ_as = γ_al cos α + γ_ls cos β,   γ_al sin α = γ_ls sin β,

i.e. the force triangle: cos α = (γ_as² + γ_al² − γ_ls²)/(2γ_as γ_al) and
cos β = (γ_as² + γ_ls² − γ_al²)/(2γ_as γ_ls). Both caps carry the one liquid pressure,
p = 2γ_al/R_al = 2γ_ls/R_ls. For the hybrid set γ_al = γ_as + γ_ls the triangle is degenerate
(α = 0, β = 180°): covering the liquid with substrate costs nothing, so the liquid-like substrate
engulfs the droplet into a sphere of the same volume whose pressure is 2γ_ls/R_sphere.
"""

from __future__ import annotations

import math

import dolfinx_solver  # noqa: F401  (must precede dolfinx and petsc4py)
import numpy as np
import pytest
from mpi4py import MPI

from softdrop.core import materials
from softdrop.core.geometry import cap_volume
from softdrop.solver.case import CaseSpec, run_case
from softdrop.solver.mesh import FAR_FIELD_ELEMENTS_PER_H
from softdrop.solver.observables import fit_axisymmetric_arc


def map_case(r_over_ell: float, h_over_r: float, theta_s: float, R: float = 1.0, **kw) -> CaseSpec:
    """The rigid cap of base radius R at the set's Young angle, G = (R/ℓ) γ_al/R, H = (H/R) R."""
    tensions = materials.case_tensions("SG186", theta_s)
    volume = cap_volume(R, R * math.tan(math.radians(tensions.young_angle) / 2))
    G = r_over_ell * tensions.gamma_al / R
    return CaseSpec.create("SG186", volume, R, G=G, H=h_over_r * R, theta_s=theta_s, resolution="coarse", **kw)


def relax(spec):
    ds, model, result = run_case(spec, comm=MPI.COMM_SELF, quiet=True)
    assert result.converged, result.status
    return ds, model, result


def lens_angles(t: materials.Tensions) -> tuple[float, float]:
    """(α, β) in degrees of a Neumann lens on a liquid bath of tension γ_as."""
    a, l, s = t.gamma_as, t.gamma_al, t.gamma_ls
    alpha = math.acos((a * a + l * l - s * s) / (2 * a * l))
    beta = math.acos((a * a + s * s - l * l) / (2 * a * s))
    return math.degrees(alpha), math.degrees(beta)


def lower_cap(ds) -> tuple[float, float]:
    """(angle below the far-field plane, radius) of the circle fitted to the deformed Γ_ls,
    without the nodes within 10 % of r_TPCL of the contact line (as for the apparent angle)."""
    r, z = ds.ls_r.values, ds.ls_z.values
    keep = np.hypot(r - float(ds.tpcl_r), z - float(ds.tpcl_z)) > 0.1 * float(ds.tpcl_r)
    zc, radius, _ = fit_axisymmetric_arc(r[keep], z[keep])
    cos_beta = np.clip((zc - float(ds.far_field_z)) / radius, -1, 1)
    return math.degrees(math.acos(cos_beta)), radius


def test_rigid_substrate_pressure_is_laplace():
    """G → ∞ (R/ℓ ≈ 1.3e5): the multiplier of the volume constraint is the Laplace pressure
    2γ_al/R of the cap, R both from the fitted arc and from the rigid cap of (V, r_x)."""
    from softdrop.core.geometry import cap_curvature_radius

    spec = map_case(1.3e5, 2.8, 0.0, R=2.5)
    ds, _, _ = relax(spec)
    gamma = spec.tensions.gamma_al
    # measured (coarse): 4.5e-9 against the fitted arc, −2.4e-5 against the rigid cap (the
    # substrate still deforms by ~ℓ, which moves the contact line by ~1e-5 R)
    assert float(ds.pressure) == pytest.approx(2 * gamma / float(ds.arc_radius), rel=3e-8)
    assert float(ds.pressure) == pytest.approx(2 * gamma / cap_curvature_radius(spec.geometry.volume, 2.5), rel=1e-4)


@pytest.fixture(scope="module")
def neumann_lenses():
    """The ϑ_s = 40° set at R/ℓ = 0.1 and 1e-3 on a thick layer (H = 2R)."""
    return {r: relax(map_case(r, 2.0, 40.0)) for r in (0.1, 1e-3)}


def test_neumann_lens_on_liquid_like_substrate(neumann_lenses):
    """R/ℓ → 0: the apparent angle and the lower interface's angle approach the lens angles α, β
    of the tensions, and both caps carry the one pressure, p = 2γ_al/R_al = 2γ_ls/R_ls."""
    ds = neumann_lenses[1e-3][0]  # the case parameters are scalar coordinates of the output
    tensions = materials.Tensions(float(ds.gamma_as), float(ds.gamma_al), float(ds.gamma_ls))
    alpha, beta = lens_angles(tensions)  # 8.24°, 140.0° for the 40° set
    errors = {}
    for r_over_ell, (ds, _, _) in neumann_lenses.items():
        beta_h, radius_ls = lower_cap(ds)
        errors[r_over_ell] = (float(ds.contact_angle) - alpha, beta_h - beta)
        if r_over_ell == 1e-3:
            p = float(ds.pressure)
            # measured (coarse): −2.5e-5 (the upper cap is a sphere to the fit's accuracy) and
            # +4.5e-3 (the lower cap is fitted on the elastically disturbed substrate side)
            assert p * float(ds.arc_radius) / (2 * tensions.gamma_al) == pytest.approx(1, abs=1e-4)
            assert p * radius_ls / (2 * tensions.gamma_ls) == pytest.approx(1, abs=0.015)
    print(f"\nlens angles alpha = {alpha:.2f}, beta = {beta:.2f}; (dalpha, dbeta) by R/l: {errors}")
    # measured (coarse): R/ℓ = 0.1: (+13.1°, −52.2°); R/ℓ = 1e-3: (+0.48°, −1.72°)
    far, near = errors[0.1], errors[1e-3]
    assert abs(near[0]) < 1.0 and abs(near[1]) < 3.0
    assert abs(near[0]) < 0.1 * abs(far[0]) and abs(near[1]) < 0.2 * abs(far[1])


def test_hybrid_droplet_is_engulfed_by_liquid_like_substrate():
    """Degenerate hybrid triangle (α = 0, β = 180°): at R/ℓ = 1e-3 the substrate engulfs the
    droplet into a sphere of the droplet's volume, R_s = (3V/4π)^(1/3): pressure 2γ_ls/R_s,
    indentation ≈ 2R_s, a nearly flat air–liquid cap; and its volume is exact."""
    spec = map_case(1e-3, 2.0, 0.0)
    ds, _, _ = relax(spec)
    radius = (3 * spec.geometry.volume / (4 * math.pi)) ** (1 / 3)
    t = spec.tensions
    # measured (coarse): pressure +0.44 %, indentation −2.3 %, apparent angle 3.9°
    assert float(ds.pressure) == pytest.approx(2 * t.gamma_ls / radius, rel=0.015)
    assert float(ds.indentation) == pytest.approx(2 * radius, rel=0.07)
    assert float(ds.contact_angle) < 6.0
    # exact volume on a substrate 1000 times softer than the Laplace pressure (measured 2.5e-15)
    assert abs(float(ds.volume_error)) <= 1e-12


def test_domain_and_mesh_defaults_follow_a_droplet_wider_than_the_layer():
    """r_x = 1 µm on a layer H = 0.1 µm (r_x > 3H): the default L is 3 r_x (the wall stands a
    few H beyond the contact line, not inside the droplet) and the far field keeps
    FAR_FIELD_ELEMENTS_PER_H elements across the layer; the relaxation converges."""
    spec = map_case(1.0, 0.1, 0.0)
    assert spec.geometry.L == pytest.approx(3.0)
    assert spec.resolution.h_far == pytest.approx(0.1 / FAR_FIELD_ELEMENTS_PER_H)
    ds, _, _ = relax(spec)
    assert 0 < float(ds.tpcl_elevation) < 0.1 and abs(float(ds.volume_error)) <= 1e-12


def test_bad_regime_input_is_refused_before_any_work():
    with pytest.raises(ValueError, match="R/ℓ"):
        map_case(1e-4, 1.0, 0.0)  # softer than the solver is validated for
    with pytest.raises(ValueError, match="L"):
        CaseSpec.create("SG186", 0.85, 1.0, L=0.9)  # the wall inside the droplet


def test_stiff_start_carries_a_droplet_whose_pressure_exceeds_K_to_the_physical_lens():
    """Neumann set at R/ℓ = 1e-3 on r_x = R/2: the cap's initial pressure (59.7 kPa) is three times
    the substrate's K = 1000 G = 18.8 kPa, which crushed the contact line's cells before the
    substrate could flow (`failed`, folded elements). The stiff start (softdrop.solver.relax,
    STIFF_START_PRESSURE) stiffens J − λ until p < K; the state it ends in is stationary for the
    physical energy (a new relaxation from it changes nothing) and is the Neumann lens."""
    from softdrop.solver.relax import Relaxation, Settings

    lens = map_case(1e-3, 5.0, 40.0)  # R = 1 µm; the same droplet pinned on r_x = R/2:
    spec = CaseSpec.create("SG186", lens.geometry.volume, 0.5, G=lens.G, H=5.0, theta_s=40.0, resolution="coarse")
    ds, model, result = relax(spec)
    K = model.params.K
    assert result.stiff_start_steps > 0 and model.initial_pressure() > 3 * K
    assert float(model.bulk_stiffening.value) == 0.0
    assert 0 < result.pressure < K
    energies = [h.energy for h in result.accepted]
    assert all(b <= a + 1e-9 for a, b in zip(energies, energies[1:]))  # dropping ΔK ≥ 0 never raises it
    assert abs(float(ds.volume_error)) <= 1e-12
    alpha, _ = lens_angles(spec.tensions)  # 8.24°
    assert float(ds.contact_angle) == pytest.approx(alpha, abs=0.5)  # measured (coarse): 8.52°
    # measured (coarse): pR/γ_al = 0.752 against the lens's 0.749 (docs/regime-map.md)
    assert float(ds.pressure) * 1.0 / spec.tensions.gamma_al == pytest.approx(0.749, abs=0.01)
    again = Relaxation(model, Settings(quiet=True, max_steps=20, stiff_start=False)).run()
    assert again.converged, again.status
    assert again.history[-1].energy == pytest.approx(result.history[-1].energy, abs=1e-8)
    # τ grows from its start to tau_stationary in ≈ 10 steps, none of which finds energy to release
    assert max(abs(h.energy_change) for h in again.accepted[1:]) <= 1e-8


def test_a_run_that_ends_during_the_stiff_start_reports_its_physical_energy():
    """Capped at 3 steps the lens run above ends while ΔK > 0: its status says so, and its energy is
    the physical energy of its state (the stiffening, which it would have added, is measurable there)."""
    lens = map_case(1e-3, 5.0, 40.0)
    spec = CaseSpec.create("SG186", lens.geometry.volume, 0.5, G=lens.G, H=5.0, theta_s=40.0, resolution="coarse",
                           max_steps=3)
    ds, model, result = run_case(spec, comm=MPI.COMM_SELF, quiet=True)
    assert not result.converged and ds.attrs["status"].startswith("max_steps")
    assert "during the stiff start" in result.status and result.stiff_start_steps >= 1
    assert float(model.bulk_stiffening.value) == 0.0
    physical = model.energy_parts()["volumetric"]
    assert float(ds.energy_volumetric) == pytest.approx(physical, rel=1e-12)
    model.bulk_stiffening.value = 10 * model.initial_pressure() - model.params.K
    assert model.energy_parts()["volumetric"] > physical + 1e-6  # what a report without the reset would add
    model.bulk_stiffening.value = 0.0


def test_stiff_start_term_vanishes_with_its_stress_in_the_far_field_state():
    """ΔK/2 (J − λ)² changes neither the energy nor the gradient of the far-field state (so the
    substrate away from the droplet is not driven by it), and stiffens any other state."""
    from softdrop.solver.mesh import create_mesh
    from softdrop.solver.model import DropletModel, Parameters
    from softdrop.solver.relax import Relaxation, Settings

    spec = map_case(1e-3, 5.0, 40.0)
    model = DropletModel(create_mesh(MPI.COMM_SELF, spec.geometry, spec.resolution), spec.geometry,
                         Parameters.create(spec.G, spec.tensions))
    relaxation = Relaxation(model, Settings(quiet=True))
    model.set_initial_guess()

    def state():
        return model.relative_energy(), relaxation.assemble_gradient().copy()

    energy, gradient = state()
    model.bulk_stiffening.value = 1e4  # kPa, 500 K
    energy_stiff, gradient_stiff = state()
    assert energy_stiff == pytest.approx(energy, abs=1e-12)
    gradient_stiff.axpy(-1.0, gradient)
    assert gradient_stiff.norm() <= 1e-12 * max(gradient.norm(), 1.0)
    model.u.interpolate(lambda x: np.vstack([0.01 * x[0] * x[1], 0.02 * x[1] ** 2]))  # not the far field
    stiffened = model.relative_energy()
    model.bulk_stiffening.value = 0.0
    assert stiffened > model.relative_energy() + 1e-6
