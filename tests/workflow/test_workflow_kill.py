"""Killing the workflow mid-run (Ctrl-C on its process group) and rerunning finishes the remaining
cases without redoing finished ones; no partial output survives the killed job."""

from __future__ import annotations

import copy

import numpy as np
import pytest
import xarray as xr

from wfhelpers import SNAKEMAKE, TINY, interrupt, job_counts, snakemake, write_config

pytestmark = pytest.mark.workflow


def test_kill_and_rerun_finishes_only_the_rest(tmp_path):
    cfg = copy.deepcopy(TINY)
    cfg["studies"]["tiny"]["figures"] = ["energy_rx"]
    path = write_config(tmp_path, cfg)
    relax_dir = tmp_path / "results" / "tiny" / "relax" / "SG186" / "V0.85_H7_G224_ts0"
    # interrupted once two relaxations are done, a second after the next one started
    returncode, out = interrupt(tmp_path, path, lambda: len(list(relax_dir.glob("rx*.nc"))) >= 2, "--cores", "1",
                                settle=1.0)
    assert returncode != 0, out[-3000:]
    finished = sorted(relax_dir.glob("rx*.nc"))
    assert 2 <= len(finished) < 6, out[-3000:]
    leftovers = [p.name for p in relax_dir.iterdir() if p not in finished]
    assert not leftovers, leftovers  # no partial or temporary files
    for f in finished:  # every surviving output is a complete, converged relaxation (as in the full chain)
        with xr.open_dataset(f) as ds:
            assert int(ds["converged"]) == 1 and ds.attrs["status"] == "converged", f
            assert np.isfinite(float(ds["energy_physical"])) and ds.sizes["al_node"] > 10, f
    assert not (tmp_path / "results" / "tiny" / "tiny.nc").exists()
    mtimes = {f: f.stat().st_mtime_ns for f in finished}

    dry = snakemake(tmp_path, path, "-n")
    counts = job_counts(dry.stdout)
    assert counts.get("relax") == 6 - len(finished), (counts, dry.stdout[-3000:])
    snakemake(tmp_path, path)
    assert {f: f.stat().st_mtime_ns for f in finished} == mtimes  # not redone
    assert len(list(relax_dir.glob("rx*.nc"))) == 6
    assert (tmp_path / "results" / "tiny" / "tiny.nc").exists()


FAKE_SOFTDROP = """#!/usr/bin/env bash
# `softdrop` for the interrupted-relaxation test: relax behaves like an MPI job that a SIGINT makes
# abort with an ordinary exit code (seen in CI: PETSc caught a SEGV on Ctrl-C, MPI_Abort, exit 15);
# record-failure leaves a marker; every other command is the real CLI.
if [ "$1" = relax ]; then
    trap 'exit 15' INT TERM
    touch "{started}"
    for i in $(seq 600); do sleep 0.1; done
    exit 0
fi
if [ "$1" = record-failure ]; then
    touch "{recorded}"
fi
exec {real} "$@"
"""


def test_an_interrupted_relaxation_is_never_recorded_as_a_failed_case(tmp_path):
    """Ctrl-C while a relaxation runs must fail its job and leave no output, even when the relaxation
    exits with an ordinary code after the signal (before the rules' trap, record-failure wrote a NaN
    record for it, and a rerun then took the interrupted case for a failed one)."""
    started, recorded = tmp_path / "relax-started", tmp_path / "record-failure-called"
    fake = tmp_path / "softdrop"
    real = SNAKEMAKE.removesuffix("snakemake") + "softdrop"
    fake.write_text(FAKE_SOFTDROP.format(started=started, recorded=recorded, real=real))
    fake.chmod(0o755)
    cfg = copy.deepcopy(TINY)
    cfg["softdrop"] = str(fake)
    cfg["studies"]["tiny"]["figures"] = []
    path = write_config(tmp_path, cfg)
    out_file = tmp_path / "results" / "tiny" / "relax" / "SG186" / "V0.85_H7_G224_ts0" / "rx0.89741.nc"
    returncode, out = interrupt(tmp_path, path, started.exists, "--cores", "1", str(out_file.relative_to(tmp_path)),
                                settle=0.5, timeout=120)
    assert returncode != 0, out[-3000:]
    assert not recorded.exists(), "record-failure ran for an interrupted relaxation\n" + out[-3000:]
    assert not out_file.exists(), out[-3000:]
