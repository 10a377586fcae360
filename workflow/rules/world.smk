rule world:
    input:
        config=CONFIG,
    output:
        world=f"{RESULTS}/world/world.json",
        mesh=f"{RESULTS}/world/mesh.ply",
        floorplan=f"{RESULTS}/world/floorplan_gt.json",
        occupancy=f"{RESULTS}/world/occupancy.npz",
        preview=f"{RESULTS}/world/preview.png",
    log:
        f"{LOGS}/world.log",
    benchmark:
        f"{BENCH}/world.tsv"
    threads: min(2, workflow.cores)  # textures two at a time (pipeline.world.TEXTURE_THREADS)
    resources:
        mem_mb=2000,
        runtime=10,
    shell:
        "colony world --config {input.config} > {log} 2>&1"


checkpoint plan:
    input:
        config=CONFIG,
        world=rules.world.output.world,
        occupancy=rules.world.output.occupancy,
    output:
        stations=f"{RESULTS}/plan/stations.json",
        plan=f"{RESULTS}/plan/plan.json",
    log:
        f"{LOGS}/plan.log",
    benchmark:
        f"{BENCH}/plan.tsv"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    shell:
        "colony plan --config {input.config} > {log} 2>&1"


def planned_stations(wildcards):
    """Station ids known only once the plan checkpoint has run."""
    import json

    with open(checkpoints.plan.get().output.stations) as f:
        return [s["id"] for s in json.load(f)["stations"]]


def station_files(pattern):
    """Input function: ``pattern`` (with ``{station}``) for every planned station."""

    def files(wildcards):
        return expand(pattern, station=planned_stations(wildcards))

    return files
