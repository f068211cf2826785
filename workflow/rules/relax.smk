# One relaxation per (study, case, r_x) on the shared mesh; the optimum relaxation at the
# fitted r_x* lives in fit.smk. A case with a continuation (config key `continuation`) starts
# each relaxation from its neighbour's at the same r_x (input `warm`, the file's group `state`).
# A relaxation that exits non-zero without a signal is recorded as a failed case (`softdrop
# record-failure`: NaN values, status naming the exit code and log) when config `failures: record`
# (the default), so the study dataset still has it;
# `failures: stop` and killed jobs (signals, also when the relaxation itself exits with an ordinary
# code after one) fail as usual and leave no output (every writer writes to a temporary name and renames).


rule relax:
    input:
        mesh=mesh_file,
        warm=warm_start_file,
    output:
        RELAX,
    log:
        log_path("{study}", "relax", "{case}", "rx{rx}.log"),
    params:
        launch=launch_prefix,
        args=relax_args,
        case=case_args,
        state=state_args,
        on_failure=on_failure(),
        softdrop=SOFTDROP,
    conda:
        "../envs/softdrop.yaml"
    threads: mpi_tasks()
    resources:
        tasks=mpi_tasks(),
        mpi=mpi_launcher(),
        cpus_per_task=1,
        mem_mb=4000,
        runtime=60,
    shell:
        """
        export OMP_NUM_THREADS=1
        # interrupted (Ctrl-C, snakemake's SIGTERM, scancel): fail the job, never record the case. bash runs
        # this trap once the relaxation has exited, whatever its code (an MPI abort on SIGINT exits 15)
        trap 'exit 130' INT TERM
        rc=0
        {params.launch} {params.softdrop} relax {params.args} {params.state} --mesh {input.mesh} --out {output} > {log} 2>&1 || rc=$?
        [ $rc -eq 0 ] || {params.softdrop} record-failure {output} --exit-code $rc \
            --on-failure {params.on_failure} --log {log} {params.case}
        """
