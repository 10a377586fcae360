rule sparse:
    input:
        config=stage_config("sparse"),
        calib=rules.calibrate.output.calib,
        matches=rules.calibrate.output.matches,
        cameras=rules.render.output.cameras,
        left=rules.render.output.left,
    output:
        ply=f"{RESULTS}/pairs/{{station}}/sparse.ply",
        points=f"{RESULTS}/pairs/{{station}}/sparse.npz",
        info=f"{RESULTS}/pairs/{{station}}/sparse.json",
        figure=f"{RESULTS}/pairs/{{station}}/sparse_depth.png",
    params:
        folders=folders(renders="input.left:2", pairs="output.info:2"),
    log:
        f"{LOGS}/sparse/{{station}}.log",
    benchmark:
        f"{BENCH}/sparse/{{station}}.tsv"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    shell:
        "colony sparse --config {input.config} {params.folders} --station {wildcards.station} > {log} 2>&1"
