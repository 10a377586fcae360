rule floorplan:
    input:
        config=stage_config("floorplan"),
        cloud=rules.integrate.output.cloud,
        info=rules.integrate.output.info,
        poses=rules.integrate.output.poses,
    output:
        plan=f"{RESULTS}/floorplan/floorplan.json",
        svg=f"{RESULTS}/floorplan/floorplan.svg",
        occupancy=f"{RESULTS}/floorplan/occupancy.npz",
        image=f"{RESULTS}/floorplan/occupancy.png",
        traversable=f"{RESULTS}/floorplan/traversable.npz",
        traversable_image=f"{RESULTS}/floorplan/traversable.png",
    params:
        folders=folders(map="input.info:1", floorplan="output.plan:1"),
    log:
        f"{LOGS}/floorplan.log",
    benchmark:
        f"{BENCH}/floorplan.tsv"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    shell:
        "colony floorplan --config {input.config} {params.folders} > {log} 2>&1"
