"""Study configuration: schema (with defaults), semantic checks naming the key, case expansion."""

from __future__ import annotations

import copy
from pathlib import Path

import pytest

from softdrop.core.registry import fmt
from softdrop.study import config as sd
from softdrop.study.schema import schema_error

REPO = Path(__file__).resolve().parents[1]
SCHEMA = REPO / "workflow" / "schemas" / "config.schema.yaml"

BASE = {"studies": {"s": {"substrate": ["SG186"], "volume": [0.85], "rx": {"span": 0.1, "points": 7}}}}


def validate(config):
    """What the Snakefile does: snakemake.utils.validate (defaults), then softdrop.study.check_config."""
    from snakemake.exceptions import WorkflowError
    from snakemake.utils import validate as sm_validate

    try:
        sm_validate(config, str(SCHEMA))
    except WorkflowError as err:
        raise schema_error(err.__context__) from None
    return sd.check_config(config)


def with_(path, value, base=BASE):
    cfg = copy.deepcopy(base)
    node = cfg
    keys = path.split(".")
    for k in keys[:-1]:
        node = node.setdefault(k, {})
    node[keys[-1]] = value
    return cfg


def test_defaults_are_filled_in():
    cfg = copy.deepcopy(BASE)
    studies = validate(cfg)
    assert cfg["results"] == "results" and cfg["resolution"] == "coarse"
    assert cfg["fit"] == {"degree": 4, "min_points": 5, "max_condition": 1e6, "max_relative_residual": 0.05}
    assert cfg["mpi"] == {"launcher": "mpiexec", "tasks": 1}
    # parameters left out take the registry's defaults: the substrate's G (relative 1) and H, ϑ_s = 0
    (case,) = studies["s"].cases
    assert dict(case.values) == {"substrate": "SG186", "volume": "0.85", "H": "7", "G": "224", "theta_s": "0"}
    assert case.stem == "SG186/V0.85_H7_G224_ts0" and len(case.rx) == 7
    assert studies["s"].dims == ("substrate", "volume", "H", "G", "theta_s")
    assert studies["s"].kinds == {"substrate": "absolute", "volume": "absolute", "H": "absolute", "G": "relative",
                                  "theta_s": "absolute", "rx": "relative"}


@pytest.mark.parametrize(
    "path, value, key",
    [
        ("studies.s.volume", [-0.85], "studies.s.volume[0]"),
        ("studies.s.volume", [0], "studies.s.volume[0]"),
        ("studies.s.volume", ["big"], "studies.s.volume[0]"),
        ("studies.s.volume", 0.85, "studies.s.volume"),
        ("studies.s.G", [0], "studies.s.G[0]"),
        ("studies.s.G", {"relative": [-1]}, "studies.s.G.relative[0]"),
        ("studies.s.H", [0.0], "studies.s.H[0]"),
        ("studies.s.theta_s", [180], "studies.s.theta_s[0]"),
        ("studies.s.rx", [1.0, -0.5], "studies.s.rx[1]"),
        ("studies.s.rx", {"span": 1.5, "points": 7}, "studies.s.rx.span"),
        ("studies.s.substrate", ["SG999"], "studies.s.substrate"),
        ("studies.s.colour", "red", "studies.s.colour"),
        ("colour", "red", "colour"),
        ("fit.degree", 1, "fit.degree"),
        ("failures", "ignore", "failures"),
        ("studies.s.resolution", "ultra", "studies.s.resolution"),
        ("studies.s.figures", ["compare_G"], "studies.s.figures"),
        ("studies.s.figures", ["pie_chart"], "studies.s.figures[0]"),
        ("run", ["nope"], "run[0]"),
        ("resolutions", {"coarse": {"h_min": 0.01}}, "resolutions.coarse"),
    ],
)
def test_bad_values_name_the_key(path, value, key):
    with pytest.raises(sd.ConfigError) as err:
        validate(with_(path, value))
    assert err.value.key == key, str(err.value)
    assert str(err.value).startswith(f"config key {key}:")


def test_tensions_without_a_neumann_triangle_name_the_tension():
    cfg = with_("studies.s.gamma_as", 15.0)
    cfg["studies"]["s"].update(gamma_al=31.0, gamma_ls=5.0)  # the paper's literature values
    with pytest.raises(sd.ConfigError) as err:
        validate(cfg)
    assert err.value.key == "studies.s.gamma_al" and "Neumann" in str(err.value)


def test_a_case_outside_the_solvers_range_of_r_over_ell_is_refused_at_parse_time():
    """G = 1e-3 kPa puts R/ℓ = r_x G/γ_al ≈ 5e-5 below the validated 5e-4 (softdrop.core.materials.
    R_OVER_ELL_RANGE): the relax jobs would each fail; the config check says so first."""
    with pytest.raises(sd.ConfigError) as err:
        validate(with_("studies.s.G", [224.0, 1e-3]))
    assert err.value.key == "studies.s.G" and "R/ℓ" in str(err.value) and "G = 0.001" in str(err.value)
    validate(with_("studies.s.G", [224.0, 1.0]))  # R/ℓ ≈ 0.05: inside


def test_partial_tensions_and_theta_s_with_explicit_tensions_are_rejected():
    with pytest.raises(sd.ConfigError) as err:
        validate(with_("studies.s.gamma_as", 15.0))
    assert err.value.key == "studies.s.gamma_al"
    cfg = with_("studies.s.theta_s", [40.0])
    cfg["studies"]["s"].update(gamma_as=15.0, gamma_al=18.8, gamma_ls=3.8)
    with pytest.raises(sd.ConfigError) as err:
        validate(cfg)
    assert err.value.key == "studies.s.theta_s"


def test_missing_sweep_keys():
    cfg = copy.deepcopy(BASE)
    del cfg["studies"]["s"]["rx"]
    with pytest.raises(sd.ConfigError) as err:
        validate(cfg)
    # rx is required by grid studies only (optimum: search has none): config.py names the key
    assert err.value.key == "studies.s.rx" and "required" in str(err.value)


def test_relative_grid_follows_the_rigid_cap_and_meshes_follow_the_own_length():
    from softdrop.core.geometry import cap_base_radius
    from softdrop.core.materials import get_substrate

    cfg = with_("studies.s.G", {"relative": [1.0, 0.0625]})
    cfg["studies"]["s"]["theta_s"] = [0.0, 40.0]
    (st,) = validate(cfg).values()
    a = cap_base_radius(0.85, get_substrate("SG186").young_angle)
    assert len(st.cases) == 4
    for c in st.cases:
        assert c.cap_radius == pytest.approx(a)
        assert float(c.rx[0]) == pytest.approx(0.9 * a, rel=1e-5)
        assert float(c.rx[-1]) == pytest.approx(1.1 * a, rel=1e-5)
    # equal Young angle for theta_s = 40: the same r_x grid; the meshes are refined for each
    # case's own γ_al/G (tests/test_mesh_length.py), the substrate's own case keeps the plain stem
    assert len({c.rx for c in st.cases}) == 1
    rx = st.cases[0].rx[0]
    assert {c.mesh_stem(rx) for c in st.cases} == {
        f"SG186/V0.85_H7_rx{rx}", f"SG186/V0.85_H7_lc1.34286_rx{rx}",
        f"SG186/V0.85_H7_lc0.0817836_rx{rx}", f"SG186/V0.85_H7_lc1.30854_rx{rx}"}
    assert sorted({c.values["G"] for c in st.cases}) == ["14", "224"]
    assert st.coords["G"] == [0.0625, 1.0]


def test_blocks_make_a_union_of_products():
    cfg = {"studies": {"cmp": {
        "blocks": [{"substrate": ["SG184"], "volume": [20.8, 2.16, 0.147]},
                   {"substrate": ["SG186"], "volume": [15.1, 0.85, 0.042]}],
        "rx": {"span": 0.15, "points": 7}}}}
    (st,) = validate(cfg).values()
    assert len(st.cases) == 6
    assert {(c.values["substrate"], c.values["G"]) for c in st.cases} == {("SG184", "298"), ("SG186", "224")}
    assert st.coords["substrate"] == ["SG184", "SG186"] and len(st.coords["volume"]) == 6


def test_explicit_grid_and_absolute_G():
    cfg = with_("studies.s.rx", [0.9, 1.0, 1.1, 1.2, 1.3])
    cfg["studies"]["s"]["G"] = [100.0, 200.0]
    (st,) = validate(cfg).values()
    assert st.rx_kind == "absolute" and st.kinds["G"] == "absolute"
    assert st.cases[0].rx == ("0.9", "1", "1.1", "1.2", "1.3")
    assert sorted(c.values["G"] for c in st.cases) == ["100", "200"]


def test_fmt_and_digest_are_canonical():
    assert fmt(0.0) == "0" and fmt(224.0) == "224" and fmt(1.883663883770063e-06) == "1.88366e-06"
    assert fmt(0.8974102659) == "0.89741"
    assert float(fmt(0.1 + 0.2)) == 0.3
    assert sd.digest({"a": 1, "b": [1, 2]}) == sd.digest({"b": [1, 2], "a": 1})


def test_command_line_fragments():
    cfg = {"resolutions": {"paper": {"base": "default", "h_min": 0.002, "initial_shape": "ellipse"}},
           "solver": {"energy": "stress-free", "max_wall": 600}}
    assert sd.resolution_args(cfg, "coarse") == "--resolution coarse"
    assert sd.resolution_args(cfg, "paper") == "--resolution default --h-min 0.002 --initial-shape ellipse"
    args = sd.relax_args(cfg, {"K": 1e5, "max_steps": 50})
    assert "--energy stress-free" in args and "--max-wall 600" in args and "--K" not in args
    assert "--max-steps 50" in args and "--quiet" not in args  # the log shows the step table live
    assert "--quiet" in sd.relax_args({"solver": {"quiet": True}}, {})
    # a study constant is a case parameter: on the case's command line, not in its stem
    (st,) = validate(with_("studies.s.K", 1e5)).values()
    c = st.cases[0]
    assert c.args(c.rx[0]) == f"--substrate SG186 --volume 0.85 --H 7 --G 224 --theta-s 0 --K 100000 --rx {c.rx[0]}"
    assert c.stem == "SG186/V0.85_H7_G224_ts0" and "K" not in st.dims
    assert c.mesh_args(c.rx[0]) == f"--substrate SG186 --volume 0.85 --H 7 --rx {c.rx[0]}"


def test_shipped_configs_are_valid():
    import yaml

    for name in ("config.yaml", "paper.yaml", "paper-grid.yaml", "hypotheses.yaml", "regime.yaml"):
        cfg = yaml.safe_load((REPO / "config" / name).read_text())
        studies = validate(cfg)
        assert studies, name
    paper = yaml.safe_load((REPO / "config" / "paper.yaml").read_text())
    studies = validate(paper)
    vols = {(c.values["substrate"], float(c.values["volume"])) for c in studies["comparison"].cases}
    assert vols == {("SG184", 20.8), ("SG184", 2.16), ("SG184", 0.147),
                    ("SG186", 15.1), ("SG186", 0.85), ("SG186", 0.042)}
    assert studies["thickness"].coords["H"] == [5.0, 7.0, 10.0]
    assert studies["solid_angle"].coords["theta_s"] == [0.0, 40.0]
    assert studies["shear_modulus"].coords["G"] == [0.0625, 1.0]
    # absolute moduli: the fitted and the rheometer's SG184 modulus (kPa), each optimised over r_x
    assert studies["sg184_modulus"].coords["G"] == [298.0, 595.0]
    assert {float(c.values["G"]) for c in studies["sg184_modulus"].cases} == {298.0, 595.0}


# ------------------------------------------------------------------ new axes from the registry


def test_K_and_L_lists_are_axes_with_stem_tokens_and_meshes_follow_L():
    cfg = with_("studies.s.K", [22400.0, 224000.0])
    cfg["studies"]["s"]["L"] = [21.0, 42.0]
    (st,) = validate(cfg).values()
    assert st.dims == ("substrate", "volume", "H", "G", "theta_s", "K", "L")
    assert st.coords["K"] == [22400.0, 224000.0] and st.coords["L"] == [21.0, 42.0]
    stems = sorted(c.stem for c in st.cases)
    assert stems == sorted(f"SG186/V0.85_H7_G224_ts0_K{k}_L{l}" for k in ("22400", "224000") for l in ("21", "42"))
    rx = st.cases[0].rx[0]
    # L changes the reference mesh (its token is in the mesh stem), K does not
    assert {c.mesh_stem(rx) for c in st.cases} == {f"SG186/V0.85_H7_L21_rx{rx}", f"SG186/V0.85_H7_L42_rx{rx}"}
    assert all(f"--L {c.values['L']}" in c.mesh_args(rx) and "--K" not in c.mesh_args(rx) for c in st.cases)


def test_tensions_are_an_alternative_to_the_substrate_set():
    cfg = with_("studies.s.gamma_as", 15.0)
    cfg["studies"]["s"].update(gamma_al=[17.0, 18.8], gamma_ls=3.8)
    (st,) = validate(cfg).values()
    assert "gamma_al" in st.dims and "gamma_as" not in st.dims
    assert sorted(c.stem for c in st.cases) == ["SG186/V0.85_H7_G224_ts0_gal17", "SG186/V0.85_H7_G224_ts0_gal18.8"]
    # the rigid-cap grid follows each tension set's own Young angle
    assert len({c.rx for c in st.cases}) == 2
    # every combination must admit a Neumann triangle: γ_al = 31 > γ_as + γ_ls
    cfg["studies"]["s"]["gamma_al"] = [18.8, 31.0]
    with pytest.raises(sd.ConfigError) as err:
        validate(cfg)
    assert err.value.key == "studies.s.gamma_al" and "Neumann" in str(err.value)


def test_a_swept_axis_must_be_given_in_every_block():
    cfg = {"studies": {"s": {"rx": {"span": 0.1, "points": 5}, "blocks": [
        {"substrate": ["SG186"], "volume": [0.85], "K": [1e5, 2e5]},
        {"substrate": ["SG184"], "volume": [2.16]}]}}}
    with pytest.raises(sd.ConfigError) as err:
        validate(cfg)
    assert err.value.key == "studies.s.blocks[1].K"
    cfg["studies"]["s"]["K"] = 3e5  # a study-level value is the other blocks' coordinate
    (st,) = validate(cfg).values()
    assert st.coords["K"] == [1e5, 2e5, 3e5] and len(st.cases) == 3


@pytest.mark.parametrize("path, value, key", [
    ("studies.s.K", [0.0], "studies.s.K"),
    ("studies.s.L", -1.0, "studies.s.L"),
    ("studies.s.gamma_ls", [-1.0], "studies.s.gamma_ls"),
])
def test_bad_axis_values_name_the_key(path, value, key):
    with pytest.raises(sd.ConfigError) as err:
        validate(with_(path, value))
    assert err.value.key.startswith(key), str(err.value)


def test_L_in_a_study_and_in_its_resolution_preset_conflict():
    cfg = with_("studies.s.L", 30.0)
    cfg["resolutions"] = {"wide": {"L": 40.0}}
    cfg["studies"]["s"]["resolution"] = "wide"
    with pytest.raises(sd.ConfigError) as err:
        validate(cfg)
    assert err.value.key == "studies.s.L"


def test_continuation_in_G_chains_the_cases_that_differ_only_in_G():
    cfg = {"studies": {"s": {"substrate": ["SG186"], "volume": [0.85], "continuation": "G", "blocks": [
        {"H": [5.0], "G": [20.0, 2.0], "rx": [0.8, 0.9]},
        {"H": [5.0], "G": [1.0], "rx": [0.7, 0.8]},
        {"H": [1.0], "G": [2.0, 0.5], "L": 3.0, "rx": [0.8, 0.9]},  # a block constant: not a dimension
    ]}}}
    (st,) = validate(cfg).values()
    assert st.dims == ("substrate", "volume", "H", "G", "theta_s")
    cases = {(c.values["H"], c.values["G"]): c for c in st.cases}
    stems = {c.stem: c for c in st.cases}

    def source(H, G, rx):
        stem = cases[(H, G)].warm_start_source(rx, stems)
        return None if stem is None else (stems[stem].values["H"], stems[stem].values["G"])

    assert source("5", "20", "0.8") is None  # the chain's stiffest case starts from the far field
    assert source("5", "2", "0.9") == ("5", "20")
    assert source("5", "1", "0.8") == ("5", "2")  # the nearest larger G, across blocks
    assert source("5", "1", "0.7") is None  # no larger G has this r_x
    assert source("1", "0.5", "0.9") == ("1", "2") and source("1", "2", "0.8") is None  # its own chain (H, L)
    assert cases[("1", "2")].values["L"] == "3"
    assert all(c.saves_state for c in st.cases)  # a softer case or the case's optimum may start from each
    # the optimum at r_x* falls back on the grid point nearest to it (the one below on a tie)
    assert cases[("5", "1")].optimum_fallback(0.74) == "0.7" and cases[("5", "1")].optimum_fallback(0.76) == "0.8"
    assert cases[("5", "1")].optimum_fallback(0.75) == "0.7" and cases[("5", "1")].optimum_fallback(0.8) == "0.8"
    assert cases[("5", "20")].optimum_fallback(0.75) == "0.8"
    # among the grid points whose relaxation converged (the fit's rx_used), none: no fallback
    assert cases[("5", "1")].optimum_fallback(0.74, converged=[0.8]) == "0.8"
    assert cases[("5", "1")].optimum_fallback(0.74, converged=[]) is None
    cfg["studies"]["s"].pop("continuation")  # the default: every relaxation from the far field
    assert all(not c.warm_start_from and not c.saves_state and c.optimum_fallback(0.85) is None
               for c in validate(cfg)["s"].cases)


def test_continuation_needs_an_r_x_grid():
    cfg = with_("studies.s.continuation", "G")
    cfg["studies"]["s"].update(optimum="search", figures=[])
    cfg["studies"]["s"].pop("rx")
    with pytest.raises(sd.ConfigError) as err:
        validate(cfg)
    assert err.value.key == "studies.s.continuation"
    with pytest.raises(sd.ConfigError) as err:
        validate(with_("studies.s.continuation", "K"))
    assert err.value.key == "studies.s.continuation"
