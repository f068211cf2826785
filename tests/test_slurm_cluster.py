"""The single-node SLURM test cluster works, and Snakemake really runs jobs through it.

Needs root (CI runs as root): the `slurm_cluster` fixture installs and starts SLURM, and fails (never
skips) when it cannot.
"""

from __future__ import annotations

import re
import socket
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

try:  # tests/ is a rootdir-less directory today; keep working if it becomes a package
    from slurm_cluster import SlurmCluster, slurm_cluster  # noqa: F401
except ImportError:  # pragma: no cover
    from tests.slurm_cluster import SlurmCluster, slurm_cluster  # noqa: F401

pytestmark = pytest.mark.slurm

SNAKEFILE = textwrap.dedent(
    """
    localrules: all

    rule all:
        input: "out/b.txt"

    rule a:
        output: "out/a.txt"
        resources: runtime=5, mem_mb=200
        shell: "echo rule=a job=$SLURM_JOB_ID host=$(hostname) > {output}"

    rule b:
        input: "out/a.txt"
        output: "out/b.txt"
        shell: "cat {input} > {output}; echo rule=b job=$SLURM_JOB_ID host=$(hostname) >> {output}"
    """
)


def _job_state(jobid: str) -> tuple[str, str]:
    """(job name, state) from squeue; finished jobs stay visible for MinJobAge = 300 s."""
    out = subprocess.run(
        ["squeue", "--states=all", "--noheader", "-j", jobid, "-o", "%j|%T"],
        capture_output=True, text=True, timeout=30, check=True,
    ).stdout.strip()
    name, _, state = out.partition("|")
    return name, state


def test_sbatch_wait_runs_a_job(slurm_cluster: SlurmCluster, tmp_path: Path):
    res = subprocess.run(
        ["sbatch", "--wait", "--parsable", "-p", slurm_cluster.partition, "-t", "1", "--mem", "100",
         "-J", "softdrop-test", "-o", str(tmp_path / "%j.out"),
         "--wrap", "echo hello from job $SLURM_JOB_ID on $(hostname)"],
        cwd=tmp_path, capture_output=True, text=True, timeout=120,
    )
    assert res.returncode == 0, f"{res.stdout}\n{res.stderr}\n{slurm_cluster.diagnostics()}"
    jobid = res.stdout.strip().split(";")[0]
    assert jobid.isdigit(), res.stdout
    out = (tmp_path / f"{jobid}.out").read_text().strip()
    assert out == f"hello from job {jobid} on {socket.gethostname()}"
    assert _job_state(jobid) == ("softdrop-test", "COMPLETED")

    srun = subprocess.run(
        ["srun", "-p", slurm_cluster.partition, "-N1", "-n1", "-t", "1", "hostname"],
        capture_output=True, text=True, timeout=120,
    )
    assert srun.returncode == 0 and srun.stdout.strip() == socket.gethostname(), srun


@pytest.mark.parametrize("how", ["cli", "profile"])
def test_snakemake_workflow_runs_through_slurm(slurm_cluster: SlurmCluster, tmp_path: Path, how: str):
    (tmp_path / "Snakefile").write_text(SNAKEFILE)
    if how == "cli":
        opts = slurm_cluster.snakemake_args
    else:
        opts = ["--profile", str(slurm_cluster.write_profile(tmp_path / "profile"))]
    cmd = [sys.executable, "-m", "snakemake", *opts]
    res = subprocess.run(cmd, cwd=tmp_path, capture_output=True, text=True, timeout=600)
    log = res.stdout + res.stderr
    assert res.returncode == 0, f"$ {' '.join(cmd)}\n{log}\n{slurm_cluster.diagnostics()}"

    # Outputs exist and were written inside two different SLURM jobs.
    a = (tmp_path / "out/a.txt").read_text().split("\n")
    b = (tmp_path / "out/b.txt").read_text().strip().split("\n")
    host = socket.gethostname()
    m_a = re.fullmatch(rf"rule=a job=(\d+) host={re.escape(host)}", a[0])
    m_b = re.fullmatch(rf"rule=b job=(\d+) host={re.escape(host)}", b[-1])
    assert m_a and m_b and b[0] == a[0], (a, b)
    job_a, job_b = m_a.group(1), m_b.group(1)
    assert job_a != job_b

    # Snakemake's log names the same SLURM job ids, and the plugin's per-job SLURM logs exist.
    submitted = dict(re.findall(r"Job \d+ has been submitted with SLURM jobid (\d+) \(log: (\S+)\)", log))
    assert set(submitted) == {job_a, job_b}, log
    for jobid, rule in ((job_a, "a"), (job_b, "b")):
        slurm_log = Path(submitted[jobid].rstrip(")."))
        assert slurm_log == tmp_path / ".snakemake" / "slurm_logs" / f"rule_{rule}" / f"{jobid}.log"
        assert slurm_log.is_file(), log
        assert "Finished jobid" in slurm_log.read_text()

    # SLURM itself saw both jobs complete, under the run id the executor used as job name.
    run_id = re.search(r"SLURM run ID: (\S+)", log).group(1)
    assert _job_state(job_a) == (run_id, "COMPLETED")
    assert _job_state(job_b) == (run_id, "COMPLETED")
    assert "rule all" in log or "localrule all" in log
