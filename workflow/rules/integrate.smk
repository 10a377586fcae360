rule integrate:
    input:
        config=stage_config("integrate"),
        plan=rules.plan.output.plan,
        stations=rules.plan.output.stations,
        calib=station_files(f"{RESULTS}/pairs/{{station}}/calib.json"),
        clouds=station_files(f"{RESULTS}/pairs/{{station}}/dense.ply"),
        dense=station_files(f"{RESULTS}/pairs/{{station}}/dense.json"),
        # the visual (PnP) factors match the stations' images
        left=station_files(f"{RENDERS}/{{station}}/left.png"),
        right=station_files(f"{RENDERS}/{{station}}/right.png"),
        cameras=station_files(f"{RENDERS}/{{station}}/cameras.json"),
    output:
        graph=f"{RESULTS}/map/posegraph.g2o",
        poses=f"{RESULTS}/map/poses.json",
        cloud=f"{RESULTS}/map/global.ply",
        info=f"{RESULTS}/map/integrate.json",
    params:
        folders=folders(plan="input.plan:1", renders="input.cameras:2", pairs="input.calib:2", map="output.info:1"),
    log:
        f"{LOGS}/integrate.log",
    benchmark:
        f"{BENCH}/integrate.tsv"
    threads: 2  # the stations' SIFT two at a time (pipeline.integrate.maps.THREADS)
    resources:
        mem_mb=1000,
        runtime=5,
    shell:
        "colony integrate --config {input.config} {params.folders} > {log} 2>&1"
