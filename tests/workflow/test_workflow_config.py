"""Invalid configurations stop Snakemake before any job starts, with a message naming the key."""

from __future__ import annotations

import copy

import pytest

from wfhelpers import TINY, snakemake, write_config

pytestmark = pytest.mark.workflow


def _bad(mutate):
    cfg = copy.deepcopy(TINY)
    mutate(cfg["studies"]["tiny"], cfg)
    return cfg


CASES = {
    "negative volume": (_bad(lambda s, c: s.update(volume=[-0.85])), "studies.tiny.volume[0]"),
    "zero G": (_bad(lambda s, c: s.update(G=[0.0])), "studies.tiny.G[0]"),
    "zero H": (_bad(lambda s, c: s.update(H=[0])), "studies.tiny.H[0]"),
    "unknown substrate": (_bad(lambda s, c: s.update(substrate=["PDMS-X"])), "studies.tiny.substrate"),
    "unknown key": (_bad(lambda s, c: s.update(colour="red")), "studies.tiny.colour"),
    "wrong type": (_bad(lambda s, c: s.update(volume="0.85")), "studies.tiny.volume"),
    "no Neumann triangle": (
        _bad(lambda s, c: s.update(gamma_as=15.0, gamma_al=31.0, gamma_ls=5.0)), "studies.tiny.gamma_al"),
}


@pytest.mark.parametrize("name", list(CASES))
def test_invalid_config_stops_before_any_job(name, tmp_path):
    cfg, key = CASES[name]
    path = write_config(tmp_path, cfg)
    proc = snakemake(tmp_path, path, check=False, timeout=120)
    out = proc.stdout + proc.stderr
    assert proc.returncode != 0, out
    assert f"invalid configuration: config key {key}:" in out, out[-3000:]
    assert not (tmp_path / "results").exists()  # no job ran


def test_the_workflow_passes_snakemakes_linter(tmp_path):
    """`snakemake --lint` on the project's Snakefile: no lint (a lint exits non-zero)."""
    proc = snakemake(tmp_path, write_config(tmp_path, TINY), "--lint", profile=None, timeout=300)
    assert "Congratulations, your workflow is in a good condition!" in proc.stdout + proc.stderr
