rule integrate:
    input:
        config=CONFIG,
        plan=rules.plan.output.plan,
        stations=rules.plan.output.stations,
        calib=station_files(f"{RESULTS}/pairs/{{station}}/calib.json"),
        clouds=station_files(f"{RESULTS}/pairs/{{station}}/dense.ply"),
        dense=station_files(f"{RESULTS}/pairs/{{station}}/dense.json"),
    output:
        graph=f"{RESULTS}/map/posegraph.g2o",
        poses=f"{RESULTS}/map/poses.json",
        cloud=f"{RESULTS}/map/global.ply",
        info=f"{RESULTS}/map/integrate.json",
    log:
        f"{LOGS}/integrate.log",
    benchmark:
        f"{BENCH}/integrate.tsv"
    threads: 1
    resources:
        mem_mb=4000,
        runtime=20,
    shell:
        "colony integrate --config {input.config} > {log} 2>&1"


rule floorplan:
    input:
        config=CONFIG,
        cloud=rules.integrate.output.cloud,
        info=rules.integrate.output.info,
    output:
        plan=f"{RESULTS}/floorplan/floorplan.json",
        svg=f"{RESULTS}/floorplan/floorplan.svg",
        occupancy=f"{RESULTS}/floorplan/occupancy.npz",
        image=f"{RESULTS}/floorplan/occupancy.png",
    log:
        f"{LOGS}/floorplan.log",
    benchmark:
        f"{BENCH}/floorplan.tsv"
    threads: 1
    resources:
        mem_mb=2000,
        runtime=10,
    shell:
        "colony floorplan --config {input.config} > {log} 2>&1"
