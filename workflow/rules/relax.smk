# One relaxation per (study, case, r_x) on the shared mesh; the optimum relaxation at the
# fitted r_x* lives in fit.smk. A crashed relaxation (non-zero exit without a signal) is
# recorded as a NaN case with its status when config `failures: record` (the default), so
# the study dataset still has it; killed jobs (signals) fail as usual and leave no output.


rule relax:
    input:
        mesh=lambda wc: MESH.format(
            resolution=resolution_of(wc.study),
            substrate=wc.substrate,
            volume=wc.volume,
            H=wc.H,
            rx=wc.rx,
        ),
    output:
        RELAX,
    log:
        log_path("{study}", "relax", "{substrate}", "V{volume}_H{H}_G{G}_ts{theta_s}", "rx{rx}.log"),
    params:
        launch=launch_prefix,
        options=lambda wc: sd.relax_args(config, study_spec(wc)),
        resolution=lambda wc: sd.resolution_args(config, resolution_of(wc.study)),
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
        rc=0
        {params.launch} {params.softdrop} relax --substrate {wildcards.substrate} \
            --volume {wildcards.volume} --rx {wildcards.rx} --G {wildcards.G} --H {wildcards.H} \
            --theta-s {wildcards.theta_s} {params.resolution} {params.options} \
            --mesh {input.mesh} --out {output} > {log} 2>&1 || rc=$?
        if [ $rc -ne 0 ]; then
            if [ $rc -ge 128 ] || [ "{params.on_failure}" = stop ]; then exit $rc; fi
            echo "WARNING: softdrop relax failed with exit code $rc; recorded as a failed case: {output}" | tee -a {log} >&2
            {params.softdrop} collect --record-failure {output} \
                --status "failed: softdrop relax exited with code $rc (log: {log})" \
                --attr substrate={wildcards.substrate} --attr volume={wildcards.volume} \
                --attr rx={wildcards.rx} --attr G={wildcards.G} --attr H={wildcards.H} \
                --attr theta_s={wildcards.theta_s} >> {log} 2>&1
        fi
        """
