rule calibrate:
    input:
        config=CONFIG,
        left=rules.render.output.left,
        right=rules.render.output.right,
        cameras=rules.render.output.cameras,
    output:
        calib=f"{RESULTS}/pairs/{{station}}/calib.json",
        matches=f"{RESULTS}/pairs/{{station}}/matches.npz",
        features=f"{RESULTS}/pairs/{{station}}/features.png",
        gating=f"{RESULTS}/pairs/{{station}}/gating.png",
    log:
        f"{LOGS}/calibrate/{{station}}.log",
    benchmark:
        f"{BENCH}/calibrate/{{station}}.tsv"
    threads: 1
    resources:
        mem_mb=3000,
        runtime=10,
    shell:
        "colony calibrate --config {input.config} --station {wildcards.station} > {log} 2>&1"


rule sparse:
    input:
        config=CONFIG,
        calib=rules.calibrate.output.calib,
        matches=rules.calibrate.output.matches,
        cameras=rules.render.output.cameras,
        left=rules.render.output.left,
    output:
        ply=f"{RESULTS}/pairs/{{station}}/sparse.ply",
        points=f"{RESULTS}/pairs/{{station}}/sparse.npz",
        info=f"{RESULTS}/pairs/{{station}}/sparse.json",
        figure=f"{RESULTS}/pairs/{{station}}/sparse_depth.png",
    log:
        f"{LOGS}/sparse/{{station}}.log",
    benchmark:
        f"{BENCH}/sparse/{{station}}.tsv"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    shell:
        "colony sparse --config {input.config} --station {wildcards.station} > {log} 2>&1"



rule dense:
    input:
        config=CONFIG,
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
    log:
        f"{LOGS}/dense/{{station}}.log",
    benchmark:
        f"{BENCH}/dense/{{station}}.tsv"
    threads: 1
    resources:
        mem_mb=3000,
        runtime=10,
    shell:
        "colony dense --config {input.config} --station {wildcards.station} > {log} 2>&1"
