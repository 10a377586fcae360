rule measure:
    input:
        config=stage_config("measure"),
        cloud=rules.integrate.output.cloud,
        plan=rules.floorplan.output.plan,
    output:
        objects=f"{RESULTS}/measure/objects.json",
    params:
        folders=folders(map="input.cloud:1", floorplan="input.plan:1", measure="output.objects:1"),
    log:
        f"{LOGS}/measure.log",
    benchmark:
        f"{BENCH}/measure.tsv"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    shell:
        "colony measure --config {input.config} {params.folders} > {log} 2>&1"
