# Energy minimum over r_x (quartic fit, as in the paper) and the optimum relaxation at r_x*.
# A fit whose status is not "ok" (minimum outside the grid, ill-conditioned, too few converged
# points, poor fit) is never extrapolated: the optimum is then recorded as "not relaxed" with
# the fit status, and the warning is in the fit log and in the dataset.


rule fit:
    input:
        fit_inputs,
    output:
        FIT,
    log:
        log_path("{study}", "fit", "{substrate}", "V{volume}_H{H}_G{G}_ts{theta_s}.log"),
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
        log_path("{study}", "optimum", "{substrate}", "V{volume}_H{H}_G{G}_ts{theta_s}.log"),
    params:
        ok=lambda wc, input: int(fit_result(input)["status"] == "ok"),
        rx=lambda wc, input: fit_result(input)["rx_opt_text"],
        status=lambda wc, input: shlex.quote(
            f"not relaxed: fit status {fit_result(input)['status']}"
        ),
        launch=launch_prefix,
        options=lambda wc: sd.relax_args(config, study_spec(wc)),
        resolution=lambda wc: sd.resolution_args(config, resolution_of(wc.study)),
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
        attrs="--attr substrate={wildcards.substrate} --attr volume={wildcards.volume} \
            --attr G={wildcards.G} --attr H={wildcards.H} --attr theta_s={wildcards.theta_s}"
        if [ "{params.ok}" != 1 ]; then
            echo "WARNING: {params.status}; no optimised shape for {output}" | tee {log} >&2
            {params.softdrop} collect --record-failure {output} --status {params.status} \
                $attrs --attr rx=nan >> {log} 2>&1
            exit 0
        fi
        tmp=$(mktemp -d "{resources.tmpdir}/softdrop-optimum.XXXXXX")
        trap 'rm -rf "$tmp"' EXIT
        mesh=$tmp/optimum.msh
        rc=0
        {params.softdrop} mesh --substrate {wildcards.substrate} --volume {wildcards.volume} \
            --rx {params.rx} --H {wildcards.H} {params.resolution} --out $mesh > {log} 2>&1 || rc=$?
        if [ $rc -eq 0 ]; then
            {params.launch} {params.softdrop} relax --substrate {wildcards.substrate} \
                --volume {wildcards.volume} --rx {params.rx} --G {wildcards.G} --H {wildcards.H} \
                --theta-s {wildcards.theta_s} {params.resolution} {params.options} {params.fields} \
                --mesh $mesh --out {output} >> {log} 2>&1 || rc=$?
        fi
        if [ $rc -ne 0 ]; then
            if [ $rc -ge 128 ] || [ "{params.on_failure}" = stop ]; then exit $rc; fi
            echo "WARNING: optimum relaxation failed with exit code $rc; recorded: {output}" | tee -a {log} >&2
            {params.softdrop} collect --record-failure {output} \
                --status "failed: optimum relaxation exited with code $rc (log: {log})" \
                $attrs --attr rx={params.rx} >> {log} 2>&1
        fi
        """
