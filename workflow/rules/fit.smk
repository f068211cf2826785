# Energy minimum over r_x (quartic fit of energy_physical, as in the paper) and the optimum
# relaxation at r_x*. A fit whose status is not "ok" (minimum outside the grid, ill-conditioned,
# too few converged points, poor fit) is never extrapolated: the optimum is then recorded as
# "not relaxed" with the fit status, and the warning is in the fit log and in the dataset.


rule fit:
    input:
        fit_inputs,
    output:
        FIT,
    log:
        log_path("{study}", "fit", "{case}.log"),
    params:
        options=sd.fit_args(config),
        softdrop=SOFTDROP,
    conda:
        "../envs/softdrop.yaml"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    shell:
        "{params.softdrop} fit {params.options} --out {output} {input} > {log} 2>&1"


rule optimum:
    input:
        fit=FIT,
    output:
        OPTIMUM,
    log:
        log_path("{study}", "optimum", "{case}.log"),
    params:
        opt=optimum_args,
        launch=launch_prefix,
        fields=fields_option,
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
        if [ "{params.opt[ok]}" != 1 ]; then
            {params.softdrop} record-failure {output} --status {params.opt[status]} --log {log} {params.opt[case]}
            exit 0
        fi
        tmp=$(mktemp -d "{resources.tmpdir}/softdrop-optimum.XXXXXX")
        trap 'rm -rf "$tmp"' EXIT
        rc=0
        {params.softdrop} mesh {params.opt[mesh]} --out $tmp/optimum.msh > {log} 2>&1 || rc=$?
        [ $rc -ne 0 ] || {params.launch} {params.softdrop} relax {params.opt[relax]} {params.fields} \
            --mesh $tmp/optimum.msh --out {output} >> {log} 2>&1 || rc=$?
        [ $rc -eq 0 ] || {params.softdrop} record-failure {output} --exit-code $rc \
            --on-failure {params.on_failure} --log {log} {params.opt[case]}
        """
