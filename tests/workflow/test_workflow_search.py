"""A study with ``optimum: search``: one `softdrop optimise` job per case, the dataset carries the
search, and a killed search job resumes from its finished iterates."""

from __future__ import annotations

import numpy as np
import pytest
import xarray as xr

from wfhelpers import interrupt, job_counts, snakemake, write_config

pytestmark = pytest.mark.workflow

SEARCH = {
    "results": "results",
    "resolution": "coarse",
    "solver": {"max_wall": 300},
    "curves": {"points": 201},
    "studies": {"srch": {"substrate": ["SG186"], "volume": [0.85], "optimum": "search", "figures": ["droplets"]}},
}


def test_killed_search_resumes_and_the_dataset_carries_the_search(tmp_path):
    path = write_config(tmp_path, SEARCH)
    base = tmp_path / "results" / "srch" / "search" / "SG186"
    records = base / "V0.85_H7_G224_ts0.iterates"
    dry = snakemake(tmp_path, path, "-n")
    counts = job_counts(dry.stdout)
    assert counts.get("search") == 1 and "relax" not in counts and "fit" not in counts, dry.stdout[-2000:]
    returncode, out = interrupt(tmp_path, path, lambda: records.exists() and any(records.glob("iter*.nc")),
                                "--cores", "1")
    assert returncode != 0, out[-3000:]
    done = sorted(records.glob("iter*.nc"))
    assert done and not (base / "V0.85_H7_G224_ts0.json").exists()
    assert [p.name for p in records.iterdir() if p not in done] == []  # no temporary files
    snakemake(tmp_path, path, "--cores", "2")
    log = (tmp_path / "results" / "logs" / "srch" / "search" / "SG186" / "V0.85_H7_G224_ts0.log").read_text()
    assert "iterate 0 at r_x = " in log and "reused from" in log
    ds = xr.open_dataset(tmp_path / "results" / "srch" / "srch.nc")
    case = ds.sel(substrate="SG186", volume=0.85).squeeze()
    assert str(case.search_status.values) == "converged" and int(case.search_stop) == 0
    assert 2 <= int(case.search_n_relaxations) <= 4
    assert abs(float(case.rx_opt) - 0.978350) / 0.978350 < 1e-3  # coarse quartic (docs/numerics.md)
    assert float(case.opt_rx) == pytest.approx(float(case.search_rx_relaxed))
    assert np.isfinite(case.opt_tpcl_elevation) and "rx" not in ds.dims
    assert (tmp_path / "results" / "srch" / "figures" / "droplets.png").exists()
