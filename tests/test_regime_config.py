"""config/regime.yaml is what docs/regime-map.md says: per tension set at least 25 R/ℓ over six
decades at one H/R, an H/R sweep 0.05 … 20 outside the soft thin-layer corner, and no r_x that the
solver refuses (r_x/ℓ below the validated range) or meshes for the wrong ℓ."""

from __future__ import annotations

import math
from pathlib import Path

import yaml

from softdrop.core.materials import case_tensions
from softdrop.core.materials import R_OVER_ELL_RANGE
from softdrop.study import config as sd

REPO = Path(__file__).resolve().parents[1]


def test_regime_config_covers_the_map():
    from test_study import validate

    cfg = yaml.safe_load((REPO / "config" / "regime.yaml").read_text())
    studies = validate({**cfg, "run": ["regime", "regime_small"]})
    st = studies["regime"]
    assert "regime" in st.spec["figures"] and st.spec.get("optimise", True)
    by_set: dict = {}
    for c in st.cases:
        t = case_tensions("SG186", float(c.values["theta_s"]))
        ell = t.gamma_al / float(c.values["G"])
        R = c.cap_radius
        assert abs(R - 1.0) < 1e-6  # V = 0.85738 µm³ is the rigid cap of R = 1 µm
        for rx in c.rx:  # nothing the solver refuses before any work
            assert R_OVER_ELL_RANGE[0] <= float(rx) / ell <= R_OVER_ELL_RANGE[1], (c.stem, rx)
        # meshed for its own ℓ (the substrate's nominal ℓ only at G = 224 kPa, hybrid, which is not swept)
        assert c.lambda_c == f"{ell:.6g}"
        by_set.setdefault(c.values["theta_s"], []).append((round(float(c.values["H"]) / R, 6), R / ell))
    assert set(by_set) == {"0", "40"}
    for pts in by_set.values():
        main = sorted(rl for hr, rl in pts if hr == 5.0)
        assert len(main) >= 25 and math.log10(main[-1] / main[0]) >= 6 - 1e-9
        hr = sorted({h for h, rl in pts})
        assert hr[0] <= 0.05 and hr[-1] >= 20
        # the soft thin-layer corner (R/ℓ ≤ 1e-2, H/R ≤ 0.3) does not converge: not in the study
        assert not [(h, rl) for h, rl in pts if h <= 0.3 and rl <= 1.1e-2]
    small = studies["regime_small"]
    assert small.spec["resolution"] == "coarse" and len(small.cases) == 3
    assert sd.check_config(cfg).keys() == {"regime"}  # `run` of the file: the full study


def test_the_thin_layer_corner_study_reaches_below_its_optimum_with_a_cap_it_converges_under():
    """regime_corner_thin: the H/R = 0.05 half of regime_corner with the r_x grid down to 0.3 R (the
    optimum lies at or below 0.5 R for R/ℓ ≤ 0.01) and a cap of 2000 steps (its slowest relaxations
    take 445–1825 Newton iterations), on the same L = 3 R, so its energies compare with regime_corner's
    (docs/numerics.md, "The corner's max_steps failures creep to convergence")."""
    from test_study import validate

    cfg = yaml.safe_load((REPO / "config" / "regime.yaml").read_text())
    studies = validate({**cfg, "run": ["regime_corner", "regime_corner_thin"]})
    thin, corner = studies["regime_corner_thin"], studies["regime_corner"]
    assert "--max-steps 2000" in sd.relax_args(cfg, thin.spec)
    assert "--max-steps 400" in sd.relax_args(cfg, corner.spec)
    assert thin.spec["continuation"] == "G"
    thin_cases = {c.stem: c for c in thin.cases}
    thin_layer = [c for c in corner.cases if float(c.values["H"]) == 0.05]
    assert {c.stem for c in thin_layer} == set(thin_cases) and len(thin_cases) == 18
    for c in thin_layer:
        t = thin_cases[c.stem]
        R = t.cap_radius
        assert min(float(rx) for rx in t.rx) / R < 0.31 and max(float(rx) for rx in t.rx) / R > 0.99
        assert set(c.rx) < set(t.rx)  # every regime_corner r_x is on the new grid
        assert t.mesh_stem(t.rx[0]).split("_L")[1].split("_")[0] == c.mesh_stem(c.rx[0]).split("_L")[1].split("_")[0]
        ell = case_tensions("SG186", float(t.values["theta_s"])).gamma_al / float(t.values["G"])
        for rx in t.rx:
            assert R_OVER_ELL_RANGE[0] <= float(rx) / ell <= R_OVER_ELL_RANGE[1], (t.stem, rx)
