# `snakemake --report results/report.html` collects every figure (rule figure, flagged with
# report()) with its caption from workflow/report/figures/<kind>.rst, under one category per
# study, and this description on the front page.


report: "../report/workflow.rst"
