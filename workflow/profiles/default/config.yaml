# Local runs: snakemake --profile workflow/profiles/default [--configfile config/paper.yaml]
# (keys are Snakemake's long command-line options).
cores: all
keep-going: true          # a failed case does not stop the others (failed cases are recorded as NaN)
rerun-incomplete: true    # a killed run restarts the jobs it interrupted, and only those
show-failed-logs: true
printshellcmds: false
latency-wait: 5
# Snakemake's default ILP scheduler solves a knapsack over every ready job at each round: on the
# 1161-job `regime` study it kept the Snakemake process at 47 % of one core (15 min of CPU in the
# first 32 min, i.e. a quarter of a 2-core machine); greedy 16 % over a whole run (docs/regime-map.md)
scheduler: greedy
# One relaxation = one MPI rank by default. For N ranks per relaxation locally set both, e.g.
#   --set-threads relax=2 optimum=2 --set-resources relax:tasks=2 relax:mpi=mpiexec \
#     optimum:tasks=2 optimum:mpi=mpiexec
# or config `mpi: {tasks: 2}` (launcher `mpiexec` from the venv).
set-threads:
  relax: 1
  optimum: 1
