"""Continuation in G through the workflow (study key ``continuation: G``): real Snakemake, real
solver, coarse meshes. The relaxation of the softer case waits for the stiffer one's, starts
from its stored state and says so in its file, its log and the study dataset; a rerun after the
stiffer relaxation is deleted recomputes both.
"""

from __future__ import annotations

from pathlib import Path

import pytest
import xarray as xr

from wfhelpers import TINY, job_counts, snakemake, write_config

pytestmark = pytest.mark.workflow

G_STIFF, G_SOFT = 0.188, 0.10572  # kPa: a droplet sinking by its radius (tests/test_continuation.py)

CONFIG = {
    "results": "results",
    "resolution": "coarse",
    "solver": {"max_steps": 400, "max_wall": 300},
    "studies": {"cont": {
        "title": "continuation in G",
        "substrate": ["SG186"], "volume": [0.85738], "H": [5.0], "theta_s": [0.0],
        "G": [G_SOFT, G_STIFF], "rx": {"relative": [0.5, 0.56]},
        "continuation": "G", "optimise": False, "figures": [],
    }},
}


def relax_file(G, rx="0.5"):
    """The relaxation's path, relative to the working directory (as the rules write it)."""
    return Path("results") / "cont" / "relax" / "SG186" / f"V0.85738_H5_G{G}_ts0" / f"rx{rx}.nc"


def test_the_softer_case_starts_from_the_stiffer_one(tmp_path):
    cfg = write_config(tmp_path, CONFIG)
    dry = snakemake(tmp_path, cfg, "-n", "-p")
    soft_cmd = next(line for line in dry.stdout.splitlines() if "softdrop relax" in line and f"--G {G_SOFT}" in line)
    assert f"--warm-start {relax_file(G_STIFF, soft_cmd.split('--rx ')[1].split()[0])}" in soft_cmd
    stiff_cmd = next(line for line in dry.stdout.splitlines() if "softdrop relax" in line and f"--G {G_STIFF}" in line)
    assert "--save-state" in stiff_cmd and "--warm-start" not in stiff_cmd

    snakemake(tmp_path, cfg)
    with xr.open_dataset(tmp_path / relax_file(G_STIFF), group="state") as state:
        assert state.attrs["converged"] == 1 and state.sizes["node"] > 0
    with xr.open_dataset(tmp_path / relax_file(G_SOFT)) as soft:
        assert int(soft.converged) == 1 and int(soft.warm_start) == 1
    log = tmp_path / "results" / "logs" / "cont" / "relax" / "SG186" / f"V0.85738_H5_G{G_SOFT}_ts0" / "rx0.5.log"
    assert f"warm start from {relax_file(G_STIFF)}" in log.read_text()
    with xr.open_dataset(tmp_path / "results" / "cont" / "cont.nc") as ds:
        flags = ds["warm_start"].squeeze(drop=True)
        assert flags.attrs["flag_meanings"] == "far_field neighbour"
        assert (flags.sel(G=G_STIFF).values == 0).all() and (flags.sel(G=G_SOFT).values == 1).all()
        assert (ds["n_newton_wasted"].values == 0).all()

    (tmp_path / relax_file(G_STIFF)).unlink()
    rerun = snakemake(tmp_path, cfg)
    assert job_counts(rerun.stdout + rerun.stderr).get("relax") == 2  # the deleted one and the one it starts


def test_the_optimum_of_a_continuation_study_falls_back_on_the_nearest_grid_point(tmp_path):
    """Every grid relaxation of a continuation study stores its state, and the optimum at r_x* names
    the grid relaxation nearest to r_x* as its fallback (``softdrop relax --fallback-start``, used only
    if the far-field start does not converge, on that relaxation's moved mesh:
    tests/test_continuation.py). Here the far-field start converges, so the optimum is the plain one."""
    import json

    cfg = write_config(tmp_path, {**TINY, "studies": {"tiny": {**TINY["studies"]["tiny"], "continuation": "G",
                                                               "figures": []}}})
    run = snakemake(tmp_path, cfg, "-p")
    (fit_file,) = (tmp_path / "results" / "tiny" / "fit").rglob("*.json")
    fit = json.loads(fit_file.read_text())
    assert fit["status"] == "ok"
    grid = sorted((tmp_path / "results" / "tiny" / "relax").rglob("rx*.nc"), key=lambda p: float(p.stem[2:]))
    nearest = min(grid, key=lambda p: (abs(float(p.stem[2:]) - fit["rx_opt"]), float(p.stem[2:])))
    optimum_cmd = next(line for line in (run.stdout + run.stderr).splitlines()
                       if "softdrop relax" in line and "--fallback-start" in line)
    assert f"--fallback-start {nearest.relative_to(tmp_path)}" in optimum_cmd
    for path in grid:
        with xr.open_dataset(path, group="state") as state:
            assert state.attrs["converged"] == 1
    (optimum,) = (tmp_path / "results" / "tiny" / "optimum").rglob("*.nc")
    with xr.open_dataset(optimum) as ds:
        assert int(ds.converged) == 1 and int(ds.warm_start) == 0 and int(ds.n_newton_wasted) == 0
