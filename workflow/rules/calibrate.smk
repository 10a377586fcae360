rule calibrate:
    input:
        config=stage_config("calibrate"),
        left=rules.render.output.left,
        right=rules.render.output.right,
        cameras=rules.render.output.cameras,
    output:
        calib=f"{RESULTS}/pairs/{{station}}/calib.json",
        matches=f"{RESULTS}/pairs/{{station}}/matches.npz",
        features=f"{RESULTS}/pairs/{{station}}/features.png",
        gating=f"{RESULTS}/pairs/{{station}}/gating.png",
    params:
        folders=folders(renders="input.left:2", pairs="output.calib:2"),
    log:
        f"{LOGS}/calibrate/{{station}}.log",
    benchmark:
        f"{BENCH}/calibrate/{{station}}.tsv"
    threads: 1
    resources:
        mem_mb=3000,
        runtime=5,
    shell:
        "colony calibrate --config {input.config} {params.folders} --station {wildcards.station} > {log} 2>&1"
