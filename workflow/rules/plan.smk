# A checkpoint: the stations (and so the per-station jobs) are known once it has run.
checkpoint plan:
    input:
        config=stage_config("plan"),
        world=rules.world.output.world,
        occupancy=rules.world.output.occupancy,
    output:
        stations=f"{RESULTS}/plan/stations.json",
        stations_gt=f"{RESULTS}/plan/stations_gt.json",
        plan=f"{RESULTS}/plan/plan.json",
    params:
        folders=folders(world="input.world:1", plan="output.plan:1"),
    log:
        f"{LOGS}/plan.log",
    benchmark:
        f"{BENCH}/plan.tsv"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    shell:
        "colony plan --config {input.config} {params.folders} > {log} 2>&1"
