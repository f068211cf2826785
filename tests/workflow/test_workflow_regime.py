"""The regime-map study end to end on its small coarse version (config/regime.yaml, study
``regime_small``): real Snakemake, real solver. The dataset has the map's variables and
dimensions, every case has its own mesh length, and the liquid-like droplet (R/ℓ = 1e-3) has
the apparent angle of the Neumann lens derived here from the tensions, the stiff one (R/ℓ = 10)
an angle between that and Young's.

The soft thin-layer corner the same way (study ``regime_corner_small``): one step of the
continuation in G on H/R = 0.3 converges everywhere with the default orientation barrier,
fold-free, and the softer droplet sinks and squeezes the layer into a film.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import xarray as xr
import yaml

from wfhelpers import REPO, job_counts, snakemake, write_config

pytestmark = pytest.mark.workflow

SET = {"gamma_as": 15.0, "theta_s": 40.0}  # SG186's γ_as, the Neumann construction at ϑ_s = 40°


def neumann_lens_angle(gas, gal, gls):
    """θ_N = 180° − ϑ_a, cos ϑ_a = (γ_ls² − γ_as² − γ_al²)/(2 γ_as γ_al) (law of cosines of the
    force triangle: the air wedge lies between Γ_as and Γ_al, opposite γ_ls)."""
    air = math.degrees(math.acos((gls**2 - gas**2 - gal**2) / (2 * gas * gal)))
    return 180.0 - air


def run_study(tmp_path_factory, name):
    work = tmp_path_factory.mktemp(name)
    cfg = yaml.safe_load((REPO / "config" / "regime.yaml").read_text())
    cfg["run"] = [name]
    cfg["solver"]["max_wall"] = 600
    path = write_config(work, cfg)
    proc = snakemake(work, path, timeout=2400)
    return {"work": work, "run": proc, "ds": xr.open_dataset(work / "results" / name / f"{name}.nc")}


@pytest.fixture(scope="module")
def corner(tmp_path_factory):
    return run_study(tmp_path_factory, "regime_corner_small")


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    return run_study(tmp_path_factory, "regime_small")


def test_regime_dataset_has_the_map_variables(study):
    ds = study["ds"]
    counts = job_counts(study["run"].stdout + study["run"].stderr)
    # 3 cases × 5 r_x; one mesh per (H, ℓ, r_x) — the two G have their own ℓ
    assert counts.get("relax") == 15 and counts.get("optimum") == 3 and counts.get("mesh") == 15, counts
    for dim in ("substrate", "volume", "H", "G", "theta_s", "rx", "s"):
        assert dim in ds.dims
    for name in ("opt_contact_angle", "opt_solid_angle", "opt_liquid_angle", "opt_air_angle", "opt_pressure",
                 "opt_elevation_over_ell", "opt_indentation_over_R", "opt_pressure_R_over_gamma", "R_over_ell",
                 "H_over_R", "ell", "young_angle", "neumann_lens_angle"):
        assert name in ds, name
        assert ds[name].attrs.get("long_name") and ds[name].attrs.get("units"), name
    assert ds["R_over_ell"].attrs["units"] == "1" and ds["young_angle"].attrs["units"] == "degree"
    assert (study["work"] / "results" / "regime_small" / "figures" / "regime.png").stat().st_size > 20_000


def test_liquid_like_end_approaches_the_neumann_lens(study):
    ds = study["ds"].squeeze(["substrate", "volume", "theta_s"])
    soft = ds.sel(H=5.0, G=0.0188)
    stiff = ds.sel(H=5.0, G=188.0)
    gas, gal, gls = (float(soft[k].max()) for k in ("gamma_as", "gamma_al", "gamma_ls"))
    assert gas == pytest.approx(SET["gamma_as"])
    lens = neumann_lens_angle(gas, gal, gls)
    young = math.degrees(math.acos((gas - gls) / gal))
    assert lens == pytest.approx(8.2433, abs=1e-3) and young == pytest.approx(53.434, abs=1e-3)
    assert float(soft["neumann_lens_angle"]) == pytest.approx(lens, abs=1e-9)
    assert float(soft["R_over_ell"]) == pytest.approx(0.0188 / gal, rel=1e-5)  # R = 1 µm
    for case in (soft, stiff):
        assert str(case["fit_status"].values) == "ok", str(case["fit_message"].values)
        assert float(case["opt_converged"]) == 1
    theta_soft, theta_stiff = float(soft["opt_contact_angle"]), float(stiff["opt_contact_angle"])
    # coarse, R/ℓ = 1e-3: measured 8.52° (docs/regime-map.md); the correction is O(R/ℓ) plus the mesh's
    assert abs(theta_soft - lens) < 1.0, (theta_soft, lens)
    assert lens < theta_stiff < young and young - theta_stiff < 5.0, theta_stiff
    # the liquid-like droplet's lower cap dips about its Neumann depth, the stiff one barely
    assert float(soft["opt_indentation_over_R"]) > 0.8 and float(stiff["opt_indentation_over_R"]) < 0.1
    assert float(soft["opt_elevation_over_ell"]) < 1e-3 < float(stiff["opt_elevation_over_ell"])
    # the thinner layer at the same R/ℓ is in the H/R panel's series
    assert np.isfinite(float(ds.sel(H=1.0, G=188.0)["opt_contact_angle"]))


def test_the_thin_layer_corner_converges_down_the_continuation_and_squeezes_the_layer(corner):
    """Hybrid set, H/R = 0.3, R/ℓ = 0.1 (far field) then 0.032 (warm from it), coarse. Without the
    orientation barrier this corner creeps to max_steps or folds (docs/numerics.md, "The soft
    thin-layer corner"); with it every relaxation converges to a fold-free state. The softer droplet
    sits lower, on a smaller base, at a smaller angle, on a film under a tenth of the layer."""
    ds = corner["ds"].squeeze(["substrate", "volume", "theta_s", "H"])
    counts = job_counts(corner["run"].stdout + corner["run"].stderr)
    assert counts.get("relax") == 12 and counts.get("optimum") == 2, counts
    stiff, soft = ds.sel(G=1.88), ds.sel(G=0.594508)
    assert float(soft["R_over_ell"]) == pytest.approx(10**-1.5, rel=1e-5)
    assert (stiff["warm_start"].values == 0).all() and (soft["warm_start"].values == 1).all()
    assert (ds["converged"].values == 1).all() and (ds["min_orientation"].values > 0).all()
    assert (ds["energy_barrier"].values < 1e-2).all()  # fJ, against ≈ 170 fJ of energy: measured ≤ 8.8e-4
    for case in (stiff, soft):
        assert str(case["fit_status"].values) == "ok", str(case["fit_message"].values)
        assert float(case["opt_converged"]) == 1 and float(case["opt_min_orientation"]) > 0
    # measured at coarse: r_x* 0.477 -> 0.308 R, θ_app 39.38 -> 33.13°, ind/R 0.243 -> 0.307; study
    # regime_corner at default: 0.491 -> 0.309 R, 40.76 -> 35.39°, 0.227 -> 0.278 (docs/regime-map.md)
    assert float(soft["opt_rx"]) < float(stiff["opt_rx"]) - 0.1
    assert float(soft["opt_contact_angle"]) < float(stiff["opt_contact_angle"]) - 3.0
    for case, theta_default in ((stiff, 40.76), (soft, 35.39)):
        assert abs(float(case["opt_contact_angle"]) - theta_default) < 3.0
    H = float(ds["H"])  # µm (squeezed to a scalar coordinate)
    film_stiff, film_soft = (float(case["opt_far_field_z"] - case["opt_indentation"]) for case in (stiff, soft))
    # the liquid–substrate interface on the axis above the wafer (z = 0), measured 68 and 19 nm
    assert 0 < film_soft < 0.1 * H < film_stiff
