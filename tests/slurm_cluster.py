"""Pytest fixture: a real single-node SLURM cluster (munge + slurmctld + slurmd) on this machine.

Use it from a test module with::

    from slurm_cluster import slurm_cluster  # noqa: F401  (pytest finds the fixture by name)

    @pytest.mark.slurm
    def test_something(slurm_cluster, tmp_path):
        subprocess.run([sys.executable, "-m", "snakemake", *slurm_cluster.snakemake_args, ...], cwd=tmp_path)

The fixture (session scope) runs ``.ci/slurm/start.sh``, which installs the Debian packages when they are
missing, writes ``/etc/slurm/slurm.conf`` and starts/repairs the daemons; it is a no-op (~0.2 s) when the
cluster is already up. It needs root (or password-less ``sudo``). If the cluster cannot be started the
fixture calls ``pytest.fail`` with the script's log: it never skips, so CI cannot go green without SLURM.

The returned :class:`SlurmCluster` carries the partition and the exact Snakemake options that work with
the installed ``snakemake-executor-plugin-slurm`` (2.x) on this accounting-less cluster, both as CLI
arguments (:attr:`SlurmCluster.snakemake_args`) and as a profile (:meth:`SlurmCluster.write_profile`).
"""

from __future__ import annotations

import os
import shutil
import subprocess
from dataclasses import dataclass, field
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
START_SCRIPT = REPO / ".ci" / "slurm" / "start.sh"
START_TIMEOUT_S = 900  # includes apt-get on a fresh machine (~10-20 s normally)


@dataclass
class SlurmCluster:
    partition: str
    node: str
    cpus: int
    real_memory_mb: int
    conf: Path
    log_files: list[Path]
    start_output: str
    # Resources every job needs here: the partition, a wall time (minutes) and memory (MB).
    default_resources: dict[str, object] = field(default_factory=dict)

    def executor_settings(self) -> dict[str, object]:
        """Snakemake options (long names without '--') for the SLURM executor on this cluster."""
        return {
            "executor": "slurm",
            "jobs": max(2, self.cpus),
            # No accounting (slurmdbd) here: sacct exists but cannot answer, and the plugin defaults to
            # sacct whenever the binary is installed. squeue sees finished jobs for MinJobAge=300 s.
            "slurm-status-command": "squeue",
            # Accepted by plugin 2.8 (no effect there: it still tries to guess an account via sacct,
            # fails harmlessly and submits without -A). Never set resources.slurm_account: validating
            # it needs sacctmgr/sshare, which fail without accounting.
            "slurm-no-account": True,
            # Poll fast: first status check after 1 s; the plugin adds 10 s per check without news.
            # (must stay < MinJobAge/3 = 100 s, otherwise the plugin switches to sacct)
            "slurm-init-seconds-before-status-checks": 1,
            "seconds-between-status-checks": 1,
            # Keep .snakemake/slurm_logs/rule_<rule>/<wildcards>/<jobid>.log also for successful jobs.
            "slurm-keep-successful-logs": True,
            "latency-wait": 10,
        }

    @property
    def snakemake_args(self) -> list[str]:
        """CLI arguments, e.g. ``snakemake *args --directory ...`` (put your targets after them)."""
        args: list[str] = []
        for key, value in self.executor_settings().items():
            if value is True:
                args.append(f"--{key}")
            else:
                args += [f"--{key}", str(value)]
        args.append("--default-resources")
        args += [f"{k}={v}" for k, v in self.default_resources.items()]
        return args

    @property
    def profile(self) -> dict[str, object]:
        """The same options as a Snakemake profile (``config.yaml`` content)."""
        return {**self.executor_settings(), "default-resources": dict(self.default_resources)}

    def write_profile(self, directory: Path) -> Path:
        """Write ``directory/config.yaml``; use with ``snakemake --profile directory``."""
        import yaml

        directory = Path(directory)
        directory.mkdir(parents=True, exist_ok=True)
        (directory / "config.yaml").write_text(yaml.safe_dump(self.profile, sort_keys=False))
        return directory

    def diagnostics(self, lines: int = 40) -> str:
        """Tails of the daemon logs and the queue, for assertion messages."""
        out = []
        for cmd in (["sinfo", "-N", "-l"], ["squeue", "--states=all"]):
            try:
                res = subprocess.run(cmd, capture_output=True, text=True, timeout=10)
                out.append(f"$ {' '.join(cmd)}\n{res.stdout}{res.stderr}")
            except (OSError, subprocess.TimeoutExpired) as exc:
                out.append(f"$ {' '.join(cmd)}\n{exc}")
        for f in self.log_files:
            try:
                tail = f.read_text(errors="replace").splitlines()[-lines:]
            except OSError as exc:
                tail = [str(exc)]
            out.append(f"--- {f}\n" + "\n".join(tail))
        return "\n".join(out)


def start_slurm_cluster() -> SlurmCluster:
    """Run .ci/slurm/start.sh (idempotent) and describe the cluster; ``pytest.fail`` on any problem."""
    cmd = ["bash", str(START_SCRIPT)]
    if os.geteuid() != 0:
        if shutil.which("sudo") and subprocess.run(["sudo", "-n", "true"], capture_output=True).returncode == 0:
            cmd = ["sudo", "-n", *cmd]
        else:
            pytest.fail(
                "The SLURM tests need root (or password-less sudo) to install and start "
                f"slurmctld/slurmd/munge via {START_SCRIPT.relative_to(REPO)}; run the test suite as root "
                "(CI does).",
                pytrace=False,
            )
    try:
        res = subprocess.run(
            cmd, cwd=REPO, stdin=subprocess.DEVNULL, capture_output=True, text=True, timeout=START_TIMEOUT_S
        )
    except subprocess.TimeoutExpired as exc:
        pytest.fail(
            f"{' '.join(cmd)} did not finish within {START_TIMEOUT_S} s\n"
            f"stdout:\n{exc.stdout or ''}\nstderr:\n{exc.stderr or ''}",
            pytrace=False,
        )
    log = f"$ {' '.join(cmd)}  (exit {res.returncode})\n--- stdout\n{res.stdout}\n--- stderr\n{res.stderr}"
    if res.returncode != 0:
        pytest.fail(f"Could not start the SLURM test cluster.\n{log}", pytrace=False)

    info = {}
    for line in res.stdout.splitlines():
        if line.startswith("SLURM_CI "):
            key, _, value = line[len("SLURM_CI ") :].partition("=")
            info[key] = value
    missing = {"partition", "node", "cpus", "real_memory_mb", "conf", "logs"} - info.keys()
    if missing:
        pytest.fail(f"start.sh did not report {sorted(missing)}.\n{log}", pytrace=False)

    partition = info["partition"]
    return SlurmCluster(
        partition=partition,
        node=info["node"],
        cpus=int(info["cpus"]),
        real_memory_mb=int(info["real_memory_mb"]),
        conf=Path(info["conf"]),
        log_files=[Path(p) for p in info["logs"].split(",") if p],
        start_output=log,
        default_resources={"slurm_partition": partition, "runtime": 10, "mem_mb": 512},
    )


@pytest.fixture(scope="session")
def slurm_cluster() -> SlurmCluster:
    """A running single-node SLURM cluster (see module docstring); fails, never skips."""
    return start_slurm_cluster()
