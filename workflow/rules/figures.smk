# Figures of a study, drawn from its datasets only (results/<study>/figures/<kind>.png).


rule figure:
    input:
        dataset=DATASET,
        nodes=NODES,
    output:
        report(
            FIGURE,
            caption="../report/figure.rst",
            category="{study}",
            labels={"study": "{study}", "figure": "{figure}"},
        ),
    log:
        log_path("{study}", "figures", "{figure}.log"),
    params:
        caption=lambda wc: CAPTIONS[wc.figure],
        softdrop=SOFTDROP,
    conda:
        "../envs/softdrop.yaml"
    threads: 1
    resources:
        mem_mb=2000,
        runtime=10,
    shell:
        "MPLBACKEND=Agg {params.softdrop} figures --dataset {input.dataset} --nodes {input.nodes}"
        " --kind {wildcards.figure} --out {output} > {log} 2>&1"
