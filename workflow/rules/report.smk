STAGES = ["world", "plan", "render", "calibrate", "sparse", "dense", "integrate", "floorplan"]
PER_STATION = ["render", "calibrate", "sparse", "dense"]


def benchmark_files(wildcards):
    """Every job's benchmark file (the report's runtime table)."""
    stations = planned_stations(wildcards)
    files = [f"{BENCH}/{s}.tsv" for s in STAGES if s not in PER_STATION]
    files += [f"{BENCH}/{s}/{station}.tsv" for s in PER_STATION for station in stations]
    return files + [f"{BENCH}/evaluate_{s}.tsv" for s in STAGES]


rule report:
    input:
        config=stage_config("report"),
        effective=stage_config("effective"),
        metrics=expand(f"{RESULTS}/metrics/{{stage}}.json", stage=STAGES),
        benchmarks=benchmark_files,
        # the figures and files the report shows
        mesh=rules.world.output.mesh,
        world_preview=rules.world.output.preview,
        map=rules.integrate.output.cloud,
        floorplan=rules.floorplan.output.svg,
        left=station_files(rules.render.output.left),
        right=station_files(rules.render.output.right),
        left_gt=station_files(rules.render.output.left_depth),
        right_gt=station_files(rules.render.output.right_depth),
        features=station_files(rules.calibrate.output.features),
        gating=station_files(rules.calibrate.output.gating),
        depth=station_files(rules.dense.output.depth),
        dense_preview=station_files(rules.dense.output.preview),
    output:
        f"reports/{RUN}/index.html",
    log:
        f"{LOGS}/report.log",
    benchmark:
        f"{BENCH}/report.tsv"
    threads: 1
    resources:
        mem_mb=2000,
        runtime=10,
    shell:
        "colony report --config {input.config} --effective {input.effective} > {log} 2>&1"
