rule export:
    input:
        config=stage_config("export"),
        plan=rules.plan.output.plan,
        stations=rules.plan.output.stations,
        poses=rules.integrate.output.poses,
        info=rules.integrate.output.info,
        floorplan=rules.floorplan.output.plan,
        sparse=station_files(f"{RESULTS}/pairs/{{station}}/sparse.json"),
        points=station_files(f"{RESULTS}/pairs/{{station}}/sparse.npz"),
        ply=station_files(f"{RESULTS}/pairs/{{station}}/sparse.ply"),
        left=station_files(f"{RENDERS}/{{station}}/left.png"),
        right=station_files(f"{RENDERS}/{{station}}/right.png"),
        cameras=station_files(f"{RENDERS}/{{station}}/cameras.json"),
    output:
        folder=directory(f"{RESULTS}/export"),
    params:
        folders=folders(plan="input.plan:1", renders="input.cameras:2", pairs="input.sparse:2", map="input.info:1", floorplan="input.floorplan:1", export="output.folder:0"),
    log:
        f"{LOGS}/export.log",
    benchmark:
        f"{BENCH}/export.tsv"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    shell:
        "colony export --config {input.config} {params.folders} > {log} 2>&1"
