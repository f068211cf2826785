"""Helpers of the workflow tests: tiny study configs and a Snakemake runner.

The workflow tests run the real Snakefile with the real solver (coarse meshes) in a temporary
working directory; they are marked ``workflow`` (and ``slurm``) but never skipped.
"""

from __future__ import annotations

import os
import re
import signal
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path

import yaml

REPO = Path(__file__).resolve().parents[2]
SNAKEFILE = REPO / "Snakefile"
SNAKEMAKE = str(Path(sys.executable).parent / "snakemake")
PROFILE_DEFAULT = REPO / "workflow" / "profiles" / "default"
PROFILE_SLURM = REPO / "workflow" / "profiles" / "slurm"

#: a real sweep with a fitted optimum inside the grid, in well under a minute on 2 cores
TINY = {
    "results": "results",
    "resolution": "coarse",
    "solver": {"max_wall": 300},
    "curves": {"points": 201},
    "studies": {
        "tiny": {
            "title": "tiny test study",
            "substrate": ["SG186"],
            "volume": [0.85],
            "rx": {"span": 0.1, "points": 6},
            "figures": ["energy_rx", "shapes_rx", "stretch"],
        }
    },
}


def write_config(directory: Path, config: dict, name: str = "test.yaml") -> Path:
    path = Path(directory) / name
    path.write_text(yaml.safe_dump(config, sort_keys=False, allow_unicode=True))
    return path


def snakemake(workdir: Path, configfile: Path, *args: str, profile: Path | None = PROFILE_DEFAULT,
              timeout: float = 1200, check: bool = True) -> subprocess.CompletedProcess:
    """Run the project's Snakefile in ``workdir`` with ``configfile``; returns the process."""
    cmd = [SNAKEMAKE, "-s", str(SNAKEFILE), "--directory", str(workdir), "--configfile", str(configfile)]
    if profile is not None:
        cmd += ["--profile", str(profile)]
    cmd += list(args)
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, cwd=workdir)
    if check and proc.returncode != 0:
        raise AssertionError(f"snakemake failed ({proc.returncode}): {' '.join(cmd)}\n"
                             f"--- stdout\n{proc.stdout[-6000:]}\n--- stderr\n{proc.stderr[-6000:]}")
    return proc


def interrupt(workdir: Path, configfile: Path, ready: Callable[[], bool], *args: str, settle: float = 0.0,
              timeout: float = 300) -> tuple[int, str]:
    """Run the Snakefile like :func:`snakemake`, press Ctrl-C (SIGINT to its process group) once ``ready()``
    holds and ``settle`` seconds later, and return (exit code, output).

    The workflow runs in a new session as in a terminal, with SIGINT's default action restored: a test run
    started in the background (``make test &``) inherits SIGINT ignored, and Python would then never raise
    KeyboardInterrupt, so the workflow would run to its end.
    """
    cmd = [SNAKEMAKE, "-s", str(SNAKEFILE), "--directory", str(workdir), "--configfile", str(configfile),
           "--profile", str(PROFILE_DEFAULT), *args]
    proc = subprocess.Popen(cmd, cwd=workdir, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                            start_new_session=True, preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    deadline = time.time() + timeout
    try:
        while time.time() < deadline and proc.poll() is None and not ready():
            time.sleep(0.1)
        assert proc.poll() is None and ready(), "the workflow finished (or never got ready) before the interrupt"
        time.sleep(settle)
        os.killpg(proc.pid, signal.SIGINT)
        out, _ = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
    return proc.returncode, out


def job_counts(output: str) -> dict[str, int]:
    """Rule -> job count from the 'Job stats' table of a Snakemake run or dry run."""
    counts: dict[str, int] = {}
    m = re.search(r"Job stats:\s*\n\s*job\s+count\s*\n\s*-+\s+-+\s*\n(.*?)\n\s*total\s+(\d+)", output, re.S)
    if not m:
        return counts
    for line in m.group(1).splitlines():
        parts = line.split()
        if len(parts) == 2 and parts[1].isdigit():
            counts[parts[0]] = int(parts[1])
    return counts
