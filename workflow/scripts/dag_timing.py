"""Time `snakemake -n` (DAG building) for a 10,000-relaxation sweep of this workflow and for a
bare Snakemake workflow with the same jobs and dependencies (no config validation, no
softdrop code, trivial shell commands).

    .venv/bin/python workflow/scripts/dag_timing.py [--repeat 3]

Prints one line per run and the medians; the numbers are recorded in config/README.md.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import textwrap
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
SNAKEMAKE = str(Path(sys.executable).parent / "snakemake")

# 10 volumes x 10 G x 10 theta_s x 10 r_x = 10,000 relaxations, 1,000 fits and optima,
# 100 meshes (volume x r_x), 1 manifest, 1 collect, 2 figures
SWEEP = textwrap.dedent("""\
    results: results
    studies:
      sweep:
        substrate: [SG186]
        volume: [0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0]
        rx: {span: 0.1, points: 10}
        G: {relative: [0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0]}
        theta_s: [0, 4, 8, 12, 16, 20, 24, 28, 32, 36]
        figures: [energy_rx, shapes_rx]
    """)

BARE = textwrap.dedent("""\
    V = range(10); G = range(10); T = range(10); R = range(10)

    rule all:
        input: "results/sweep.nc", expand("results/fig{f}.png", f=range(2))

    rule mesh:
        output: "results/mesh/V{v}_rx{r}.msh"
        shell: "touch {output}"

    rule relax:
        input: "results/mesh/V{v}_rx{r}.msh"
        output: "results/relax/V{v}_G{g}_ts{t}/rx{r}.nc"
        shell: "touch {output}"

    rule fit:
        input: expand("results/relax/V{{v}}_G{{g}}_ts{{t}}/rx{r}.nc", r=R)
        output: "results/fit/V{v}_G{g}_ts{t}.json"
        shell: "touch {output}"

    rule optimum:
        input: "results/fit/V{v}_G{g}_ts{t}.json"
        output: "results/opt/V{v}_G{g}_ts{t}.nc"
        shell: "touch {output}"

    rule manifest:
        output: "results/manifest.json"
        shell: "touch {output}"

    rule collect:
        input:
            "results/manifest.json",
            expand("results/relax/V{v}_G{g}_ts{t}/rx{r}.nc", v=V, g=G, t=T, r=R),
            expand("results/fit/V{v}_G{g}_ts{t}.json", v=V, g=G, t=T),
            expand("results/opt/V{v}_G{g}_ts{t}.nc", v=V, g=G, t=T),
        output: "results/sweep.nc"
        shell: "touch {output}"

    rule figure:
        input: "results/sweep.nc"
        output: "results/fig{f}.png"
        shell: "touch {output}"
    """)


def _with_features(snakefile: str) -> str:
    """The bare workflow plus what every real rule has: log, a params function, resources, threads."""
    out = []
    for line in snakefile.splitlines():
        out.append(line)
        m = line.strip()
        if m.startswith("output:") and "results/sweep.nc" not in m or m.startswith('output: "results/sweep.nc"'):
            target = m.split('"')[1]
            out.append(f'    log: "logs/{target}.log"')
            out.append("    params: p=lambda wc: ' '.join(f'--{k} {v}' for k, v in wc.items())")
            out.append("    threads: 1")
            out.append("    resources: mem_mb=1000, runtime=10")
    return "\n".join(out).replace('touch {output}"', 'touch {output} > {log} 2>&1 # {params.p}"') + "\n"


def time_dry_run(cmd, cwd):
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True)
    dt = time.perf_counter() - t0
    if proc.returncode != 0:
        raise SystemExit(f"failed: {' '.join(cmd)}\n{proc.stdout[-2000:]}\n{proc.stderr[-2000:]}")
    jobs = next((line.split()[-1] for line in proc.stdout.splitlines() if line.startswith("total")), "?")
    return dt, jobs


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        (tmp / "wf").mkdir()
        (tmp / "wf" / "sweep.yaml").write_text(SWEEP)
        (tmp / "bare").mkdir()
        (tmp / "bare" / "Snakefile").write_text(BARE)
        (tmp / "bare_features").mkdir()
        (tmp / "bare_features" / "Snakefile").write_text(_with_features(BARE))
        runs = {
            "softdrop workflow": ([SNAKEMAKE, "-s", str(ROOT / "Snakefile"), "--configfile", "sweep.yaml",
                                   "-n", "-c1", "--quiet", "rules"], tmp / "wf"),
            "bare workflow": ([SNAKEMAKE, "-n", "-c1", "--quiet", "rules"], tmp / "bare"),
            "bare + log/params/resources": ([SNAKEMAKE, "-n", "-c1", "--quiet", "rules"], tmp / "bare_features"),
            "softdrop parse only (--list-rules)": ([SNAKEMAKE, "-s", str(ROOT / "Snakefile"), "--configfile",
                                                    "sweep.yaml", "--list-rules"], tmp / "wf"),
            "bare parse only (--list-rules)": ([SNAKEMAKE, "--list-rules"], tmp / "bare"),
        }
        results = {}
        for name, (cmd, cwd) in runs.items():
            times = []
            for _ in range(args.repeat):
                dt, jobs = time_dry_run(cmd, cwd)
                times.append(dt)
                print(f"{name:40s} {dt:7.2f} s   jobs: {jobs}", flush=True)
            results[name] = (statistics.median(times), jobs)
        print()
        for name, (med, jobs) in results.items():
            print(f"median {name:40s} {med:7.2f} s   ({jobs} jobs)")


if __name__ == "__main__":
    main()
