# SLURM runs: snakemake --profile workflow/profiles/slurm [--configfile config/paper.yaml]
# Every job is submitted with sbatch by snakemake-executor-plugin-slurm; Snakemake itself runs
# on the login node and only submits and polls. Keys are Snakemake's long command-line options.
executor: slurm
jobs: 200                          # jobs queued at a time
keep-going: true
scheduler: greedy                  # the ILP scheduler's cost grows with the ready jobs (default profile)
rerun-incomplete: true
show-failed-logs: true
latency-wait: 30                   # shared-filesystem delay before outputs count as missing
retries: 1                         # one resubmission (e.g. after a node failure)
# plugin options (--slurm-…):
slurm-status-command: squeue       # works without SLURM accounting (sacct needs slurmdbd)
slurm-no-account: true             # clusters without accounts; drop it where -A is required
slurm-init-seconds-before-status-checks: 5
# resources per rule: runtime in minutes, mem_mb in MB, tasks = MPI ranks per relaxation.
# With tasks > 1 also set mpi: "srun" (the rule then runs `srun -n <tasks> softdrop relax …`).
default-resources:
  runtime: 30
  mem_mb: 2000
  cpus_per_task: 1
set-resources:
  mesh:
    runtime: 10
    mem_mb: 2000
  relax:
    runtime: 120
    mem_mb: 6000
    tasks: 1
  optimum:
    runtime: 120
    mem_mb: 6000
    tasks: 1
  fit:
    runtime: 5
    mem_mb: 1000
  collect:
    runtime: 60
    mem_mb: 16000
  figure:
    runtime: 15
    mem_mb: 4000
