rule dense:
    input:
        config=stage_config("dense"),
        calib=rules.calibrate.output.calib,
        sparse=rules.sparse.output.info,
        points=rules.sparse.output.points,
        left=rules.render.output.left,
        right=rules.render.output.right,
        cameras=rules.render.output.cameras,
    output:
        depth=f"{RESULTS}/pairs/{{station}}/depth.npy",
        mask=f"{RESULTS}/pairs/{{station}}/mask.png",
        cloud=f"{RESULTS}/pairs/{{station}}/dense.ply",
        info=f"{RESULTS}/pairs/{{station}}/dense.json",
        preview=f"{RESULTS}/pairs/{{station}}/dense_preview.png",
    params:
        folders=folders(renders="input.left:2", pairs="output.info:2"),
    log:
        f"{LOGS}/dense/{{station}}.log",
    benchmark:
        f"{BENCH}/dense/{{station}}.tsv"
    threads: 1
    resources:
        mem_mb=3500,
        runtime=10,
    shell:
        "colony dense --config {input.config} {params.folders} --station {wildcards.station} > {log} 2>&1"
